"""Study files: a base case, a list or grid of overrides, a pristine reference.

A study file is TOML::

    name = "cof"                      # used in file names
    title = "Friction coefficient"    # used in figure titles and the report
    base = "transverse-20"            # named case (or base_config = "file.toml")
    set = ["excitation.duration_s=0.5"]   # overrides applied to every case
    pristine = "pristine"             # reference case for NSE and peak shifts ("" = none)
    pristine_set = []                 # extra overrides of the reference only
    parameter = "contact.mu"          # the key plotted on the x axis, if any

    [grid]                            # cartesian product of the listed values ...
    "contact.mu" = [0.1, 0.3, 0.5]

    [[cases]]                         # ... and/or an explicit list
    label = "longitudinal"
    case = "longitudinal-20"          # another named case as this case's base
    set = []

Every case becomes a validated :class:`~slipdamp.config.Config`; its config
hash names its directory, so a case shared by two studies is computed once.
The pristine reference gets the study's ``set`` too (same sweep and record).
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..config import Config, config_hash, load_config
from ..config.loader import _literal
from ..errors import InputError, did_you_mean

_TOP_KEYS = {
    "name",
    "title",
    "base",
    "base_config",
    "set",
    "pristine",
    "pristine_set",
    "parameter",
    "grid",
    "cases",
}
_CASE_KEYS = {"label", "case", "set"}


@dataclass(frozen=True)
class CaseSpec:
    """One case of a study: its label, base case and overrides."""

    label: str
    base: str | None
    overrides: tuple[str, ...]
    base_config: Path | None = None

    def config(self) -> Config:
        return load_config(self.base_config, self.overrides, case=self.base)

    def hash(self) -> str:
        """Config hash: the name of the case's directory."""
        return config_hash(self.config())


@dataclass(frozen=True)
class Study:
    """A parsed study: cases in order, and the pristine reference (or None)."""

    name: str
    title: str
    cases: tuple[CaseSpec, ...]
    pristine: CaseSpec | None
    parameter: str | None = None
    source: Path | None = None

    def all_cases(self) -> list[CaseSpec]:
        """Cases to run: the study's own, then the reference (if not already one of them)."""
        out = list(self.cases)
        if self.pristine is not None:
            out.append(self.pristine)
        return out

    def hashes(self) -> dict[str, str]:
        """label -> config hash (validates every case)."""
        return {c.label: c.hash() for c in self.all_cases()}


def _str_list(value, key: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(key, "must be a list of KEY=VALUE strings")
    return tuple(value)


def study_from_dict(data: dict, source: Path | None = None, name: str | None = None) -> Study:
    """Build and validate a :class:`Study` (every case's config is validated)."""
    where = str(source) if source else "study"
    unknown = set(data) - _TOP_KEYS
    if unknown:
        key = sorted(unknown)[0]
        raise InputError(f"{where}: {key}",
                         "unknown study key" + did_you_mean(key, sorted(_TOP_KEYS)))
    sname = data.get("name", name or (source.stem if source else "study"))
    if not isinstance(sname, str) or not sname or any(c in sname for c in "/\\ "):
        raise InputError("name", f"must be a non-empty word, got {sname!r}")
    base = data.get("base")
    base_config = data.get("base_config")
    if base is not None and base_config is not None:
        raise InputError("base_config", "give either base (a named case) or base_config, not both")
    if base_config is not None:
        base_config = Path(base_config)
        if source is not None and not base_config.is_absolute():
            base_config = source.parent / base_config
    common = _str_list(data.get("set", []), "set")
    cases: list[CaseSpec] = []
    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        raise InputError("grid", "must be a table of KEY = [values]")
    if grid:
        keys = list(grid)
        for k in keys:
            if not isinstance(grid[k], list) or not grid[k]:
                raise InputError(f"grid.{k}", "must be a non-empty list of values")
        for combo in itertools.product(*(grid[k] for k in keys)):
            ov = tuple(f"{k}={_literal(v)}" for k, v in zip(keys, combo, strict=True))
            label = ", ".join(
                f"{k.rsplit('.', 1)[-1]}={v}" for k, v in zip(keys, combo, strict=True)
            )
            cases.append(CaseSpec(label, base, common + ov, base_config))
    raw_cases = data.get("cases", [])
    if not isinstance(raw_cases, list):
        raise InputError("cases", "must be an array of tables [[cases]]")
    for i, c in enumerate(raw_cases):
        if not isinstance(c, dict):
            raise InputError(f"cases[{i}]", "must be a table")
        bad = set(c) - _CASE_KEYS
        if bad:
            key = sorted(bad)[0]
            raise InputError(f"cases[{i}].{key}",
                             "unknown case key" + did_you_mean(key, sorted(_CASE_KEYS)))
        label = c.get("label", c.get("case", f"case {i + 1}"))
        cases.append(
            CaseSpec(
                str(label),
                c.get("case", base),
                common + _str_list(c.get("set", []), f"cases[{i}].set"),
                None if "case" in c else base_config,
            )
        )
    if not cases:
        raise InputError(where, "defines no cases (give [grid] or [[cases]])")
    labels = [c.label for c in cases]
    if len(set(labels)) != len(labels):
        raise InputError("cases", "labels must be unique")
    pristine_name = data.get("pristine", "pristine")
    p_set = common + _str_list(data.get("pristine_set", []), "pristine_set")
    pristine = CaseSpec("pristine", pristine_name, p_set) if pristine_name else None
    study = Study(
        name=sname,
        title=str(data.get("title", sname)),
        cases=tuple(cases),
        pristine=pristine,
        parameter=data.get("parameter"),
        source=source,
    )
    for c in study.all_cases():
        try:
            c.config()
        except InputError as exc:
            raise InputError(f"{where} [{c.label}] {exc.where}", exc.reason) from None
    return study


def load_study(path: str | Path) -> Study:
    """Read and validate a study file."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(str(path), "no such study file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(path), f"cannot read ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), f"not valid TOML ({exc})") from None
    return study_from_dict(data, source=path)
