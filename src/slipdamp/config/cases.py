"""Named cases of the default model (docs/model.md) (``slipdamp init --case NAME``).

Each case is a plain dict of overrides on the default model; the full TOML a
user sees is the validated :class:`~slipdamp.config.schema.Config` of it.
Where the default 60 x 6 in-plane mesh cannot represent the named debond,
the case refines the mesh so that the realised debond equals the requested
one (docs/model.md, "Named cases"):

* longitudinal-20: y in [12, 18] mm needs 3-mm elements across the width
  (``mesh.ny = 10``);
* size-5/10/20: 15, 30 and 60 mm long debonds centred at x = 150 mm need
  2.5-mm elements along the length (``mesh.nx = 120``) for the 15-mm one; the
  three sizes share that mesh so that they differ only in the debond.
"""

from __future__ import annotations

import copy

_TRANSVERSE_20 = [{"interface": 1, "x_mm": [120.0, 180.0], "y_mm": [0.0, 30.0]}]


def _size(fraction: float) -> dict:
    half = 0.5 * fraction * 300.0
    return {
        "mesh": {"nx": 120},
        "debond": [{"interface": 1, "x_mm": [150.0 - half, 150.0 + half], "y_mm": [0.0, 30.0]}],
    }


CASES: dict[str, dict] = {
    "pristine": {},
    "transverse-20": {"debond": _TRANSVERSE_20},
    "longitudinal-20": {
        "mesh": {"ny": 10},
        "debond": [{"interface": 1, "x_mm": [0.0, 300.0], "y_mm": [12.0, 18.0]}],
    },
    "symmetric-20": {
        "geometry": {"layers_mm": [3.0, 3.0]},
        "mesh": {"nz_per_layer": [2, 2]},
        "debond": _TRANSVERSE_20,
    },
    "asymmetric-20": {"geometry": {"layers_mm": [2.0, 4.0]}, "debond": _TRANSVERSE_20},
    "size-5": _size(0.05),
    "size-10": _size(0.10),
    "size-20": _size(0.20),
}

#: The case a bare ``slipdamp`` job uses.
DEFAULT_CASE = "transverse-20"


def case_dict(name: str) -> dict:
    """Return the override dict of a named case (a fresh copy)."""
    from ..errors import InputError

    if name not in CASES:
        raise InputError("--case", f"unknown case {name!r}; known: {', '.join(CASES)}")
    return copy.deepcopy(CASES[name])
