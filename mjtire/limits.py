"""The ranges of scenario values: one declarative table, checked once where a scenario is read.

`check_scenario(data)` runs on the scenario dict after `--set` overrides and
before anything is built: every float anywhere in it must be finite, and
every key in `LIMITS` must lie in its range (numbers, lists of numbers and
{start, stop, num} ranges alike).  `check_footprint(params, load_N, field)`
adds the checks that need the resolved tire (footprint against the tire's
circumference and tread).  Errors are `ScenarioError(key, problem)`: the CLI
prints `error: <key>: <value> is outside <lo>..<hi> <unit> (<reason>)` and
exits with status 2.

To add a key: one `Limit` line (a `*` matches any one table name; the tire,
footprint and friction keys are written once and apply under `[tire]`,
`[tires]` and `[tires.<wheel>]` alike).  The README's "Input ranges" table
is generated from `LIMITS` (`python -m mjtire.limits`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .params import ParameterError


class ScenarioError(ParameterError):
    """A scenario key or value is wrong; `field` is its dotted path."""


@dataclass(frozen=True)
class Limit:
    """key (dotted, `*` any one name) must lie in [lo, hi] (unit), because of reason."""

    key: str
    lo: float
    hi: float
    unit: str
    reason: str
    integer: bool = False


_TIRE = ("tire", "tires", "tires.*")
_FOOT = ("footprint", "tires.footprint", "tires.*.footprint")
_FRIC = ("friction", "tires.friction", "tires.*.friction", "surfaces.*")


def _under(prefixes: tuple[str, ...], key: str, lo: float, hi: float, unit: str, reason: str,
           integer: bool = False) -> tuple[Limit, ...]:
    return tuple(Limit(f"{p}.{key}", lo, hi, unit, reason, integer) for p in prefixes)


MAX_POINTS = 2000
"""Points in one sweep (a point is 0.2-1 s of simulated time: 2000 take hours on two cores)."""

LIMITS: tuple[Limit, ...] = (
    # -- sweeps ----------------------------------------------------------------
    Limit("sweep.speed_mps", 0.1, 100.0, "m/s", "slip is undefined at rest; above 100 m/s a column crosses a "
          "10 cm footprint in under 10 tread steps"),
    Limit("sweep.load_N", 50.0, 3.0e4, "N", "a road tire's wheel load; the footprint check bounds it per tire"),
    Limit("sweep.slip", -1.0, 1.0, "", "braking-positive slip ratio: 1 is a locked wheel"),
    Limit("sweep.slip_angle_deg", -80.0, 80.0, "deg", "tan(theta) diverges at 90 deg"),
    *(Limit(f"sweep.{k}.num", 1, 1000, "points", "a point is 0.2-1 s of simulated time", True)
      for k in ("slip", "slip_angle_deg", "speed_mps", "load_N")),
    Limit("sweep.settle.window_s", 1e-3, 1.0, "s", "an averaging window of 1 ms to 1 s"),
    Limit("sweep.settle.min_time_s", 0.0, 10.0, "s", "simulated time per point"),
    Limit("sweep.settle.max_time_s", 1e-2, 10.0, "s", "a point not settled in 10 s of simulated time never settles"),
    Limit("sweep.settle.tol", 1e-9, 1.0, "", "a change of mu between windows"),
    Limit("sweep.ramp.slip_per_s", 0.01, 100.0, "1/s", "the ramp from free rolling to each point's slip"),
    Limit("sweep.ramp.slip_angle_deg_per_s", 0.1, 1.0e4, "deg/s", "the ramp from straight running to each "
          "point's slip angle"),
    # -- the tire (under [tire], [tires] and [tires.<wheel>]) ---------------------
    *_under(_TIRE, "temperature_C", -20.0, 150.0, "C", "the compound tables cover 60-100 C and are WLF-shifted "
            "outside; below -20 C the shift nears the glass transition"),
    *_under(_TIRE, "dt_s", 1e-6, 1e-3, "s", "the tread step: above 1 ms the tread is unstable, below 1 us a "
            "second of rolling is a million steps"),
    *_under(_TIRE, "body_substeps", 1, 50, "tread steps", "tread steps per lattice step", True),
    *_under(_TIRE, "inflation_Pa", 1e4, 2e6, "Pa", "0.1-20 bar"),
    *_under(_TIRE, "radial_stiffness_N_per_m", 1e4, 1e8, "N/m", "road tires are 1e5-1e6 N/m"),
    *_under(_TIRE, "radial_damping_Ns_per_m", 0.0, 1e5, "N s/m", "non-negative, far below critical for the rim"),
    *_under(_TIRE, "lattice.nx", 8, 1000, "blocks", "cost and memory grow as nx^2 ny: 1000 is 100 times the "
            "default's cost", True),
    *_under(_TIRE, "lattice.ny_tread", 1, 50, "rows", "cost grows with the rows", True),
    *_under(_TIRE, "lattice.ny_sidewall", 1, 20, "rows", "cost grows with the rows", True),
    *_under(_TIRE, "lattice.radius_m", 0.1, 1.5, "m", "road tires from scooter to truck"),
    *_under(_TIRE, "lattice.tread_width_m", 0.02, 1.0, "m", "road tires"),
    *_under(_TIRE, "lattice.sidewall_height_m", 0.01, 0.5, "m", "road tires"),
    *_under(_TIRE, "lattice.mass_tread_kg", 0.1, 200.0, "kg", "road tires"),
    *_under(_TIRE, "lattice.mass_sidewall_kg", 0.05, 200.0, "kg", "road tires"),
    *_under(_TIRE, "tread.n_slices", 1, 100, "slices", "cost grows with the slices", True),
    *_under(_TIRE, "tread.columns_per_block", 1, 32, "columns", "cost grows with the columns", True),
    *_under(_TIRE, "tread.height_m", 1e-4, 0.05, "m", "tread depth, new to worn"),
    *_under(_TIRE, "tread.damping_s", 0.0, 1e-2, "s", "a Kelvin-Voigt time far below the passage time"),
    *_under(_TIRE, "tread.density_kg_per_m3", 100.0, 1e4, "kg/m^3", "rubber is ~1200"),
    # -- the footprint ---------------------------------------------------------
    *_under(_FOOT, "width_m", 0.01, 1.0, "m", "no wider than the tread (checked against it too)"),
    *_under(_FOOT, "pressure_Pa", 2e4, 2e6, "Pa", "contact pressures of road tires (0.2-20 bar); the footprint "
            "length (load / pressure / width) is checked against the circumference"),
    *_under(_FOOT, "trapezoid_ratio", 0.1, 10.0, "", "leading over trailing pressure"),
    # -- friction --------------------------------------------------------------
    *_under(_FRIC, "D_m", 1e-4, 0.1, "m", "the macroasperity diameter of road surfaces"),
    *_under(_FRIC, "r0_over_D", 1e-3, 1.0, "", "the hot-spot radius is a fraction of D"),
    Limit("surfaces.*.friction_scale", 0.0, 3.0, "", "ice 0.1, wet 0.5; above 3 is no road"),
    # -- vehicle runs ----------------------------------------------------------
    Limit("vehicle.initial_speed_mps", 0.0, 100.0, "m/s", "as sweep.speed_mps"),
    Limit("vehicle.pre_roll_s", 0.0, 10.0, "s", "free rolling before t = 0"),
    Limit("vehicle.output_dt_s", 1e-5, 1.0, "s", "the timeseries interval"),
    Limit("car.initial_speed_mps", 0.0, 80.0, "m/s", "the sedan's verified range"),
    Limit("car.pre_roll_s", 0.0, 10.0, "s", "free rolling before t = 0"),
    Limit("car.output_dt_s", 1e-4, 1.0, "s", "the timeseries interval"),
    Limit("model.timestep_s", 1e-6, 1e-2, "s", "MuJoCo's step (the coupling is verified 0.25-2 ms)"),
    Limit("stop.speed_mps", 0.0, 100.0, "m/s", "below the initial speed"),
    Limit("stop.time_s", 0.0, 1e4, "s", "simulated time after t = 0"),
    Limit("brake.torque_Nm", 0.0, 2e4, "N m", "a car's brake gives 1-5 kN m"),
    Limit("brake.lock_torque_Nm", 0.0, 1e5, "N m", "enough to lock any road wheel"),
    Limit("brake.front_share", 0.0, 1.0, "", "a share of the brake torque"),
    Limit("brake.decel_mps2", 0.0, 30.0, "m/s^2", "no road tire brakes at 3 g"),
    *(Limit(f"{p}.{k}", 0.0, 2e4, "N m", "a car's brake gives 1-5 kN m")
      for p in ("abs", "abs.*") for k in ("torque_step_Nm", "initial_torque_Nm", "hold_torque_Nm", "max_torque_Nm")),
    *(Limit(f"{p}.period_s", 1e-4, 1.0, "s", "ABS cycles are 5-100 ms") for p in ("abs", "abs.*")),
    *(Limit(f"{p}.target_slip", 0.0, 1.0, "", "a slip ratio") for p in ("abs", "abs.*")),
    *(Limit(f"{p}.min_speed_mps", 0.0, 100.0, "m/s", "a car speed") for p in ("abs", "abs.*")),
    *(Limit(f"{p}.reapply_fraction", 0.0, 1.0, "", "a fraction of the torque") for p in ("abs", "abs.*")),
    *(Limit(f"{p}.{k}", 0.0, 1e3, "m/s^2", "wheel decelerations") for p in ("abs", "abs.*")
      for k in ("release_decel_mps2", "hold_decel_mps2")),
    # -- the tire's heat (mjtire.thermal_setup) ----------------------------------
    Limit("thermal.initial_C", -60.0, 250.0, "C", "default: the tire's friction.temperature_C; it (and air_C, "
          "road_C) must also lie within the friction branches' temperatures (-10..300 C for passenger_wide, "
          "the heat's default compound), checked against the tire"),
    Limit("thermal.air_C", -60.0, 150.0, "C", "ambient air on Earth, or a heated test cell"),
    Limit("thermal.road_C", -60.0, 150.0, "C", "road surfaces from ice to sun-baked asphalt"),
    Limit("thermal.step_s", 1e-4, 0.1, "s", "the thermal step: the ring's footprint heat is a 10 ms mean"),
    Limit("thermal.n_cells", 8, 4096, "cells", "circumferential cells of the tread ring", True),
    Limit("thermal.surface_thickness_m", 1e-5, 0.01, "m", "the tread's surface layer (0.5-2 mm)"),
    Limit("thermal.bulk_thickness_m", 1e-4, 0.05, "m", "the rest of the tread (passenger 6-9 mm)"),
    Limit("thermal.rubber_density_kgpm3", 500.0, 3000.0, "kg/m^3", "filled rubbers 1100-1200"),
    Limit("thermal.rubber_heat_capacity_JpkgK", 500.0, 5000.0, "J/(kg K)", "filled rubbers 1600-2000"),
    Limit("thermal.rubber_conductivity_WpmK", 0.01, 5.0, "W/(m K)", "filled rubbers 0.2-0.3; negative conducts "
          "heat uphill"),
    Limit("thermal.road_effusivity_Ws05pm2K", 10.0, 1e5, "W s^0.5/(m^2 K)", "asphalt ~1600, concrete ~2000, "
          "ice ~2000"),
    Limit("thermal.road_contact_share", 0.0, 1.0, "", "a share of the nominal footprint"),
    Limit("thermal.carcass_heat_capacity_JpK", 10.0, 1e6, "J/K", "a passenger carcass ~9 kJ/K"),
    Limit("thermal.gas_heat_capacity_JpK", 0.1, 1e5, "J/K", "the inflation gas (~60 J/K)"),
    *(Limit(f"thermal.{k}", 0.0, 10.0, "m^2", "a tire's areas are under 1 m^2")
      for k in ("sidewall_area_m2", "inner_area_m2", "rim_area_m2")),
    *(Limit(f"thermal.{k}", 0.0, 1e4, "W/(m^2 K)", "film coefficients of air (5-200)")
      for k in ("inner_film_Wpm2K", "free_convection_Wpm2K", "forced_convection_Wpm2K_per_mps08")),
    Limit("thermal.max_contact_time_s", 1e-3, 100.0, "s", "caps the road conductance at standstill"),
)


def _match(pattern: tuple[str, ...], path: tuple[str, ...]) -> bool:
    return len(pattern) == len(path) and all(p in ("*", q) for p, q in zip(pattern, path))


_PATTERNS = [(tuple(lim.key.split(".")), lim) for lim in LIMITS]
# The patterns without a wildcard by key (the first of each), and those with one in order:
# a scenario's 30 keys against 120 patterns one by one took 2 ms of every run's start.
_EXACT = {p: (i, lim) for i, (p, lim) in reversed(list(enumerate(_PATTERNS))) if "*" not in p}
_WILD = [(i, pattern, lim) for i, (pattern, lim) in enumerate(_PATTERNS) if "*" in pattern]


def limit_for(path: tuple[str, ...]) -> Limit | None:
    """The first of LIMITS whose key matches path (a `*` matching any one name), or None."""
    first, lim = _EXACT.get(path, (len(_PATTERNS), None))
    for i, pattern, wild in _WILD:
        if i > first:
            break
        if _match(pattern, path):
            return wild
    return lim


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(x: float) -> str:
    return f"{x:g}"


def check_value(value: Any, field: str, lim: Limit) -> None:
    """A number against its limit (other types are left to the key's own check)."""
    if not _is_number(value):
        return
    if lim.integer and not (isinstance(value, int) or float(value).is_integer()):
        raise ScenarioError(field, f"must be an integer, got {value!r}")
    if not lim.lo <= value <= lim.hi:
        unit = f" {lim.unit}" if lim.unit else ""
        raise ScenarioError(field, f"{value!r} is outside {_fmt(lim.lo)}..{_fmt(lim.hi)}{unit} ({lim.reason})")


def check_finite(node: Any, path: str = "") -> None:
    """Every float anywhere in the scenario is finite (NaN and inf are refused, naming the key)."""
    if isinstance(node, dict):
        for k, v in node.items():
            check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            check_finite(v, f"{path}[{i}]")
    elif isinstance(node, float) and not math.isfinite(node):
        raise ScenarioError(path, f"must be a finite number, got {node!r}")


def check_limits(node: Any, path: tuple[str, ...] = ()) -> None:
    """Every key of LIMITS present in the scenario lies in its range."""
    if not isinstance(node, dict):
        return
    for k, v in node.items():
        p = (*path, str(k))
        lim = limit_for(p)
        field = ".".join(p)
        if lim is not None:
            if isinstance(v, list):
                for i, x in enumerate(v):
                    check_value(x, f"{field}[{i}]", lim)
            elif isinstance(v, dict) and ("start" in v or "stop" in v):
                for end in ("start", "stop"):
                    if end in v:
                        check_value(v[end], f"{field}.{end}", lim)
            else:
                check_value(v, field, lim)
        if isinstance(v, dict):
            check_limits(v, p)


def check_scenario(data: Any) -> None:
    """The scenario-wide checks: finite floats, then the ranges of LIMITS."""
    check_finite(data)
    check_limits(data)


def check_points(n_points: int, field: str = "sweep") -> None:
    if n_points > MAX_POINTS:
        raise ScenarioError(field, f"{n_points} points is more than {MAX_POINTS} (a point is 0.2-1 s of simulated "
                                   f"time; split the sweep)")


MAX_NODES = 2_000_000
"""Body blocks plus tread slices of one tire (the default has 1000 + 24000; each costs ~20 ns a step
and ~200 bytes)."""


def check_mesh(params, prefix: str = "tire") -> None:
    """The tire's node count against memory and time (each limit alone allows too many together)."""
    lat, tr = params.lattice, params.tread
    nodes = lat.nx * lat.ny + lat.nx * lat.ny_tread * tr.columns_per_block * tr.n_slices
    if nodes > MAX_NODES:
        raise ScenarioError(f"{prefix}.lattice.nx", f"the mesh has {nodes} nodes (nx {lat.nx} x ny {lat.ny} blocks, "
                                                    f"{tr.columns_per_block} columns of {tr.n_slices} slices per tread "
                                                    f"block), more than {MAX_NODES}")


def check_footprint_width(params, prefix: str = "footprint") -> None:
    """A footprint wider than the tread would be cut to it (the tread rows carry the load)."""
    lat, fp = params.lattice, params.footprint
    if fp.width_m > lat.tread_width_m * (1 + 1e-9):
        raise ScenarioError(f"{prefix}.width_m", f"{fp.width_m:g} m is wider than the tread "
                                                 f"(tire.lattice.tread_width_m = {lat.tread_width_m:g} m)")


def check_footprint(params, load_N: float, field: str, prefix: str = "footprint") -> None:
    """The footprint at load_N against the tire: longer than a quarter of the circumference (the
    flat patch on the unrolled sheet) or shorter than two tread columns is refused."""
    from .footprint import footprint_geometry

    lat, fp = params.lattice, params.footprint
    length = 2.0 * float(max(footprint_geometry(fp, lat).half_lengths_m(load_N)))
    longest = 0.25 * lat.circumference_m
    pitch = lat.circumference_m / (lat.nx * params.tread.columns_per_block)
    what = f"the footprint at {load_N:.6g} N and {fp.pressure_Pa:g} Pa is {length * 100:.3g} cm long"
    if length > longest:
        raise ScenarioError(field, f"{what}, longer than a quarter of the circumference "
                                   f"({longest * 100:.3g} cm; raise {prefix}.pressure_Pa or lower the load)")
    if length < 2.0 * pitch:
        raise ScenarioError(field, f"{what}, shorter than two tread columns ({2 * pitch * 1e3:.3g} mm; "
                                   f"lower {prefix}.pressure_Pa or raise the load)")


def markdown_table() -> str:
    """The README's table of ranges (one row per distinct key)."""
    rows, seen = ["| key | range | why |", "|---|---|---|"], set()
    for lim in LIMITS:
        key = lim.key
        for pre in ("tires.*.", "tires.", "abs.*.", "tires.footprint.", "tires.*.footprint.", "tires.friction.",
                    "tires.*.friction."):
            if key.startswith(pre):
                key = None
                break
        if key is None or key in seen:
            continue
        seen.add(key)
        unit = f" {lim.unit}" if lim.unit else ""
        rows.append(f"| `{key}` | {_fmt(lim.lo)} .. {_fmt(lim.hi)}{unit} | {lim.reason} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(markdown_table())
