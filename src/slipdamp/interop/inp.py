"""The model as a CalculiX/ABAQUS input deck: mesh, interface, material, sweep, step.

The deck is in SI units (m, kg, s, N, Pa) and contains

* ``*HEADING`` with the title and a units comment;
* ``*NODE``: every node of the model, id = 0-based node index + 1,
  coordinates in m (debond copies included, so ids match ``model.mesh.nodes``);
* ``*ELEMENT, TYPE=C3D8I`` (incompatible-mode hexahedra, the element
  :mod:`slipdamp.model.hex8i` implements), id = 0-based element index + 1,
  C3D8 node order, one ``ELSET=LAYERi`` per layer (i = 1 at the bottom);
* node sets ``CLAMP`` (the clamped nodes at x = 0), ``LOAD`` (the load node)
  and, for debonded models, ``IFACE_LOWER`` / ``IFACE_UPPER`` (the two
  copies of each duplicated interface node, in pair order);
* for each interface with contact pairs, the debonded faces as two
  element-face surfaces: ``IFACEi_MASTER``, the top faces ``S2`` of the
  elements below the interface whose face is debonded (the two elements on
  either side do not share all four nodes), and ``IFACEi_SLAVE``, the bottom
  faces ``S1`` of the elements above whose four nodes are all duplicated
  (faces touching the crack front, whose shared nodes would be slave and
  master at once, are left out: with them ccx's frictional contact did not
  converge even in a static preload step);
* the interface itself, one of three ``interface`` choices:

  - ``"open"``: nothing more, the debonded surfaces are free (the open limit
    of :func:`slipdamp.modes.solve_modes`);
  - ``"bonded"``: an ``*EQUATION`` per pair and dof, u_upper - u_lower = 0 (the
    stuck limit, which equals the pristine beam), for every pair without an
    initial gap (a pair held open by its gap is free in slipdamp's limits too);
  - ``"contact"``: ``*SURFACE INTERACTION IFACEi`` and ``*CONTACT PAIR,
    TYPE=SURFACE TO SURFACE`` (ccx's face-to-face penalty contact) with the
    parameters of :func:`contact_mapping` (the linear or exponential normal law,
    and ``*CLEARANCE`` for an initial gap).  Why face-to-face: ccx's
    node-to-face contact stalls within the first increments on our interface,
    where every slave node projects onto a corner shared by several master
    faces (docs/interop.md);

* ``*MATERIAL`` with ``*ELASTIC`` (E in Pa, nu) and ``*DENSITY`` (kg/m^3),
  one ``*SOLID SECTION`` per layer; for orthotropic plies ``*ELASTIC,
  TYPE=ENGINEERING CONSTANTS`` (E1, E2, E3, nu12, nu13, nu23, G12, G13 on the
  first data line, G23 on the second: ABAQUS's and ccx's order and Poisson
  convention, which are slipdamp's) and one ``*ORIENTATION, NAME=PLYk,
  SYSTEM=RECTANGULAR`` per distinct ply angle theta, with the points a =
  (cos theta, sin theta, 0) (local axis 1, the fibre) and b = (-sin theta,
  cos theta, 0) (in the local 1-2 plane), named by the layer's ``*SOLID
  SECTION, ..., ORIENTATION=PLYk`` (:func:`material_lines`); the model's
  Rayleigh damping, global plus per layer, as ccx's model-wide ``*DAMPING,
  ALPHA=, BETA=`` (:func:`damping_lines`: equal layers only);
  ``*BOUNDARY``: CLAMP, dofs 1 to 3;
* one step:

  - ``step="frequency"``: ``*FREQUENCY`` for ``cfg.modes.count`` modes (not
    with contact: ccx would linearise the contact springs at zero gap).  The
    eigenvalue table (Hz, "cycles/time") always goes to the ``.dat`` file;
    with ``mode_shapes`` the ``.frd`` file also gets ``*NODE FILE`` ``U``
    (ccx normalises the shapes to u^T M u = 1 with its consistent mass);
  - ``step="transient"``: ``*AMPLITUDE, NAME=FORCE``, the unit force history
    s(t) of :mod:`slipdamp.excitation.signals` tabulated by
    :func:`amplitude_table`; a ``*DYNAMIC`` step (ccx's implicit Hilber-Hughes-
    Taylor integration, ``ALPHA`` = ``alpha``) of length ``duration_s`` with
    increments of at most ``dt_s``; ``*CLOAD, AMPLITUDE=FORCE`` on node set
    LOAD (amplitude_n times the load direction); ``*NODE PRINT, NSET=LOAD``
    ``U`` (the load-point displacement of every increment, in the ``.dat``
    file: :func:`slipdamp.interop.ccx.read_node_print`).

Why implicit: ccx 2.20 runs ``*DYNAMIC, EXPLICIT`` with C3D8I elements, but
at increments of about 3e-8 s (a tenth of ours, docs/interop.md), where the
implicit step takes 1e-5 s; and ABAQUS/Explicit has no C3D8I.

Data lines stay under 80 characters and at most 16 entries, as ccx requires;
the one exception is the first ``ENGINEERING CONSTANTS`` line, 8 constants at
10 significant digits, at most 121 characters (about 65 for the CFRP cases;
ccx 2.20 reads such a line right up to at least 167 characters and misreads
longer ones).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.schema import Config
from ..contact.normal import EXPONENTIAL, KIND_NAMES, LINEAR
from ..contact.parameters import contact_parameters
from ..errors import InputError
from ..excitation.signals import KIND_CODES, Excitation, excitation_from_config, force
from ..io import write_text
from ..model import Model
from ..model.orthotropic import cos_sin_deg
from ..solver.damping import layer_rayleigh, model_layers

#: material name used in the deck
MATERIAL_NAME = "BEAM"
_PER_LINE = 10  # set entries per data line (<= 16, and well under 80 chars)


def _id_lines(ids: np.ndarray) -> list[str]:
    ids = np.asarray(ids, dtype=int).ravel()
    return [
        ", ".join(str(int(i)) for i in ids[s : s + _PER_LINE]) + ","
        for s in range(0, ids.size, _PER_LINE)
    ]


def _nset(name: str, node_ids: np.ndarray) -> list[str]:
    return [f"*NSET, NSET={name}", *_id_lines(node_ids)]


def _clamp_nodes(model: Model) -> np.ndarray:
    fixed = np.asarray(model.fixed_dofs, dtype=int)
    nodes, counts = np.unique(fixed // 3, return_counts=True)
    if np.any(counts != 3):
        raise ValueError("the deck writer supports only fully clamped nodes (all 3 dofs fixed)")
    return nodes


def heading_lines(title: str, default: str = "slipdamp model") -> list[str]:
    """``*HEADING`` with the title (one line, under 80 characters) and the units."""
    title = " ".join(str(title).split()) or default
    return ["*HEADING", title[:78], "** written by slipdamp.interop.inp; units: m, kg, s, N, Pa"]


def mesh_lines(model: Model) -> list[str]:
    """``*NODE`` (all nodes, NSET=NALL) and one ``*ELEMENT, TYPE=C3D8I`` block per layer."""
    mesh = model.mesh
    lines = ["*NODE, NSET=NALL"]
    lines += [
        f"{i + 1}, {x:.15g}, {y:.15g}, {z:.15g}"
        for i, (x, y, z) in enumerate(np.asarray(mesh.nodes, dtype=float).tolist())
    ]
    elements = np.asarray(mesh.elements, dtype=int) + 1
    layer = np.asarray(mesh.element_layer, dtype=int)
    for il in range(int(layer.max()) + 1):
        sel = np.flatnonzero(layer == il)
        lines.append(f"*ELEMENT, TYPE=C3D8I, ELSET=LAYER{il + 1}")
        lines += [
            f"{e + 1}, " + ", ".join(str(n) for n in elements[e].tolist()) for e in sel.tolist()
        ]
    return lines


def node_set_lines(model: Model) -> list[str]:
    """Node sets CLAMP, LOAD and, with contact pairs, IFACE_LOWER / IFACE_UPPER (pair order)."""
    lines = _nset("CLAMP", _clamp_nodes(model) + 1)
    lines += _nset("LOAD", np.array([model.load_node + 1]))
    if model.pairs.n_pairs:
        lines += _nset("IFACE_LOWER", model.pairs.lower + 1)
        lines += _nset("IFACE_UPPER", model.pairs.upper + 1)
    return lines


def _orientation_names(angles: tuple[float, ...]) -> dict[float, str]:
    """PLY1, PLY2, ... for the distinct ply angles, in order of first appearance."""
    names: dict[float, str] = {}
    for a in angles:
        names.setdefault(a, f"PLY{len(names) + 1}")
    return names


def _orthotropic_lines(model: Model) -> list[str]:
    k, n_layers = model.material.constants, int(np.max(model.mesh.element_layer)) + 1
    angles = model.ply_angles_deg or (0.0,) * n_layers
    first = (k.e1, k.e2, k.e3, k.nu12, k.nu13, k.nu23, k.g12, k.g13)
    lines = [
        f"*MATERIAL, NAME={MATERIAL_NAME}",
        "*ELASTIC, TYPE=ENGINEERING CONSTANTS",
        ", ".join(f"{v:.10g}" for v in first),
        f"{k.g23:.10g}",
        "*DENSITY",
        f"{model.material.rho:.15g}",
    ]
    names = _orientation_names(tuple(angles))
    for a, name in names.items():
        c, s = cos_sin_deg(a)
        lines += [
            f"** ply angle {a:g} deg: local 1 (the fibre) along a, b in the local 1-2 plane",
            f"*ORIENTATION, NAME={name}, SYSTEM=RECTANGULAR",
            ", ".join(f"{v:.10g}" for v in (c, s, 0.0, 0.0 - s, c, 0.0)),
        ]
    for il in range(n_layers):
        lines.append(
            f"*SOLID SECTION, ELSET=LAYER{il + 1}, MATERIAL={MATERIAL_NAME}, "
            f"ORIENTATION={names[angles[il]]}"
        )
    return lines


def material_lines(model: Model) -> list[str]:
    """``*MATERIAL`` (``*ELASTIC``, ``*DENSITY``) and one ``*SOLID SECTION`` per layer.

    Orthotropic plies: ``*ELASTIC, TYPE=ENGINEERING CONSTANTS`` and an
    ``*ORIENTATION`` per distinct ply angle (module docstring).
    """
    if model.material.kind == "orthotropic":
        return _orthotropic_lines(model)
    mat = model.material
    lines = [
        f"*MATERIAL, NAME={MATERIAL_NAME}",
        "*ELASTIC",
        f"{mat.E:.15g}, {mat.nu:.15g}",
        "*DENSITY",
        f"{mat.rho:.15g}",
    ]
    for il in range(int(np.max(model.mesh.element_layer)) + 1):
        lines.append(f"*SOLID SECTION, ELSET=LAYER{il + 1}, MATERIAL={MATERIAL_NAME}")
    return lines


STEPS = ("frequency", "transient")
INTERFACES = ("open", "bonded", "contact")
#: amplitude table: points per cycle of the instantaneous frequency (linear
#: interpolation of a sine between them is within 1 - cos(pi / 40) = 0.31 %)
POINTS_PER_CYCLE = 40
#: default increment: this many increments per period at excitation.f_end_hz
INCREMENTS_PER_PERIOD = 20
#: default Hilber-Hughes-Taylor parameter (ccx's default)
ALPHA = -0.05
_PAIRS_PER_LINE = 3  # (time, value) pairs per *AMPLITUDE data line: under 80 characters


@dataclass(frozen=True)
class InterfaceFaces:
    """Debonded faces of one interface: element ids (0-based) on either side."""

    interface: int  # 1-based
    lower: np.ndarray  # elements below, their top face S2 is the master surface
    upper: np.ndarray  # elements above, their bottom face S1 is the slave surface
    inner: np.ndarray  # the part of ``upper`` whose four bottom nodes are all duplicated


@dataclass(frozen=True)
class ContactMapping:
    """Our contact parameters of one interface, in ccx's terms (SI units).

    * ``slope_pa_per_m``: *SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR slope K
      = our eps_N, the pressure per unit penetration (ccx's face-to-face
      contact integrates K times the penetration over the slave faces; ours
      lumps it at the nodes with their tributary areas: the same for a
      uniform pressure);
    * ``mu``: the friction coefficient (ccx: one constant value);
    * ``normal_law`` and its parameters: the exponential law is ccx's and ABAQUS's
      PRESSURE-OVERCLOSURE=EXPONENTIAL (c0, p0), without slipdamp's linear
      continuation beyond k_max; the rough law has no pressure-overclosure form
      there and is refused;
    * ``gap_m``: the initial gap of every pair of the interface, ``*CLEARANCE``
      (one value per contact pair: a gap that varies over the interface is refused);
    * ``stick_slope_pa_per_m``: *FRICTION lambda, ccx's constant stick slope
      (shear stress per unit relative tangential displacement).  Ours is
      eps_T = min(mu p_N / gamma_crit, eps_T_max); lambda = eps_T_max, which
      equals ours wherever the cap acts, i.e. at p_N >= eps_T_max gamma_crit / mu
      (``cap_pressure_pa``).  Below that pressure ccx's stick is stiffer than
      ours: its elastic slip mu p_N / lambda is shorter than gamma_crit.
    """

    interface: int
    slope_pa_per_m: float
    mu: float
    stick_slope_pa_per_m: float
    elastic_slip_m: float
    cap_pressure_pa: float
    #: the normal law: "linear" (slope_pa_per_m) or "exponential" (below)
    normal_law: str = "linear"
    #: exponential law: clearance c0 (m) at which the pressure vanishes, pressure p0 (Pa) at
    #: zero clearance, and the tangent k_max (Pa/m) beyond which slipdamp continues it
    #: linearly (the deck's law has no such cap)
    clearance_m: float = 0.0
    pressure_pa: float = 0.0
    k_max_pa_per_m: float = 0.0
    #: the interface's initial gap g_0 (m), one value for all its pairs (*CLEARANCE)
    gap_m: float = 0.0


def interface_faces(model: Model) -> list[InterfaceFaces]:
    """The debonded faces of every interface that has contact pairs.

    A face between an element below and the element above it is debonded when
    the two do not share all four nodes (at least one node is duplicated); it
    is inner when all four are duplicated (none on the crack front).
    """
    mesh = model.mesh
    xyz = mesh.nodes[mesh.elements]  # (n_el, 8, 3)
    z_bottom, z_top = xyz[:, 0, 2], xyz[:, 4, 2]
    centre = xyz[:, :4, :2].mean(axis=1)
    tol = 1e-9 * max(float(np.ptp(mesh.x)), float(np.ptp(mesh.y)))
    out = []
    copies = set(model.pairs.upper.tolist())
    cell = np.round(centre / tol).astype(np.int64)  # in-plane position of each element
    for interface in np.unique(model.pairs.interface).tolist():
        zk = mesh.z[mesh.interface_k[interface - 1]]
        below = np.flatnonzero(np.isclose(z_top, zk, atol=tol))
        above = np.flatnonzero(np.isclose(z_bottom, zk, atol=tol))
        above_at = {tuple(cell[e]): e for e in above.tolist()}
        lower, upper = [], []
        for e in below.tolist():
            f = above_at[tuple(cell[e])]
            if set(mesh.elements[e, 4:].tolist()) != set(mesh.elements[f, :4].tolist()):
                lower.append(e)
                upper.append(f)
        inner = [f for f in upper if copies.issuperset(mesh.elements[f, :4].tolist())]
        out.append(
            InterfaceFaces(
                interface, np.array(lower, int), np.array(upper, int), np.array(inner, int)
            )
        )
    return out


def contact_mapping(cfg: Config, model: Model) -> list[ContactMapping]:
    """ccx contact parameters of each interface with pairs (see :class:`ContactMapping`).

    Raises InputError for what ccx's contact cannot express: a velocity-
    dependent coefficient (contact.mu_static != contact.mu_dynamic with
    contact.decay_s_per_m > 0), a clamping pressure, the rough normal law and
    an initial gap that varies over an interface (naming the [[debond]] entry).
    """
    c = cfg.contact
    if c.mu_s != c.mu_d and c.decay_s_per_m > 0:
        raise InputError(
            "contact.mu_static", "ccx has one constant friction coefficient; set contact.mu"
        )
    if c.clamping_pressure_mpa > 0:
        raise InputError("contact.clamping_pressure_mpa", "not exported to the deck; set it to 0")
    cp = contact_parameters(cfg, model)
    law = cp.normal_law
    if law.kind not in (LINEAR, EXPONENTIAL):
        raise InputError(
            "contact.normal_law",
            f"{KIND_NAMES[law.kind]!r} has no pressure-overclosure form in ccx or ABAQUS; "
            'export "linear" or "exponential"',
        )
    exponential = law.kind == EXPONENTIAL
    pairs = model.pairs
    mu = c.mu_d if c.decay_s_per_m > 0 else c.mu_s
    out = []
    for interface in np.unique(pairs.interface).tolist():
        sel = pairs.interface == interface
        eps_n, eps_t = cp.eps_n[sel], cp.eps_t_max[sel]
        if np.ptp(eps_n) > 1e-9 * eps_n.max() or np.ptp(eps_t) > 1e-9 * eps_t.max():
            raise InputError("mesh", f"interface {interface}: penalty not uniform")
        lam = float(eps_t[0])
        out.append(
            ContactMapping(
                interface=interface,
                slope_pa_per_m=float(eps_n[0]),
                mu=mu,
                stick_slope_pa_per_m=lam,
                elastic_slip_m=cp.gamma_crit,
                cap_pressure_pa=lam * cp.gamma_crit / mu if mu > 0 else math.inf,
                normal_law=KIND_NAMES[law.kind],
                clearance_m=law.length if exponential else 0.0,
                pressure_pa=law.pressure if exponential else 0.0,
                k_max_pa_per_m=law.k_max if exponential else 0.0,
                gap_m=_uniform_gap(cfg, pairs.gap[sel], interface),
            )
        )
    return out


#: gaps of one interface closer than this fraction of the largest are one gap (the
#: interpolation of equal values may differ in the last bits)
GAP_UNIFORMITY = 1e-9


def _uniform_gap(cfg: Config, gap: np.ndarray, interface: int) -> float:
    """The one initial gap (m) of an interface's pairs ``gap``; InputError naming the
    [[debond]] entry whose gap makes it vary (ccx's *CLEARANCE has one value)."""
    if gap.size == 0 or np.ptp(gap) <= GAP_UNIFORMITY * gap.max():
        return float(gap.max()) if gap.size else 0.0
    own = [(i, d) for i, d in enumerate(cfg.debond) if d.interface == interface]
    varying = next(((i, d) for i, d in own if d.gap_table is not None
                    or isinstance(d.gap_mm, list)), None)
    if varying is None:  # entries of one interface with different uniform gaps
        varying = next((i, d) for i, d in own if (d.gap_mm or 0.0) != (own[0][1].gap_mm or 0.0))
    i, d = varying
    key = f"debond.{i}.{'gap_table' if d.gap_table is not None else 'gap_mm'}"
    raise InputError(
        key,
        f"interface {interface}: the gap varies over the interface ({gap.min():.4g} to "
        f"{gap.max():.4g} m), and ccx's *CLEARANCE takes one value per contact pair; give "
        "one uniform gap_mm per interface",
    )


def amplitude_table(
    exc: Excitation, t_end: float, points_per_cycle: int = POINTS_PER_CYCLE
) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and unit force values s(t) / amplitude sampling the force on [0, t_end].

    Log sweep: equal steps of phase, ``points_per_cycle`` per cycle of the
    instantaneous frequency (so the table has points_per_cycle x cycles
    points, not that many per period of f_end over the whole sweep);
    harmonic: equal time steps, points_per_cycle per period; impulse:
    points_per_cycle points over the half sine, then one at t_end.  The values
    are :func:`slipdamp.excitation.signals.force` itself, so ccx's linear
    interpolation differs from our force by at most 1 - cos(pi /
    points_per_cycle) of the amplitude.

    >>> harmonic = Excitation(KIND_CODES["harmonic"], 2.0, 10.0, 10.0, 1.0, 0.0)
    >>> t, s = amplitude_table(harmonic, 0.1, 4)
    >>> t.round(4).tolist(), s.round(6).tolist()[:3]
    ([0.0, 0.025, 0.05, 0.075, 0.1], [0.0, 1.0, 0.0])
    """
    if t_end <= 0 or points_per_cycle < 2:
        raise ValueError("t_end must be > 0 and points_per_cycle >= 2")
    unit = exc._replace(amplitude=1.0)
    if exc.kind == KIND_CODES["log_sweep"]:  # phase phi(t) = f_i (2^(R t) - 1) / (R ln 2), inverted
        r = unit.rate
        phi_end = exc.f_start * (2.0 ** (r * t_end) - 1.0) / (r * math.log(2.0))
        phi = np.arange(math.ceil(phi_end * points_per_cycle)) / points_per_cycle
        t = np.log2(1.0 + phi * r * math.log(2.0) / exc.f_start) / r
    elif exc.kind == KIND_CODES["harmonic"]:
        t = np.arange(math.ceil(t_end * exc.f_start * points_per_cycle)) / (
            exc.f_start * points_per_cycle
        )
    else:
        t = np.linspace(0.0, min(exc.pulse, t_end), points_per_cycle + 1)
    t = np.append(t[t < t_end * (1 - 1e-12)], t_end)
    return t, np.array([force(float(ti), unit) for ti in t])


def _surface(name: str, elements: np.ndarray, face: str) -> list[str]:
    return [f"*SURFACE, NAME={name}, TYPE=ELEMENT", *(f"{e + 1}, {face}" for e in elements)]


def _interface_lines(cfg: Config, model: Model, interface: str) -> list[str]:
    lines: list[str] = []
    if not model.pairs.n_pairs:
        return lines
    faces = interface_faces(model)
    for f in faces:
        lines += _surface(f"IFACE{f.interface}_MASTER", f.lower, "S2")
        lines += _surface(f"IFACE{f.interface}_SLAVE", f.inner, "S1")
    if interface == "open":
        lines.append("** debonded surfaces are free (no contact): the 'open' limit")
    elif interface == "bonded":
        lines.append("** each pair tied, u_upper = u_lower: the 'stuck' (bonded) limit")
        at_rest = model.pairs.gap <= 0.0
        if not np.all(at_rest):
            lines.append(f"** {int(np.sum(~at_rest))} pairs held open by their initial gap "
                         "are left free, as in slipdamp's limits")
        lower = (model.pairs.lower[at_rest] + 1).tolist()
        upper = (model.pairs.upper[at_rest] + 1).tolist()
        lines += ["*EQUATION"] if lower else []
        for a, b in zip(lower, upper, strict=True):
            for dof in (1, 2, 3):
                lines += ["2", f"{b}, {dof}, 1., {a}, {dof}, -1."]
    else:
        for m in contact_mapping(cfg, model):
            name = f"IFACE{m.interface}"
            lines += [
                f"** interface {m.interface}: penalty eps_N {m.slope_pa_per_m:.6g} Pa/m; "
                f"mu {m.mu:.6g}",
                f"** stick slope = our cap eps_T_max; equal to ours for p_N >= "
                f"{m.cap_pressure_pa:.4g} Pa",
                f"** (elastic slip {m.elastic_slip_m:.4g} m)",
                f"*SURFACE INTERACTION, NAME={name}",
            ]
            if m.normal_law == "exponential":
                lines += [
                    f"** exponential law; slipdamp continues it linearly beyond the tangent "
                    f"{m.k_max_pa_per_m:.6g} Pa/m, the deck's law has no cap",
                    "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=EXPONENTIAL",
                    f"{m.clearance_m:.10g}, {m.pressure_pa:.10g}",
                ]
            else:
                lines += ["*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR",
                          f"{m.slope_pa_per_m:.10g}"]
            if m.mu > 0:  # ccx requires mu > 0: frictionless contact has no *FRICTION
                lines += ["*FRICTION", f"{m.mu:.10g}, {m.stick_slope_pa_per_m:.10g}"]
            lines += [
                f"*CONTACT PAIR, INTERACTION={name}, TYPE=SURFACE TO SURFACE",
                f"{name}_SLAVE, {name}_MASTER",
            ]
            if m.gap_m > 0:  # the initial gap of every pair, opening positive
                lines.append(f"*CLEARANCE, MASTER={name}_MASTER, SLAVE={name}_SLAVE, "
                             f"VALUE={m.gap_m:.10g}")
    return lines


def damping_lines(cfg: Config, model: Model, step: str = "transient") -> list[str]:
    """``*DAMPING, ALPHA=a, BETA=b``: the Rayleigh damping of every layer, global plus
    per-layer (solver/damping.py), one model-wide card; none without damping.

    ccx applies ``*DAMPING`` to the whole model wherever it stands (inside a
    ``*MATERIAL`` too), so for a transient ``step`` layers whose coefficients differ
    are refused (InputError naming ``material.rayleigh_alpha_per_s`` or
    ``material.rayleigh_beta_s``); a frequency step, which has no damping, gets a
    comment instead.
    """
    lr = layer_rayleigh(cfg, model_layers(model))
    for key, uniform in (("rayleigh_alpha_per_s", lr.uniform_alpha),
                         ("rayleigh_beta_s", lr.uniform_beta)):
        if not uniform and step == "frequency":
            return ["** per-layer Rayleigh damping left out: ccx's *DAMPING is model-wide, "
                    "and a *FREQUENCY step has no damping"]
        if not uniform:
            raise InputError(
                f"material.{key}",
                "layers with different Rayleigh coefficients: ccx's *DAMPING is model-wide "
                "(one alpha and beta for every layer); give equal values or use solver."
                f"{key}",
            )
    if not lr.any:
        return []
    return [f"*DAMPING, ALPHA={lr.alpha[0]:.10g}, BETA={lr.beta[0]:.10g}"]


def _amplitude_lines(t: np.ndarray, s: np.ndarray) -> list[str]:
    lines = ["*AMPLITUDE, NAME=FORCE"]
    for i in range(0, t.size, _PAIRS_PER_LINE):
        pairs = zip(t[i : i + _PAIRS_PER_LINE], s[i : i + _PAIRS_PER_LINE], strict=True)
        lines.append(", ".join(f"{a:.8g}, {b:.6g}" for a, b in pairs) + ",")
    return lines


def check_options(
    cfg: Config,
    step: str,
    interface: str,
    duration_s: float | None,
    dt_s: float | None,
) -> tuple[float, float]:
    """Validate the export options; return (duration, increment) in s (transient step).

    Raises InputError naming the CLI option (``--step``, ``--interface``,
    ``--duration-s``, ``--dt-s``) or the config key.
    """
    if step not in STEPS:
        raise InputError("--step", f"must be one of {', '.join(STEPS)}, got {step!r}")
    if interface not in INTERFACES:
        raise InputError(
            "--interface", f"must be one of {', '.join(INTERFACES)}, got {interface!r}"
        )
    if step == "frequency":
        if interface == "contact":
            raise InputError(
                "--interface",
                "contact needs --step transient (a frequency step would linearise the "
                "contact springs at zero gap); use open or bonded",
            )
        for name, value in (("--duration-s", duration_s), ("--dt-s", dt_s)):
            if value is not None:
                raise InputError(name, "applies to --step transient only")
        return math.nan, math.nan
    if cfg.excitation.gravity_m_s2 > 0:
        raise InputError("excitation.gravity_m_s2", "not exported to the deck; set it to 0")
    sweep = cfg.excitation.duration_s
    duration = sweep if duration_s is None else float(duration_s)
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError("--duration-s", f"must be > 0, got {duration_s}")
    if duration > sweep * (1 + 1e-12):
        raise InputError(
            "--duration-s", f"must not exceed excitation.duration_s = {sweep:g} s, got {duration:g}"
        )
    dt = 1.0 / (INCREMENTS_PER_PERIOD * cfg.excitation.f_end_hz) if dt_s is None else float(dt_s)
    if not (0 < dt <= duration and math.isfinite(dt)):
        raise InputError(
            "--dt-s", f"must be > 0 and at most the duration {duration:g} s, got {dt_s}"
        )
    return duration, dt


def inp_text(
    cfg: Config,
    model: Model,
    *,
    step: str = "frequency",
    interface: str = "open",
    duration_s: float | None = None,
    dt_s: float | None = None,
    alpha: float = ALPHA,
    mode_shapes: bool = False,
    title: str = "",
) -> str:
    """The deck of the model of ``cfg`` (see the module docstring), as a string.

    ``duration_s`` (default excitation.duration_s) and ``dt_s`` (default
    1 / (20 excitation.f_end_hz)) set the length and the largest increment of
    the transient step; ccx may cut an increment that does not converge (down
    to dt_s / 1000) and returns to dt_s after.  ``alpha`` is the HHT parameter;
    ``mode_shapes`` adds the mode shapes to a frequency step's .frd file.  Node
    and element ids are the 0-based indices of ``model.mesh`` plus one.
    """
    duration, dt = check_options(cfg, step, interface, duration_s, dt_s)
    if not -1.0 / 3.0 <= alpha <= 0.0:
        raise ValueError(f"alpha must lie in [-1/3, 0], got {alpha}")
    lines = heading_lines(title)
    lines.append(f"** interface: {interface}; step: {step}")
    lines += mesh_lines(model) + node_set_lines(model)
    lines += _interface_lines(cfg, model, interface)
    lines += material_lines(model)
    lines += damping_lines(cfg, model, step)
    lines += ["*BOUNDARY", "CLAMP, 1, 3"]
    if step == "frequency":
        lines += ["*STEP", "*FREQUENCY", f"{cfg.modes.count}"]
        lines += ["*NODE FILE", "U"] if mode_shapes else []
        lines.append("*END STEP")
        return "\n".join(lines) + "\n"
    exc = excitation_from_config(cfg)
    t, amp = amplitude_table(exc, duration)
    lines.append(
        f"** force history: {t.size} points, {POINTS_PER_CYCLE} per cycle of the "
        "instantaneous frequency"
    )
    lines += _amplitude_lines(t, amp)
    n_inc = math.ceil(duration / dt * (1 + 1e-9))
    lines += [
        f"*STEP, INC={10 * n_inc + 100}",
        f"*DYNAMIC, ALPHA={alpha:.6g}",
        f"{dt:.10g}, {duration:.10g}, {dt * 1e-3:.10g}, {dt:.10g}",
        "*CLOAD, AMPLITUDE=FORCE",
    ]
    load = exc.amplitude * model.load_direction
    lines += [f"LOAD, {c + 1}, {load[c]:.15g}" for c in range(3) if load[c] != 0.0]
    lines += ["*NODE PRINT, NSET=LOAD", "U", "*END STEP"]
    return "\n".join(lines) + "\n"


def write_inp(cfg: Config, model: Model, path: str | os.PathLike, **options) -> Path:
    """Write :func:`inp_text` (same keyword ``options``) to ``path`` atomically."""
    return write_text(path, inp_text(cfg, model, **options))
