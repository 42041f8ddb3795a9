"""Loading configurations: TOML files, named cases and ``--set`` overrides.

Every failure becomes an :class:`~slipdamp.errors.InputError` that names the
offending key (dotted, list items as ``debond[0]``) or file.
"""

from __future__ import annotations

import hashlib
import json
import re
import tomllib
import typing
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import tomli_w
from pydantic import BaseModel, ValidationError

from ..errors import InputError, did_you_mean
from .cases import case_dict
from .schema import Config, check_consistency

_BARE_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def read_toml(path: str | Path) -> dict:
    """Read a TOML file into a dict; unreadable or malformed files name the file."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise InputError(str(p), f"cannot read: {reason}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(p), f"invalid TOML: {exc}") from None


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``KEY=VALUE`` into the key path and the TOML literal value.

    A bare word that is not valid TOML (``solver.kind=reduced``) is taken as a
    string, so shells need no extra quoting.

    >>> parse_override("geometry.layers_mm=[3,3]")
    (['geometry', 'layers_mm'], [3, 3])
    >>> parse_override("solver.kind=reduced")
    (['solver', 'kind'], 'reduced')
    """
    key, sep, raw = item.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError("--set", f"{item!r} is not KEY=VALUE")
    parts = key.split(".")
    if any(not p for p in parts):
        raise InputError("--set", f"{key!r} is not a dotted key")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        if _BARE_WORD.match(raw):
            value = raw
        else:
            raise InputError(key, f"value {raw!r} is not a TOML literal") from None
    return parts, value


def apply_override(data: dict, parts: list[str], value: Any) -> None:
    """Set ``data[parts[0]][parts[1]]... = value`` in place; integers index lists."""
    node: Any = data
    for i, p in enumerate(parts[:-1]):
        here = ".".join(parts[: i + 1])
        if isinstance(node, list):
            node = _list_item(node, p, here)
            continue
        if not isinstance(node, dict):
            raise InputError(".".join(parts), f"{here} is not a table")
        node = node.setdefault(p, {})
    last = parts[-1]
    if isinstance(node, list):
        idx = _index(last, ".".join(parts))
        if idx >= len(node):
            raise InputError(".".join(parts), f"index {idx} out of range ({len(node)} items)")
        node[idx] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise InputError(".".join(parts), f"{'.'.join(parts[:-1])} is not a table")


def _index(p: str, key: str) -> int:
    if not p.isdigit():
        raise InputError(key, f"{p!r} is not a list index")
    return int(p)


def _list_item(node: list, p: str, key: str) -> Any:
    idx = _index(p, key)
    if idx >= len(node):
        raise InputError(key, f"index {idx} out of range ({len(node)} items)")
    return node[idx]


def _merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def _loc(loc: Iterable[Any]) -> str:
    s = ""
    for p in loc:
        s += f"[{p}]" if isinstance(p, int) else (f".{p}" if s else str(p))
    return s


def _section_model(annotation: Any) -> type[BaseModel] | None:
    """The pydantic model a field's annotation holds (``Mesh``, ``list[Debond]``,
    ``Debond | None`` ...), or None for a plain value."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _section_model(arg)
        if found is not None:
            return found
    return None


def known_keys(loc: Iterable[Any] = ()) -> list[str]:
    """The keys the table at ``loc`` accepts (``("mesh",)`` -> nx, ny, ...; list items
    by index, ``("debond", 0)``); empty when ``loc`` names no table.

    >>> "nx" in known_keys(("mesh",)), "x_mm" in known_keys(("debond", 0))
    (True, True)
    """
    model: type[BaseModel] = Config
    for p in loc:
        if isinstance(p, int):
            continue
        field = model.model_fields.get(p)
        sub = None if field is None else _section_model(field.annotation)
        if sub is None:
            return []
        model = sub
    return list(model.model_fields)


def validate(data: dict) -> Config:
    """Validate a config dict; raise :class:`InputError` naming the first bad key."""
    if not isinstance(data, dict):
        raise InputError("config", "is not a table")
    try:
        cfg = Config.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = _loc(err["loc"]) or "config"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            loc = tuple(err["loc"])
            msg = "unknown key" + did_you_mean(str(loc[-1]), known_keys(loc[:-1]))
        elif "input" in err and err["type"] != "missing":
            msg = f"{msg} (got {err['input']!r})"
        raise InputError(where, msg) from None
    return check_consistency(cfg)


def load_config(
    source: str | Path | None = None,
    overrides: Iterable[str] = (),
    case: str | None = None,
) -> Config:
    """Load a validated config.

    Parameters
    ----------
    source : str or Path, optional
        Path of a TOML file; None for the defaults.
    overrides : iterable of str
        ``KEY=VALUE`` strings applied in order (``--set``): dotted key, TOML literal.
    case : str, optional
        Named case used as the base instead of a file (``slipdamp init --case``).

    Returns
    -------
    Config
        The validated configuration (units in the key names).

    Raises
    ------
    InputError
        Naming the offending key or file.

    Examples
    --------
    >>> cfg = load_config(case="transverse-20", overrides=["contact.mu=0.3"])
    >>> cfg.contact.mu, cfg.debond[0].x_mm
    (0.3, [120.0, 180.0])
    """
    data = case_dict(case) if case is not None else {}
    if source is not None:
        data = _merge(data, read_toml(source))
    for item in overrides:
        parts, value = parse_override(item)
        apply_override(data, parts, value)
    return validate(data)


def case_config(name: str, overrides: Iterable[str] = ()) -> Config:
    """The validated config of a named case, with ``overrides`` (``KEY=VALUE``) applied.

    >>> case_config("pristine", ["mesh.nx=30"]).mesh.nx
    30
    """
    return load_config(None, overrides, case=name)


def to_dict(cfg: Config) -> dict:
    """Plain dict of every key, optional keys that are unset left out."""
    return cfg.model_dump(exclude_none=True)


def _literal(value: Any) -> str:
    """One-line TOML literal of a scalar or a flat list (tomli_w splits lists over lines)."""
    if isinstance(value, list):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    return tomli_w.dumps({"v": value}).partition("=")[2].strip()


def to_toml(cfg: Config, header: str = "") -> str:
    """TOML text of a config (flat lists on one line), with an optional comment header."""
    out = [f"# {h}".rstrip() for h in header.splitlines()]
    for section, body in to_dict(cfg).items():
        tables = body if isinstance(body, list) else [body]
        for table in tables:
            out += ["", f"[[{section}]]" if isinstance(body, list) else f"[{section}]"]
            out += [f"{k} = {_literal(v)}" for k, v in table.items()]
    text = "\n".join(out).lstrip("\n") + "\n"
    tomllib.loads(text)  # the emitter must round-trip
    return text


def config_hash(cfg: Config) -> str:
    """Stable 16-hex-digit hash of the full config (identifies a case)."""
    blob = json.dumps(to_dict(cfg), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]
