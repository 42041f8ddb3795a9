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

CFRP cases (docs/model.md, "Orthotropic plies"): the default 300 x 30 mm beam
as a [0/90/0] cross-ply of three 2-mm carbon/epoxy plies (``layers_mm = [2, 2,
2]``, one element through each ply: ``nz_per_layer = [1, 1, 1]``, the same
1,080 elements and 1,708 nodes as the default mesh), the fibres of the outer
plies along the span.  ``cfrp-transverse-20`` has transverse-20's debond: the
same rectangle on interface 1, which lies at z = 2 mm as in the default beam,
so it splits a 2-mm 0-degree ply from a 4-mm [90/0] sublaminate.

Ply properties: T300/914C carbon/epoxy, unidirectional, fibre volume fraction
0.6, from Soden, Hinton and Kaddour, "Lamina properties, lay-up configurations
and loading conditions for a range of fibre-reinforced composite laminates",
Composites Science and Technology 58 (1998) 1011-1022 (the World-Wide Failure
Exercise data): E1 = 138 GPa, E2 = 11 GPa, G12 = 5.5 GPa, nu12 = 0.28, nu23 =
0.4.  The ply is taken transversely isotropic about the fibre (E3 = E2, G13 =
G12, nu13 = nu12) with G23 = E2 / (2 (1 + nu23)) = 3.93 GPa.  The density,
1570 kg/m^3, is the rule of mixtures 0.6 x 1760 (T300 fibre) + 0.4 x 1290
(cured epoxy); the paper gives none.
"""

from __future__ import annotations

import copy

_TRANSVERSE_20 = [{"interface": 1, "x_mm": [120.0, 180.0], "y_mm": [0.0, 30.0]}]


#: T300/914C ply (module docstring for the source and the derived values)
CFRP_T300_914 = {
    "kind": "orthotropic",
    "e1_gpa": 138.0,
    "e2_gpa": 11.0,
    "e3_gpa": 11.0,
    "g12_gpa": 5.5,
    "g13_gpa": 5.5,
    "g23_gpa": 3.93,
    "nu12": 0.28,
    "nu13": 0.28,
    "nu23": 0.4,
    "density_kg_m3": 1570.0,
}

#: [0/90/0] cross-ply of 2-mm plies, one element through each
_CROSS_PLY = {
    "geometry": {"layers_mm": [2.0, 2.0, 2.0], "ply_angles_deg": [0.0, 90.0, 0.0]},
    "material": CFRP_T300_914,
    "mesh": {"nz_per_layer": [1, 1, 1]},
}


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
    "cfrp-pristine": _CROSS_PLY,
    "cfrp-transverse-20": {**_CROSS_PLY, "debond": _TRANSVERSE_20},
}

#: The case a bare ``slipdamp`` job uses.
DEFAULT_CASE = "transverse-20"


def case_dict(name: str) -> dict:
    """Return the override dict of a named case (a fresh copy)."""
    from ..errors import InputError, did_you_mean

    if name not in CASES:
        raise InputError("--case", f"unknown case {name!r}{did_you_mean(name, CASES)}; "
                                   f"known: {', '.join(CASES)}")
    return copy.deepcopy(CASES[name])
