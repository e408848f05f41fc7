"""Tire parameters as frozen dataclasses (SI units throughout).

The lattice of MODEL.md section 4 has eight spring and damper values: for the
tread area and for the sidewalls, an elongation stiffness k with damping gamma
and a bending stiffness k' with damping gamma'.  They are given here as mesh
independent membrane moduli (N/m) and damping times (s), from which the
springs of any mesh follow (`mjtire.lattice.layout.body_layout`), so that
refining the mesh refines the same tire.  For the default 100 x 10 mesh
(`Tire().body.describe_springs()`):

    tread    k  = 6.72e6 N/m   gamma  = 336 N s/m   (x, along the circumference)
    tread    k' = 2.38e5 N/m   gamma' = 47.6 N s/m  (x, between tread rows)
    sidewall k  = 9.21e3 N/m   gamma  = 3.22 N s/m  (y, across the sidewall)
    sidewall k' = 4.87e3 N/m   gamma' = 2.44 N s/m  (x, across the sidewall)

Default passenger tire (205/55 R16-like) and the targets it was chosen for
(the ranges are checked by tests/test_tire.py; the current values are pinned
as regression guards in tests/regression_values.toml; figures in README.md):

- longitudinal slip stiffness 20-30 F_N per unit slip near 4 kN (22.8 at
  4 kN and 0.15 MPa mean footprint pressure),
- cornering stiffness 50-100 kN/rad at 4 kN (69 kN/rad, same conditions),
- lowest in-plane rotational mode 30-50 Hz (36.2 Hz), lowest lateral mode
  40-60 Hz (49.9 Hz), damping ratios of a few percent (5.6 %, 5.5 %),
- mu-slip curve at 27 m/s, 80 C, 2000 N, 0.1 MPa (rectangle) peaking near
  mu 1.1 at a slip of 0.05-0.06 (1.10 at 0.045 with the theory's compound,
  1.07 at 0.05; 1.14 at 0.05 with the placeholder).

The tread's effective shear modulus sets the slip of the mu-slip peak
(blocks stick longer on a softer tread) and the slip stiffness; D sets how
long a block rides on the cold branch and with it the peak's height.  Both
targets hold together only with the footprint pressure of the stiffness
target at 0.15 MPa, as in the paper's size study (0.1-0.3 MPa).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np


class ParameterError(ValueError):
    """A parameter is out of range or malformed.  `field` names it."""

    def __init__(self, field_name: str, problem: str):
        super().__init__(f"{field_name}: {problem}")
        self.field = field_name
        self.problem = problem

    def __reduce__(self):  # picklable, so that a worker process can report it
        return (type(self), (self.field, self.problem))


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _positive(name: str, value: float) -> None:
    if not (_is_number(value) and value > 0):
        raise ParameterError(name, f"must be a positive number, got {value!r}")


def _nonneg(name: str, value: float) -> None:
    if not (_is_number(value) and value >= 0):
        raise ParameterError(name, f"must be a non-negative number, got {value!r}")


def _posint(name: str, value: int, minimum: int = 1) -> None:
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= minimum):
        raise ParameterError(name, f"must be an integer >= {minimum}, got {value!r}")


def _coerce(field: dataclasses.Field, value):
    """TOML integers where floats are expected (pressure_Pa = 100000) become floats."""
    if field.type.startswith("float") and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


class _Params:
    """Shared helpers: `from_dict` with a clear error for unknown keys."""

    @classmethod
    def from_dict(cls, data: dict[str, Any], prefix: str = ""):
        names = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, value in data.items():
            if key not in names:
                raise ParameterError(prefix + key, f"unknown key (known: {', '.join(sorted(names))})")
            kwargs[key] = _coerce(names[key], value)
        try:
            obj = cls(**kwargs)
        except TypeError as exc:  # wrong types reach the dataclass
            raise ParameterError(prefix.rstrip(".") or cls.__name__, str(exc)) from None
        obj.validate(prefix)
        return obj

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class LatticeParams(_Params):
    """The tire body: an unrolled sheet of Nx x Ny blocks (MODEL.md section 4).

    Rows across the sheet: `ny_sidewall` rows of each sidewall, then
    `ny_tread` rows of the tread area (belt and tread base), then the other
    sidewall.  The rim rows j = 0 and j = Ny + 1 are not counted.
    """

    radius_m: float = 0.316
    """Unloaded outer radius; the circumference 2 pi R is the sheet's length."""
    tread_width_m: float = 0.2
    """Width of the tread area (the rows that can touch the road)."""
    sidewall_height_m: float = 0.11
    """Height of each sidewall, the sheet's extent from rim to tread edge."""
    mass_tread_kg: float = 5.5
    """Mass of the tread area (belt, cap plies, tread rubber)."""
    mass_sidewall_kg: float = 2.5
    """Mass of both sidewalls together."""
    nx: int = 100
    ny_tread: int = 6
    ny_sidewall: int = 2
    # Eight spring/damper values (membrane moduli in N/m, damping times in s).
    tread_elongation_N_per_m: float = 4.0e6
    """k of the tread area: circumferential and lateral stretching of the belt."""
    tread_elongation_damping_s: float = 5.0e-5
    """gamma = k * this, for the tread area's elongation springs."""
    tread_bending_N_per_m: float = 4.0e5
    """k' of the tread area: in-plane shear (x) and lateral bending (y) of the belt."""
    tread_bending_damping_s: float = 2.0e-4
    sidewall_elongation_N_per_m: float = 1.7e4
    """k of the sidewalls; across the sidewall it sets the lateral mode."""
    sidewall_elongation_damping_s: float = 3.5e-4
    sidewall_bending_N_per_m: float = 9.0e3
    """k' of the sidewalls; across the sidewall it sets the rotational mode."""
    sidewall_bending_damping_s: float = 5.0e-4

    @property
    def ny(self) -> int:
        return self.ny_tread + 2 * self.ny_sidewall

    @property
    def circumference_m(self) -> float:
        return 2.0 * math.pi * self.radius_m

    def validate(self, prefix: str = "") -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in ("nx", "ny_tread"):
                _posint(prefix + f.name, v, 4 if f.name == "nx" else 1)
            elif f.name == "ny_sidewall":
                _posint(prefix + f.name, v, 1)
            elif f.name.endswith("_s"):
                _nonneg(prefix + f.name, v)
            else:
                _positive(prefix + f.name, v)


@dataclass(frozen=True)
class TreadParams(_Params):
    """Tread blocks: columns of thin viscoelastic slices (MODEL.md section 5).

    Each slice joins the next by a Kelvin-Voigt spring in shear,
    k = G A n / h and gamma = k * damping_s, with G varying linearly from
    `shear_modulus_top_Pa` (belt side) to `shear_modulus_bottom_Pa` (road side).
    """

    height_m: float = 0.008
    shear_modulus_top_Pa: float = 0.4e6
    shear_modulus_bottom_Pa: float = 0.4e6
    """Effective shear modulus of the patterned tread: rubber of G ~ 1.5 MPa
    softened by voids, sipes and block bending.  Sets the slip stiffness
    (brush estimate G w L^2 / 2h) and with it the slip of the mu-slip peak."""
    damping_s: float = 8.4e-5
    """Kelvin-Voigt time; gives ~15 % damping of the block's first mode (~570 Hz)."""
    density_kg_per_m3: float = 1200.0
    n_slices: int = 10
    columns_per_block: int = 4
    """Tread columns per body block along the circumference: the footprint
    needs a finer pitch than the carcass (4 gives 4.96 mm at the default)."""
    trail_decay_times: float = 0.0
    """How long a column stays integrated after it leaves the footprint, in
    decay times of its first mode (at least 2 pitches): 0 drops it soon after
    (its momentum goes to the body; mu moves by < 0.3 %), 1 follows its
    ringing, for a tread block's history."""

    def validate(self, prefix: str = "") -> None:
        for name in ("height_m", "shear_modulus_top_Pa", "shear_modulus_bottom_Pa", "density_kg_per_m3"):
            _positive(prefix + name, getattr(self, name))
        _nonneg(prefix + "damping_s", self.damping_s)
        _nonneg(prefix + "trail_decay_times", self.trail_decay_times)
        _posint(prefix + "n_slices", self.n_slices, 1)
        _posint(prefix + "columns_per_block", self.columns_per_block, 1)


@dataclass(frozen=True)
class FrictionParams(_Params):
    """The cold-hot friction law (MODEL.md section 2).

    `compound` names a shipped compound (`mjtire.friction.COMPOUNDS`:
    "passenger", from the full theory for a tread compound on asphalt, or
    "placeholder"); `branches_csv` a user's file (see
    `mjtire.friction.load_branches` for the columns).  Either gives mu_cold
    and mu_hot against log10 v and T0.
    """

    compound: str = "passenger"
    branches_csv: str | None = None
    D_m: float | None = None
    """Macroasperity contact diameter; None takes the branches file's value."""
    r0_over_D: float = 0.2
    temperature_C: float = 80.0
    """Background rubber temperature T0."""

    def validate(self, prefix: str = "") -> None:
        if self.D_m is not None:
            _positive(prefix + "D_m", self.D_m)
        _positive(prefix + "r0_over_D", self.r0_over_D)
        if not (_is_number(self.temperature_C) and -60.0 <= self.temperature_C <= 250.0):
            raise ParameterError(prefix + "temperature_C", f"must be within -60..250 C, got {self.temperature_C!r}")
        if not isinstance(self.compound, str) or not self.compound:
            raise ParameterError(prefix + "compound", "must be a non-empty string")


@dataclass(frozen=True)
class FootprintParams(_Params):
    """Footprint shape and pressure (MODEL.md section 6).

    The area is F_N / pressure_Pa and follows the load; the width is fixed.
    `shape`: "rectangle", "ellipse", "trapezoid" or "map".  The trapezoid's
    length changes linearly across the width: `trapezoid_ratio` is the length
    at the y = +w/2 shoulder over that at y = -w/2.  A "map" takes the relative
    pressure on a grid (rows across y from -w/2 to +w/2, columns along x from
    the trailing to the leading edge) from `pressure_map_csv`; zero marks
    points outside the footprint, and the map is stretched along x with load.
    `inlet_gradient` g makes the pressure p (1 + g x / a) along each row
    (x > 0 towards the leading edge, a the row's half length).
    """

    shape: str = "rectangle"
    width_m: float = 0.2
    pressure_Pa: float = 1.0e5
    trapezoid_ratio: float = 2.0
    inlet_gradient: float = 0.0
    pressure_map_csv: str | None = None
    camber_load_transfer: float = 1.0
    """How much of a rigid rim's lateral load shift under camber reaches the
    tread rows: a rim tilted by camber gamma compresses a carcass of uniform
    radial stiffness k_r (`TireParams.radial_stiffness_N_per_m`) by
    F_N / k_r + y sin(gamma), so row loads go as 1 + c k_r sin(gamma) y / F_N
    (c this factor, clipped at zero where that side lifts).  1: a rigid rim
    on radial springs; less where the belt's bending across the width spreads
    the load (0: camber shifts no load)."""

    SHAPES = ("rectangle", "ellipse", "trapezoid", "map")

    def validate(self, prefix: str = "") -> None:
        if self.shape not in self.SHAPES:
            raise ParameterError(prefix + "shape", f"must be one of {', '.join(self.SHAPES)}, got {self.shape!r}")
        _positive(prefix + "width_m", self.width_m)
        _positive(prefix + "pressure_Pa", self.pressure_Pa)
        _positive(prefix + "trapezoid_ratio", self.trapezoid_ratio)
        if not (_is_number(self.inlet_gradient) and -0.9 <= self.inlet_gradient <= 0.9):
            raise ParameterError(prefix + "inlet_gradient", f"must be within -0.9..0.9, got {self.inlet_gradient!r}")
        if not (_is_number(self.camber_load_transfer) and 0.0 <= self.camber_load_transfer <= 2.0):
            raise ParameterError(prefix + "camber_load_transfer", f"must be within 0..2, got {self.camber_load_transfer!r}")
        if self.shape == "map" and not self.pressure_map_csv:
            raise ParameterError(prefix + "pressure_map_csv", "is required for shape = 'map'")


@dataclass(frozen=True)
class TireParams(_Params):
    """A whole tire: body, tread, friction, footprint, and the time steps.

    `dt_s` is the tread and friction step; the body lattice advances every
    `body_substeps` tread steps (implicitly, so this is an accuracy choice).
    """

    lattice: LatticeParams = field(default_factory=LatticeParams)
    tread: TreadParams = field(default_factory=TreadParams)
    friction: FrictionParams = field(default_factory=FrictionParams)
    footprint: FootprintParams = field(default_factory=FootprintParams)
    dt_s: float = 1.0e-4
    """The tread step (BDF2 for the columns, trapezoidal for the slid distance): halving it
    moves mu_max by 0.29 % (bench/convergence.py; 0.06 % in means over 1.2 s of the
    peak's oscillation, tests/test_convergence.py)."""
    body_substeps: int = 5
    """Body step 5e-4 s: mu changes by < 0.3 % against 1e-4 s.  The tread's
    reaction reaches the body one body step late, which is stable while the
    tread-on-block frequency times the body step stays below ~1.5 (checked)."""
    mirror_rows: bool = True
    """Straight running on a tire that is mirror-symmetric across its centre line
    integrates half the tread rows and of the body and mirrors them
    (`lattice.kernels.advance`): the same solution to round-off, in about 55 %
    of the time, until a call that is not mirrored (a row on another surface,
    camber, spin, the lateral state) leaves the state asymmetric; the tire then
    integrates every row until `reset`.  False integrates every row always."""
    radial_stiffness_N_per_m: float = 2.2e5
    """Vertical tire spring used by the MuJoCo element for F_N."""
    radial_damping_Ns_per_m: float = 300.0

    _SECTIONS = {"lattice": LatticeParams, "tread": TreadParams, "friction": FrictionParams, "footprint": FootprintParams}

    @classmethod
    def from_dict(cls, data: dict[str, Any], prefix: str = ""):
        data = dict(data)
        sections = {}
        for name, sub in cls._SECTIONS.items():
            value = data.pop(name, {})
            if isinstance(value, sub):
                sections[name] = value
            elif isinstance(value, dict):
                sections[name] = sub.from_dict(value, prefix + name + ".")
            else:
                raise ParameterError(prefix + name, "must be a table")
        scalar_fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in cls._SECTIONS}
        for key in data:
            if key not in scalar_fields:
                known = sorted(set(scalar_fields) | set(cls._SECTIONS))
                raise ParameterError(prefix + key, f"unknown key (known: {', '.join(known)})")
        scalars = {k: _coerce(scalar_fields[k], v) for k, v in data.items()}
        obj = cls(**sections, **scalars)
        obj.validate(prefix)
        return obj

    @property
    def body_dt_s(self) -> float:
        return self.dt_s * self.body_substeps

    def tread_on_block_frequency_radps(self) -> float:
        """Frequency of a tread-area body block on its tread columns held at the road.

        The tread's reaction reaches the body one body step late (the staggered
        coupling of `mjtire.lattice.kernels`); that is stable while this
        frequency times the body step stays below ~1.5.
        """
        lat, tr = self.lattice, self.tread
        area = lat.circumference_m / lat.nx * lat.tread_width_m / lat.ny_tread  # one block's tread
        frac = (np.arange(tr.n_slices) + 0.5) / tr.n_slices
        G = tr.shear_modulus_top_Pa + (tr.shear_modulus_bottom_Pa - tr.shear_modulus_top_Pa) * frac
        k_series = area / (tr.height_m / tr.n_slices * np.sum(1.0 / G))
        m_block = lat.mass_tread_kg / (lat.nx * lat.ny_tread)
        return float(math.sqrt(k_series / m_block))

    @classmethod
    def from_size(cls, size: str | TireSize | None = None, **kwargs) -> TireParams:
        """A tire of this size (`tire_from_size`): "205/55 R16", or radius_m= and width_m=."""
        return tire_from_size(size, **kwargs)

    def replace(self, **sections) -> TireParams:
        """A copy with some sections or scalars replaced."""
        return dataclasses.replace(self, **sections)

    def validate(self, prefix: str = "") -> None:
        self.lattice.validate(prefix + "lattice.")
        self.tread.validate(prefix + "tread.")
        self.friction.validate(prefix + "friction.")
        self.footprint.validate(prefix + "footprint.")
        _positive(prefix + "dt_s", self.dt_s)
        if self.dt_s > 1e-3:
            raise ParameterError(prefix + "dt_s", f"{self.dt_s} s is too coarse for the tread (use <= 1e-3)")
        _posint(prefix + "body_substeps", self.body_substeps, 1)
        if not isinstance(self.mirror_rows, bool):
            raise ParameterError(prefix + "mirror_rows", f"must be true or false, got {self.mirror_rows!r}")
        omega = self.tread_on_block_frequency_radps()
        if omega * self.body_dt_s > 1.5:
            raise ParameterError(prefix + "body_substeps",
                                 f"body step {self.body_dt_s:g} s is too long for this tread (tread-on-block "
                                 f"frequency {omega:.0f} rad/s; need a body step < {1.5 / omega:.2g} s)")
        _positive(prefix + "radial_stiffness_N_per_m", self.radial_stiffness_N_per_m)
        _nonneg(prefix + "radial_damping_Ns_per_m", self.radial_damping_Ns_per_m)


def passenger_tire(**overrides) -> TireParams:
    """The default passenger tire; keyword overrides replace whole sections."""
    return TireParams(**overrides)


# -- Tire sizes (issue 8) -----------------------------------------------------
#
# A tire built from its size scales the default 205/55 R16 tire, so that the
# reference designation reproduces `TireParams()` exactly (every factor is 1):
#
# - geometry from the designation (ISO 4000-1 / ETRTO): section width W,
#   section height H = W * aspect, outer radius R = rim / 2 + H.  The lattice
#   radius, tread width (and footprint width) and sidewall height scale with
#   R, W and H (the default's 0.316 m, 0.2 m and 0.11 m);
# - masses with the areas they cover: tread area ~ R W, sidewalls ~ R H
#   (the default is 5.5 + 2.5 = 8 kg; catalogue weights of passenger tires of
#   these sizes are 7-10 kg); tread depth 8 mm, less on wheels smaller than
#   the reference (proportional to R);
# - the membrane moduli are construction constants and stay; the lattice
#   turns them into springs for the new mesh (shorter sidewalls are stiffer);
# - radial stiffness ~ inflation * sqrt(W * 2R), the pressure term of Rhyne's
#   vertical stiffness formula (T. B. Rhyne, Tire Sci. Technol. 33 (2005)
#   136-155), anchored at the default's 220 kN/m at 220 kPa; radial damping
#   keeps the default's c/k;
# - mean footprint pressure proportional to inflation (0.1 MPa at 220 kPa, the
#   paper's value for the reference);
# - light-truck construction (designation "LT..."): 1.3 x the areal mass
#   (LT235/75 R15 load range C highway tires weigh 15-17 kg), 1.5 x the
#   sidewall moduli (more plies), 10 mm tread;
# - the internal steps from the tire's own stiffness (`stable_steps`): the
#   tread step halves (1e-4, 5e-5, ... s, 5 tread steps per body step) until
#   the tread-on-block frequency times the body step is <= STEP_MARGIN, below
#   the 1.5 that `TireParams.validate` refuses, so a preset is never refused.
#   Every body step of the ladder divides 0.25, 0.5, 1 and 2 ms.
#
# The inflation pressures of the presets are typical placard values; load
# indices and speed symbols in a designation are accepted and ignored.

REFERENCE_DESIGNATION = "205/55 R16"
REFERENCE_INFLATION_PA = 220.0e3
STEP_MARGIN = 1.0
_LIGHT_TRUCK = {"areal_mass": 1.3, "sidewall_moduli": 1.5, "tread_depth_m": 0.010}
_SIZE_RE = None  # compiled on first use


@dataclass(frozen=True)
class TireSize:
    """A tire's size: section width (m), aspect ratio H/W, rim diameter (m).

    `TireSize.parse("205/55 R16")` reads an ISO metric designation (optional
    "P" or "LT" prefix, "R" or "ZR", optional load index and speed symbol);
    `TireSize.from_radius(radius_m, width_m)` builds one from the outer
    radius and section width (aspect ratio 0.55 unless given).
    """

    section_width_m: float
    aspect_ratio: float
    rim_diameter_m: float
    light_truck: bool = False
    designation: str = ""

    @property
    def section_height_m(self) -> float:
        return self.section_width_m * self.aspect_ratio

    @property
    def outer_radius_m(self) -> float:
        return 0.5 * self.rim_diameter_m + self.section_height_m

    @classmethod
    def parse(cls, text: str, field_name: str = "tire.size") -> TireSize:
        import re

        global _SIZE_RE
        if _SIZE_RE is None:
            _SIZE_RE = re.compile(r"^\s*(P|LT)?\s*(\d{2,3})\s*/\s*(\d{2,3})\s*Z?\s*R\s*(\d{1,2}(?:\.\d)?)"
                                  r"(?:\s+\d{2,3}(?:/\d{2,3})?\s*[A-Z]?)?\s*$", re.IGNORECASE)
        m = _SIZE_RE.match(text) if isinstance(text, str) else None
        if m is None:
            raise ParameterError(field_name, f"{text!r} is not an ISO metric tire size such as '205/55 R16' "
                                             f"(width mm / aspect % R rim inches)")
        prefix, w, a, rim = m.groups()
        size = cls(int(w) * 1e-3, int(a) / 100.0, float(rim) * 0.0254, (prefix or "").upper() == "LT", text.strip())
        size.validate(field_name)
        return size

    @classmethod
    def from_radius(cls, radius_m: float, width_m: float, aspect_ratio: float = 0.55,
                    field_name: str = "tire") -> TireSize:
        _positive(field_name + ".radius_m", radius_m)
        _positive(field_name + ".width_m", width_m)
        _positive(field_name + ".aspect_ratio", aspect_ratio)
        rim = 2.0 * (radius_m - width_m * aspect_ratio)
        if rim <= 0.0:
            raise ParameterError(field_name + ".aspect_ratio", f"a {width_m:g} m wide tire with aspect ratio "
                                 f"{aspect_ratio:g} has no rim inside radius {radius_m:g} m; lower the aspect ratio")
        return cls(float(width_m), float(aspect_ratio), rim, False, f"R {radius_m:g} m x W {width_m:g} m")

    def validate(self, field_name: str = "tire.size") -> None:
        if not (0.005 <= self.section_width_m <= 1.0):
            raise ParameterError(field_name, f"section width {self.section_width_m * 1e3:g} mm is outside 5-1000 mm")
        if not (0.1 <= self.aspect_ratio <= 1.2):
            raise ParameterError(field_name, f"aspect ratio {self.aspect_ratio * 100:g} % is outside 10-120 %")


def stable_steps(params: TireParams) -> TireParams:
    """`params` with the longest tread step 1e-4 / 2**k s (5 tread steps per body
    step) for which the tread-on-block frequency times the body step is at
    most STEP_MARGIN (the staggered tread-body coupling is stable below 1.5)."""
    omega = params.tread_on_block_frequency_radps()
    dt = 1.0e-4
    for _ in range(20):
        if omega * dt * 5 <= STEP_MARGIN:
            break
        dt *= 0.5
    return dataclasses.replace(params, dt_s=dt, body_substeps=5)


def tire_from_size(size: str | TireSize | None = None, *, radius_m: float | None = None,
                   width_m: float | None = None, aspect_ratio: float = 0.55, inflation_Pa: float | None = None,
                   light_truck: bool | None = None, **sections) -> TireParams:
    """A tire scaled from the default passenger tire to a size (rules above).

    Give `size` (an ISO designation such as "205/55 R16", or a TireSize), or
    `radius_m` and `width_m` (outer radius and section width, m).
    `inflation_Pa` defaults to 220 kPa (350 kPa for light-truck tires);
    `sections` (lattice=, tread=, friction=, footprint=, or scalars) replace
    parts of the result, after which the steps are chosen again.
    """
    if size is None:
        if radius_m is None or width_m is None:
            raise ParameterError("tire.size", "give a size such as '205/55 R16', or radius_m and width_m")
        sz = TireSize.from_radius(radius_m, width_m, aspect_ratio)
    elif isinstance(size, TireSize):
        sz = size
    else:
        sz = TireSize.parse(size)
    lt = sz.light_truck if light_truck is None else bool(light_truck)
    p_inf = (350.0e3 if lt else REFERENCE_INFLATION_PA) if inflation_Pa is None else inflation_Pa
    _positive("tire.inflation_Pa", p_inf)
    ref = TireSize.parse(REFERENCE_DESIGNATION)
    base = TireParams()
    lat0, tr0, fp0 = base.lattice, base.tread, base.footprint
    fr, fw, fh = sz.outer_radius_m / ref.outer_radius_m, sz.section_width_m / ref.section_width_m, \
        sz.section_height_m / ref.section_height_m
    mass = _LIGHT_TRUCK["areal_mass"] if lt else 1.0
    side = _LIGHT_TRUCK["sidewall_moduli"] if lt else 1.0
    # A designation scales the default's 0.316 m (ISO: 315.95 mm for 205/55 R16); a radius is taken as given.
    radius = float(radius_m) if size is None else lat0.radius_m * fr
    lat = dataclasses.replace(
        lat0, radius_m=radius, tread_width_m=lat0.tread_width_m * fw,
        sidewall_height_m=lat0.sidewall_height_m * fh, mass_tread_kg=lat0.mass_tread_kg * fr * fw * mass,
        mass_sidewall_kg=lat0.mass_sidewall_kg * fr * fh * mass,
        sidewall_elongation_N_per_m=lat0.sidewall_elongation_N_per_m * side,
        sidewall_bending_N_per_m=lat0.sidewall_bending_N_per_m * side)
    depth = _LIGHT_TRUCK["tread_depth_m"] if lt else tr0.height_m * min(1.0, fr)
    tread = dataclasses.replace(tr0, height_m=depth)
    fpress = p_inf / REFERENCE_INFLATION_PA
    foot = dataclasses.replace(fp0, width_m=fp0.width_m * fw, pressure_Pa=fp0.pressure_Pa * fpress)
    k = base.radial_stiffness_N_per_m * fpress * math.sqrt(fw * fr)
    c = base.radial_damping_Ns_per_m * k / base.radial_stiffness_N_per_m
    params = dataclasses.replace(base, lattice=lat, tread=tread, footprint=foot, radial_stiffness_N_per_m=k,
                                 radial_damping_Ns_per_m=c)
    if sections:
        params = dataclasses.replace(params, **sections)
    params = stable_steps(params) if "dt_s" not in sections and "body_substeps" not in sections else params
    params.validate()
    return params


def sport_tire(**sections) -> TireParams:
    """225/45 R17 at 250 kPa."""
    return tire_from_size("225/45 R17", inflation_Pa=250.0e3, **sections)


def compact_tire(**sections) -> TireParams:
    """175/65 R14 at 220 kPa."""
    return tire_from_size("175/65 R14", inflation_Pa=220.0e3, **sections)


def light_truck_tire(**sections) -> TireParams:
    """LT235/75 R15 (load range C) at 350 kPa."""
    return tire_from_size("LT235/75 R15", inflation_Pa=350.0e3, **sections)


def fast_tire(params: TireParams | None = None) -> TireParams:
    """The same tire at lower fidelity, for many cars or many runs: 5 tread
    slices instead of 10, half the body blocks around the circumference (50
    instead of 100, four tread columns each: the columns' pitch is twice the
    default's), 4 tread rows instead of 6 and one tread step fewer in each
    body step (4 of 1.25e-4 s in the default's 5e-4 s; the body step, which
    MuJoCo's step must divide, stays): 2.3-2.5x faster running straight.
    Its deviation from the full tire is measured by bench/convergence.py and
    stated in the README; the rows matter only where the load or the slip
    varies across the width (camber, turn slip: their aligning moments move
    most)."""
    p = params or passenger_tire()
    n = max(p.body_substeps - 1, 1)
    nx = max(p.lattice.nx // 2, 4)
    # Half the body blocks with twice the columns each, so that the columns' pitch stays: the
    # coarser body moved the fast tire's mu by 0.010 at most and made it 14-25 % faster (README).
    columns = max(round(2 * p.lattice.nx / nx), 1)
    return p.replace(tread=dataclasses.replace(p.tread, n_slices=5, columns_per_block=columns),
                     lattice=dataclasses.replace(p.lattice, nx=nx, ny_tread=min(p.lattice.ny_tread, 4)),
                     dt_s=p.body_dt_s / n, body_substeps=n)


FIDELITIES = {"full": lambda p: p, "fast": fast_tire}
"""`[tire] fidelity` of a scenario: the preset or size as it is, or `fast_tire` of it."""

PRESETS = {"passenger": passenger_tire, "sport": sport_tire, "compact": compact_tire,
           "light_truck": light_truck_tire}
"""Preset name -> function returning TireParams: passenger 205/55 R16 (the default), sport 225/45 R17,
compact 175/65 R14, light_truck LT235/75 R15."""
