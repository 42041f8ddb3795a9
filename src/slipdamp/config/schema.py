"""The configuration schema: every key, its unit, default and reason.

Keys carry their unit in the name (``_mm``, ``_hz``, ``_s``, ``_n``, ``_gpa``,
``_kg_m3``); values are converted to SI only where the model is built.  The
names docs/config.md lists are a public contract and must not change.

Type checks are strict (a string is not a number, a bool is not an int) and
NaN/inf are refused.  Relations between keys (layer list versus mesh, debond
rectangle versus interface, ...) are checked by :func:`check_consistency`,
which names the key at fault.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
    model_validator,
)

from ..errors import InputError


def mode_label(text: str) -> str:
    """The canonical spelling of a mode label: upper case, no blanks.

    Labels (modes/labels.py) are a kind letter and a number, B1, T1, L2, A1, O3;
    wherever a label is taken (``excitation.mode``, ``nlmodes --mode``) any case
    is accepted.

    >>> mode_label("b1"), mode_label(" t 2 ")
    ('B1', 'T2')
    """
    return "".join(text.split()).upper()


PositiveFloat = Annotated[float, Field(gt=0)]
Pair = Annotated[list[float], Field(min_length=2, max_length=2)]
Triple = Annotated[list[float], Field(min_length=3, max_length=3)]


class _Section(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)


class GeometrySection(_Section):
    """Cantilever of length L (x, clamped at x = 0), width W (y), layers in z."""

    length_mm: PositiveFloat = 300.0
    width_mm: PositiveFloat = 30.0
    #: layer thicknesses bottom to top; interface i lies on top of layer i
    layers_mm: Annotated[list[PositiveFloat], Field(min_length=1)] = [2.0, 4.0]
    #: fibre angle of each layer (material.kind = "orthotropic"): the ply's axis 1
    #: at this angle from x towards y (a rotation about z), one entry per layer;
    #: default (None) every layer at 0 (fibres along the span)
    ply_angles_deg: list[float] | None = None

    @property
    def layer_angles_deg(self) -> list[float]:
        """ply_angles_deg, or 0 for every layer when it is not given."""
        if self.ply_angles_deg is None:
            return [0.0] * len(self.layers_mm)
        return list(self.ply_angles_deg)


class MaterialSection(_Section):
    """Linear elastic material of every layer: isotropic, or an orthotropic ply.

    ``kind = "isotropic"`` (default): ``youngs_modulus_gpa``, ``poisson_ratio``
    and ``density_kg_m3``; the keys left out take their defaults (the paper's
    aluminium-like values).  ``kind`` itself is left out of the dump when it is
    "isotropic", so an isotropic config has the TOML and hash it has always had.

    ``kind = "orthotropic"``: the nine engineering constants of a ply in its
    material axes (1 the fibre, 2 across it in the ply plane, 3 through the
    thickness = z), all required, and ``density_kg_m3``.  Every layer is a ply
    of this material, its fibre at ``geometry.ply_angles_deg`` from x.  Poisson
    ratios follow ABAQUS and CalculiX, nu_ij = -e_j / e_i under a uniaxial stress
    s_i (so nu_ji = nu_ij E_j / E_i).  Keys of the other kind are refused, and so
    are constants whose compliance is not positive definite
    (:func:`check_consistency`, naming the key).

    Material damping of either kind: ``rayleigh_alpha_per_s`` and
    ``rayleigh_beta_s``, one entry per layer, give layer l the damping
    alpha_l M_l + beta_l K_l (M_l, K_l assembled over its elements), added to
    the global ``solver.rayleigh_*`` (solver/damping.py).
    """

    kind: Literal["isotropic", "orthotropic"] = "isotropic"
    youngs_modulus_gpa: PositiveFloat | None = None
    density_kg_m3: PositiveFloat = 2766.0
    poisson_ratio: Annotated[float, Field(gt=-1.0, lt=0.5)] | None = None
    e1_gpa: PositiveFloat | None = None
    e2_gpa: PositiveFloat | None = None
    e3_gpa: PositiveFloat | None = None
    g12_gpa: PositiveFloat | None = None
    g13_gpa: PositiveFloat | None = None
    g23_gpa: PositiveFloat | None = None
    nu12: float | None = None
    nu13: float | None = None
    nu23: float | None = None
    #: per-layer material damping C_l = alpha_l M_l + beta_l K_l (both kinds), one entry
    #: per layer bottom to top, added to solver.rayleigh_*; default (None) none.  Off by
    #: default like the global Rayleigh damping: the paper isolates friction
    #: (solver/damping.py; docs/config.md)
    rayleigh_alpha_per_s: list[Annotated[float, Field(ge=0)]] | None = None
    rayleigh_beta_s: list[Annotated[float, Field(ge=0)]] | None = None

    #: defaults of the isotropic keys, filled in when kind is "isotropic"
    ISOTROPIC_DEFAULTS: ClassVar[dict[str, float]] = {
        "youngs_modulus_gpa": 69.0,
        "poisson_ratio": 0.3,
    }
    ORTHOTROPIC_KEYS: ClassVar[tuple[str, ...]] = (
        "e1_gpa", "e2_gpa", "e3_gpa", "g12_gpa", "g13_gpa", "g23_gpa", "nu12", "nu13", "nu23",
    )

    @model_validator(mode="before")
    @classmethod
    def _isotropic_defaults(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("kind", "isotropic") == "isotropic":
            return {**cls.ISOTROPIC_DEFAULTS, **data}
        return data

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict:
        out = handler(self)
        if self.kind == "isotropic":
            out.pop("kind", None)
        return out

    def key_mixed_in(self) -> str | None:
        """The first key given that belongs to the other kind, or None."""
        if self.kind == "orthotropic":
            other = tuple(self.ISOTROPIC_DEFAULTS)
        else:
            other = self.ORTHOTROPIC_KEYS
        return next((k for k in other if getattr(self, k) is not None), None)

    def compliance_fault(self) -> tuple[str, str] | None:
        """(key, reason) if the orthotropic compliance is not positive definite, else None.

        With r_12 = nu12 sqrt(E2 / E1), r_13 = nu13 sqrt(E3 / E1), r_23 = nu23
        sqrt(E3 / E2), the normal block of the compliance scaled to a unit
        diagonal is [[1, -r_12, -r_13], [-r_12, 1, -r_23], [-r_13, -r_23, 1]]; with
        positive moduli S is positive definite iff every |r_ij| < 1 and
        1 - r_12^2 - r_13^2 - r_23^2 - 2 r_12 r_13 r_23 > 0.  The key named is
        the Poisson ratio with the largest |r_ij| (nearest its bound).
        """
        e1, e2, e3 = self.e1_gpa, self.e2_gpa, self.e3_gpa
        r = {
            "nu12": self.nu12 * (e2 / e1) ** 0.5,
            "nu13": self.nu13 * (e3 / e1) ** 0.5,
            "nu23": self.nu23 * (e3 / e2) ** 0.5,
        }
        worst = max(r, key=lambda k: abs(r[k]))
        bounds = {"nu12": ("E1", "E2"), "nu13": ("E1", "E3"), "nu23": ("E2", "E3")}
        for k, v in r.items():
            if not abs(v) < 1.0:
                a, b = bounds[k]
                return k, (
                    f"{getattr(self, k)} gives a compliance that is not positive definite: "
                    f"|{k}| must be below sqrt({a} / {b})"
                )
        det = 1.0 - r["nu12"] ** 2 - r["nu13"] ** 2 - r["nu23"] ** 2
        det -= 2.0 * r["nu12"] * r["nu13"] * r["nu23"]
        if not det > 0.0:
            return worst, (
                f"{getattr(self, worst)} (with nu12 = {self.nu12}, nu13 = {self.nu13}, "
                f"nu23 = {self.nu23}) gives a compliance that is not positive definite: "
                f"1 - r12^2 - r13^2 - r23^2 - 2 r12 r13 r23 = {det:.3g}, "
                "r_ij = nu_ij sqrt(E_j / E_i)"
            )
        return None


class MeshSection(_Section):
    """Structured hexahedral mesh: nx x ny elements in plane, nz_per_layer[i] in layer i."""

    nx: Annotated[int, Field(ge=1)] = 60
    ny: Annotated[int, Field(ge=1)] = 6
    nz_per_layer: Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=1)] = [1, 2]


class DebondSection(_Section):
    """A debonded rectangle [x_mm] x [y_mm] on interface ``interface`` (1 = lowest).

    Its pairs' initial normal gap g_0 (mm, an opening is positive; contact
    closes where g_N + g_0 < 0, g_N the twins' relative normal displacement;
    docs/contact.md, "Initial gaps"), default 0, given by at most one of:

    * ``gap_mm = g``: uniform;
    * ``gap_mm = [g_x0, g_x1]``: linear in x from x_mm[0] to x_mm[1];
    * ``gap_mm = [[g_00, g_01], [g_10, g_11]]``: bilinear, g_ij at
      (x_mm[i], y_mm[j]);
    * ``gap_table = [[x_mm, y_mm, gap_mm], ...]``: at least 3 points not on
      one line, in beam coordinates, interpolated linearly on their Delaunay
      triangles, the nearest point's gap outside their hull (model/gaps.py).

    Negative gaps (an initial interference) are refused: a preload is
    ``contact.clamping_pressure_mpa``.
    """

    interface: Annotated[int, Field(ge=1)]
    x_mm: Pair
    y_mm: Pair
    gap_mm: float | Pair | Annotated[list[Pair], Field(min_length=2, max_length=2)] | None = None
    gap_table: Annotated[list[Triple], Field(min_length=3)] | None = None

    @field_validator("gap_mm", mode="before")
    @classmethod
    def _gap_form(cls, value: Any) -> Any:
        """A number, [g_x0, g_x1] or [[g_00, g_01], [g_10, g_11]] (numbers, not bools)."""
        if value is None:
            return value

        def number(v):
            return isinstance(v, int | float) and not isinstance(v, bool)

        if number(value):
            return value
        if isinstance(value, list) and len(value) == 2:
            if all(number(v) for v in value):
                return value
            if all(isinstance(r, list) and len(r) == 2 and all(number(v) for v in r)
                   for r in value):
                return value
        raise ValueError("must be a number, [g_x0, g_x1] or [[g_00, g_01], [g_10, g_11]] (mm)")


class ContactSection(_Section):
    """Penalty contact with Coulomb friction on the debonded surfaces (docs/contact.md).

    ``mu`` sets both the static and dynamic coefficient; ``mu_static`` and
    ``mu_dynamic`` override it separately for the velocity law of paper Eq. 16,
    mu(v) = mu_D + (mu_S - mu_D) exp(-d_C |v|), d_C = ``decay_s_per_m``.
    The elastic slip gamma_crit is given either as a fraction of the
    characteristic interface length (the paper's and ABAQUS's definition) or
    as an absolute length; when neither is given the absolute default of
    :data:`DEFAULT_ELASTIC_SLIP_MM` applies (see docs/model.md for the reason).
    """

    mu: Annotated[float, Field(ge=0)] = 1.1
    mu_static: Annotated[float, Field(ge=0)] | None = None
    mu_dynamic: Annotated[float, Field(ge=0)] | None = None
    decay_s_per_m: Annotated[float, Field(ge=0)] = 0.0
    elastic_slip_fraction: Annotated[float, Field(gt=0, lt=1)] | None = None
    elastic_slip_mm: PositiveFloat | None = None
    #: multiplier of the normal penalty eps_N = penalty_scale * E / h (per unit area);
    #: 0.001 (3.45e10 Pa/m on the default mesh) is the stiffness of a real light
    #: rough contact, and its closings last ~20 us, resolved by both solvers
    #: (docs/contact.md, "Normal penalty"; docs/reduced.md, "The normal penalty")
    penalty_scale: PositiveFloat = 0.001
    #: cap of the stick stiffness eps_T,max = stick_penalty_scale * E / h (per unit
    #: area); 0.1 keeps a stuck interface as stiff in shear as the bonded one
    #: (a debond held shut peaks within 0.2 % of the bonded B1; tests/system/test_run.py)
    stick_penalty_scale: PositiveFloat = 0.1
    #: uniform pressure pressing the layers together on every debonded pair
    clamping_pressure_mpa: Annotated[float, Field(ge=0)] = 0.0
    #: pressure against overclosure (contact/normal.py, docs/contact.md "Normal laws"):
    #: "linear" the penalty eps_N (penalty_scale); "exponential" ABAQUS's law
    #: (clearance_um, pressure_at_contact_mpa); "rough" Greenwood-Williamson
    #: (rms_roughness_um, asperity_density_per_mm2, asperity_radius_um)
    normal_law: Literal["linear", "exponential", "rough"] = "linear"
    #: exponential law: clearance c0 at which the pressure vanishes, pressure p0 at zero
    clearance_um: PositiveFloat | None = None
    pressure_at_contact_mpa: PositiveFloat | None = None
    #: rough law: summit height scale sigma (the rms roughness), summits per mm^2, radius
    rms_roughness_um: PositiveFloat | None = None
    asperity_density_per_mm2: PositiveFloat | None = None
    asperity_radius_um: PositiveFloat | None = None
    #: exponential and rough laws: their normal stiffness dp/dh is continued linearly
    #: from where it reaches max_normal_stiffness_scale * E / h_min; default (None) 0.1,
    #: the stick cap's default scale (the stable step already holds springs that stiff)
    max_normal_stiffness_scale: PositiveFloat | None = None
    #: stick stiffness: "elastic_slip" eps_T = mu p_N / gamma_crit (default), or
    #: "mindlin" eps_T = 2 (1 - nu) / (2 - nu) dp_N / dh (no elastic slip key then)
    tangential_stiffness: Literal["elastic_slip", "mindlin"] = "elastic_slip"

    #: the keys each normal law needs (and only it takes)
    NORMAL_LAW_KEYS: ClassVar[dict[str, tuple[str, ...]]] = {
        "linear": (),
        "exponential": ("clearance_um", "pressure_at_contact_mpa"),
        "rough": ("rms_roughness_um", "asperity_density_per_mm2", "asperity_radius_um"),
    }

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict:
        # the default laws are left out, so a config without them has the TOML and
        # hash it has always had
        out = handler(self)
        if self.normal_law == "linear":
            out.pop("normal_law", None)
        if self.tangential_stiffness == "elastic_slip":
            out.pop("tangential_stiffness", None)
        return out

    @property
    def mu_s(self) -> float:
        return self.mu if self.mu_static is None else self.mu_static

    @property
    def mu_d(self) -> float:
        return self.mu if self.mu_dynamic is None else self.mu_dynamic


#: Absolute elastic slip used when none is configured: 10 nm.  With the paper's
#: fractional definition (0.005 x element length = 25 um) the default 1-N case never
#: leaves the elastic branch (docs/contact.md).
DEFAULT_ELASTIC_SLIP_MM = 1.0e-5


class ExcitationSection(_Section):
    """Force at ``point_mm`` along ``direction``; default a log sine sweep (paper Eqs 21-22)."""

    kind: Literal["log_sweep", "harmonic", "impulse", "free_decay"] = "log_sweep"
    amplitude_n: PositiveFloat = 1.0
    f_start_hz: PositiveFloat = 5.0
    f_end_hz: PositiveFloat = 5000.0
    duration_s: PositiveFloat = 2.0
    #: load point; default (None) is the free-end top corner (L, W, top)
    point_mm: Triple | None = None
    #: unit vector of the force (normalised on use)
    direction: Triple = [0.0, 0.0, 1.0]
    #: frequency of kind = "harmonic"; default (None) is f_start_hz
    frequency_hz: PositiveFloat | None = None
    #: length of the half-sine of kind = "impulse" (flat spectrum up to ~0.6 / tau)
    pulse_duration_s: PositiveFloat = 1.0e-4
    #: gravity along -z (0 = off); the run starts from the static equilibrium
    gravity_m_s2: Annotated[float, Field(ge=0)] = 0.0
    #: kind = "free_decay": the stuck-limit mode the beam starts from (a label of
    #: ``slipdamp modes``: B1, B2, T1, ..., in any case), at rest, no force after t = 0
    mode: str = "B1"
    #: kind = "free_decay": the load point's initial displacement along ``direction``
    #: added to the static equilibrium (mm); 0.5 mm is where B1 of a 20 % debond
    #: slips most (docs/nonlinear.md, backbones)
    initial_amplitude_mm: PositiveFloat = 0.5


    @field_validator("mode", mode="before")
    @classmethod
    def _mode_label(cls, v: Any) -> Any:
        return mode_label(v) if isinstance(v, str) else v


class SolverSection(_Section):
    """Transient solver choice and its health limits."""

    kind: Literal["explicit", "reduced"] = "explicit"
    #: dt = time_step_safety * 2 / omega_max (values > 1 only for stability tests)
    time_step_safety: Annotated[float, Field(gt=0, le=2)] = 0.9
    checkpoint_interval_s: PositiveFloat = 60.0
    #: relative energy balance error that stops a run as failed
    max_energy_error: PositiveFloat = 0.02
    #: Rayleigh damping C = alpha M + beta K (off by default: the paper isolates friction)
    rayleigh_alpha_per_s: Annotated[float, Field(ge=0)] = 0.0
    rayleigh_beta_s: Annotated[float, Field(ge=0)] = 0.0
    #: reduced solver only: constant modal damping ratios zeta_i, c_i = 2 zeta_i omega_i in
    #: the equation of each kept open-interface mode (added to the Rayleigh damping), in
    #: [0, 1): one number for every mode, or a list in the order of the kept modes (lowest
    #: first; the modes above the list's end take its last entry).  Default (None) none
    modal_damping_ratio: float | list[float] | None = None
    #: explicit solver only: numerical damping beta_num K (v - vbar), this fraction of
    #: critical at omega_max, acting above numerical_damping_above_hz only (vbar: the
    #: velocity low-passed there).  Off by default: at the default normal penalty the
    #: undamped scheme does not chatter (balance 0.002 %), and the damping would take
    #: 0.2-0.4 mJ of the sweep's dissipation.  0.2 removes the contact chatter of an
    #: element-scale penalty (penalty_scale 0.1; solver/explicit/numerical_damping.py,
    #: docs/reduced.md "The explicit reference")
    numerical_damping_ratio: Annotated[float, Field(ge=0, lt=1)] = 0.0
    #: corner of that high-pass; default (None) 10 x f_end_hz; 0 = plain beta_num K v
    numerical_damping_above_hz: Annotated[float, Field(ge=0)] | None = None
    #: reduced solver: modes of the open interface kept up to this frequency;
    #: default (None) 0.75 x the record's sample rate (3 x f_end at the default rate)
    mode_cutoff_hz: PositiveFloat | None = None
    #: reduced solver: time steps per recorded sample (dt = 1 / (fs x this));
    #: 16 (3.125 us at 20 kHz) from the convergence study in docs/reduced.md
    reduced_steps_per_sample: Annotated[int, Field(ge=1, le=1000)] = 16
    #: reduced solver: Newton stops when max |r| < this x contact elastic slip
    #: (at most 10 nm: solver/reduced/problem.py NEWTON_LENGTH_MAX_M); 3e-3 (3e-11 m by
    #: default) from the tolerance study in docs/reduced.md
    newton_tolerance: Annotated[float, Field(gt=0, le=1)] = 3.0e-3
    newton_max_iterations: Annotated[int, Field(ge=1, le=1000)] = 50

    @field_validator("modal_damping_ratio", mode="before")
    @classmethod
    def _ratios(cls, value: Any) -> Any:
        """A number or a non-empty list of numbers, each in [0, 1) (not a bool)."""
        if value is None:
            return value
        items = value if isinstance(value, list) else [value]
        if not items:
            raise ValueError("must be a number or a non-empty list of numbers")
        for v in items:
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError("must be a number or a list of numbers")
            if not 0.0 <= v < 1.0:
                raise ValueError("each ratio must lie in [0, 1)")
        return value


#: default anti-alias corner as a fraction of the sample rate: 7 kHz at 20 kHz, flat
#: to 5 kHz with the solvers' 8th-order Butterworth (solver/common.py)
ANTIALIAS_PER_SAMPLE_RATE = 0.35


class OutputSection(_Section):
    """Recorded sample rate (default 4 x excitation.f_end_hz) and its anti-alias filter."""

    sample_rate_hz: PositiveFloat | None = None
    #: cut-off of the anti-alias low-pass applied at every explicit step;
    #: default (None) 0.35 x sample_rate_hz (7 kHz at 20 kHz: flat to 5 kHz)
    antialias_hz: PositiveFloat | None = None


class ModesSection(_Section):
    """Modal analysis: number of modes computed per linear limit."""

    count: Annotated[int, Field(ge=1, le=500)] = 16


class Config(_Section):
    """A complete, validated slipdamp configuration."""

    geometry: GeometrySection = GeometrySection()
    material: MaterialSection = MaterialSection()
    mesh: MeshSection = MeshSection()
    debond: list[DebondSection] = []
    contact: ContactSection = ContactSection()
    excitation: ExcitationSection = ExcitationSection()
    solver: SolverSection = SolverSection()
    output: OutputSection = OutputSection()
    modes: ModesSection = ModesSection()

    # -- derived values (SI) -------------------------------------------------
    @property
    def load_point_mm(self) -> list[float]:
        if self.excitation.point_mm is not None:
            return list(self.excitation.point_mm)
        g = self.geometry
        return [g.length_mm, g.width_mm, float(sum(g.layers_mm))]

    @property
    def sample_rate_hz(self) -> float:
        if self.output.sample_rate_hz is not None:
            return self.output.sample_rate_hz
        return 4.0 * self.excitation.f_end_hz

    @property
    def antialias_hz(self) -> float:
        """Corner of the record's anti-alias filter: output.antialias_hz, default
        ANTIALIAS_PER_SAMPLE_RATE x the sample rate (the record's resolvable band)."""
        if self.output.antialias_hz:
            return self.output.antialias_hz
        return ANTIALIAS_PER_SAMPLE_RATE * self.sample_rate_hz


_TOL = 1e-9


def _check_gap(d: DebondSection, key: str) -> None:
    """A debond's gap: one form, no negative value, a table of >= 3 distinct points not
    on one line (its Delaunay triangulation exists)."""
    if d.gap_mm is not None and d.gap_table is not None:
        raise InputError(f"{key}.gap_table", "give gap_mm or gap_table, not both")
    if d.gap_mm is not None:
        flat = d.gap_mm if isinstance(d.gap_mm, list) else [d.gap_mm]
        flat = [v for row in flat for v in (row if isinstance(row, list) else [row])]
        if min(flat) < 0.0:
            raise InputError(
                f"{key}.gap_mm",
                f"{d.gap_mm} has a negative gap (an initial interference is not modelled; "
                "give a preload as contact.clamping_pressure_mpa)",
            )
    if d.gap_table is not None:
        if min(row[2] for row in d.gap_table) < 0.0:
            raise InputError(
                f"{key}.gap_table",
                "has a negative gap (an initial interference is not modelled; give a preload "
                "as contact.clamping_pressure_mpa)",
            )
        xy = [(row[0], row[1]) for row in d.gap_table]
        if len(set(xy)) < len(xy):
            raise InputError(f"{key}.gap_table", "gives one (x_mm, y_mm) point twice")
        x0, y0 = xy[0]
        span = max(abs(x - x0) + abs(y - y0) for x, y in xy)
        area2 = max(abs((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))
                    for x1, y1 in xy for x2, y2 in xy)
        if not area2 > _TOL * span * span:
            raise InputError(
                f"{key}.gap_table", "needs at least 3 points that are not on one line"
            )


def _check_contact_laws(c: ContactSection) -> None:
    """Each normal law's keys given, and none of another's; Mindlin without elastic slip."""
    for law, keys in c.NORMAL_LAW_KEYS.items():
        for k in keys:
            given = getattr(c, k) is not None
            if law == c.normal_law and not given:
                raise InputError(f"contact.{k}", f'missing (contact.normal_law = "{law}")')
            if law != c.normal_law and given:
                raise InputError(
                    f"contact.{k}",
                    f'is a key of contact.normal_law = "{law}", not "{c.normal_law}"',
                )
    if c.normal_law == "linear" and c.max_normal_stiffness_scale is not None:
        raise InputError(
            "contact.max_normal_stiffness_scale",
            'caps the exponential and rough laws; the linear law\'s stiffness is '
            "contact.penalty_scale",
        )
    if c.tangential_stiffness == "mindlin":
        for k in ("elastic_slip_mm", "elastic_slip_fraction"):
            if getattr(c, k) is not None:
                raise InputError(
                    f"contact.{k}",
                    'the elastic slip follows from the stick stiffness with '
                    'contact.tangential_stiffness = "mindlin"',
                )


def check_consistency(cfg: Config) -> Config:
    """Check the relations between keys; raise :class:`InputError` naming the key."""
    g, m = cfg.geometry, cfg.mesh
    n_layers = len(g.layers_mm)
    if len(m.nz_per_layer) != n_layers:
        raise InputError(
            "mesh.nz_per_layer",
            f"has {len(m.nz_per_layer)} entries but geometry.layers_mm has {n_layers} layers",
        )
    mat = cfg.material
    mixed = mat.key_mixed_in()
    if mixed is not None:
        raise InputError(
            f"material.{mixed}",
            f'is not a key of material.kind = "{mat.kind}"'
            + ('; set material.kind = "orthotropic"' if mat.kind == "isotropic" else ""),
        )
    if mat.kind == "orthotropic":
        missing = next((k for k in mat.ORTHOTROPIC_KEYS if getattr(mat, k) is None), None)
        if missing is not None:
            raise InputError(f"material.{missing}", 'missing (material.kind = "orthotropic")')
        fault = mat.compliance_fault()
        if fault is not None:
            raise InputError(f"material.{fault[0]}", fault[1])
    if g.ply_angles_deg is not None:
        if len(g.ply_angles_deg) != n_layers:
            raise InputError(
                "geometry.ply_angles_deg",
                f"has {len(g.ply_angles_deg)} entries but geometry.layers_mm has "
                f"{n_layers} layers",
            )
        if mat.kind == "isotropic" and any(a != 0.0 for a in g.ply_angles_deg):
            raise InputError(
                "geometry.ply_angles_deg",
                'an isotropic layer has no fibre direction; set material.kind = "orthotropic"',
            )
    for name in ("rayleigh_alpha_per_s", "rayleigh_beta_s"):
        values = getattr(mat, name)
        if values is not None and len(values) != n_layers:
            raise InputError(
                f"material.{name}",
                f"has {len(values)} entries but geometry.layers_mm has {n_layers} layers",
            )
    if cfg.solver.modal_damping_ratio is not None and cfg.solver.kind != "reduced":
        raise InputError(
            "solver.modal_damping_ratio",
            f'is a damping of the reduced solver\'s modes; solver.kind = "{cfg.solver.kind}" '
            'has none (use material.rayleigh_alpha_per_s / rayleigh_beta_s, or solver.kind = '
            '"reduced")',
        )
    L, W = g.length_mm, g.width_mm
    for i, d in enumerate(cfg.debond):
        key = f"debond[{i}]"
        if d.interface > n_layers - 1:
            raise InputError(
                f"{key}.interface",
                f"is {d.interface} but a {n_layers}-layer beam has interfaces 1..{n_layers - 1}",
            )
        for name, (a, b), top in (("x_mm", d.x_mm, L), ("y_mm", d.y_mm, W)):
            if not b > a:
                raise InputError(f"{key}.{name}", f"[{a}, {b}] has zero or negative extent")
            if a < -_TOL * top or b > top * (1 + _TOL):
                raise InputError(
                    f"{key}.{name}", f"[{a}, {b}] lies outside the interface [0, {top}]"
                )
        _check_gap(d, key)
    c = cfg.contact
    _check_contact_laws(c)
    if c.mu_s < c.mu_d:
        raise InputError(
            "contact.mu_static", f"{c.mu_s} is below contact.mu_dynamic {c.mu_d}"
        )
    if c.elastic_slip_fraction is not None and c.elastic_slip_mm is not None:
        raise InputError(
            "contact.elastic_slip_mm",
            "give contact.elastic_slip_fraction or elastic_slip_mm, not both",
        )
    e = cfg.excitation
    if e.kind == "log_sweep" and not e.f_end_hz > e.f_start_hz:
        raise InputError(
            "excitation.f_end_hz", f"{e.f_end_hz} must exceed excitation.f_start_hz {e.f_start_hz}"
        )
    x, y, z = cfg.load_point_mm
    H = float(sum(g.layers_mm))
    for name, v, top in (("x", x, L), ("y", y, W), ("z", z, H)):
        if v < -_TOL * top or v > top * (1 + _TOL):
            raise InputError(
                "excitation.point_mm", f"{name} = {v} mm lies outside the beam [0, {top}] mm"
            )
    if sum(v * v for v in e.direction) == 0.0:
        raise InputError("excitation.direction", "is the zero vector")
    fs = cfg.sample_rate_hz
    if fs < 2.0 * e.f_end_hz:
        raise InputError(
            "output.sample_rate_hz",
            f"{fs} Hz is below twice excitation.f_end_hz ({2 * e.f_end_hz} Hz)",
        )
    fa = cfg.output.antialias_hz
    if fa is not None and not fa < 0.5 * fs:
        raise InputError(
            "output.antialias_hz", f"{fa} Hz must be below half the sample rate ({0.5 * fs} Hz)"
        )
    return cfg
