"""The scenario's `[thermal]` table: the tire's heat (mjtire.thermal) in vehicle, car and transient runs.

    [thermal]
    enabled = true          # the default (DEFAULT_ENABLED); false: the isothermal tire at its T0
    initial_C = 20.0        # every node's start, the tread's T0 at t = 0 (default: the tire's T0)
    air_C = 20.0            # ambient air (default: initial_C)
    road_C = 20.0           # road surface (default: initial_C)
    compound = "passenger_wide"  # what a tire on the default compound runs on with the heat on
    step_s = 0.01           # the thermal step (s)
    surface_thickness_m = 1e-3   # ... and any other ThermalParams field

With the heat on, each tread column's friction law follows the surface
temperature of its ring cell (`TireHeat.couple`), and summary.json gives
each wheel's initial and final surface, bulk, carcass and gas temperatures
and the heat ledger.  The start defaults to the tire's own T0
(`[tire] temperature_C`, default 80 C: the paper's tire at operating
temperature), with air and road at the same temperature, so that a run
changes the tread's temperature only by the work the tire does; set
initial_C = 20 for a car that has stood outside, and air_C and road_C for
the weather.  Steady sweeps keep a fixed T0.

The compound.  The isothermal default `compound = "passenger"` is tabulated,
and meaningful, at 60-100 C only (its Arrhenius shift makes it glassy below
~50 C), so with the heat on a tire on it runs on `thermal.compound`
(default "passenger_wide": WLF about T_g = -36 C and Arrhenius above
T_g + 100 K, tabulated at -10..300 C, fitted to the default's 80 C
branches; docs/theory.md).  A tire
given another compound or a branches_csv keeps it.  A start, air or road
temperature outside the branches' range exits 2 naming the key; a tread
that heats or cools out of it stops the run with `ThermalRangeError`
(exit 3) rather than extrapolate.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from .limits import ScenarioError
from .scenario import check_keys, number
from .thermal import ThermalError, ThermalParams, TireHeat

DEFAULT_ENABLED = True
"""Vehicle, car and transient runs: the heat on unless `[thermal] enabled = false`."""
DEFAULT_COMPOUND = "passenger_wide"
"""With the heat on, a tire on ISOTHERMAL_COMPOUND runs on this compound (module docstring)."""
ISOTHERMAL_COMPOUND = "passenger"

HEAT_COLUMNS = ["surface_C", "surface_max_C", "bulk_C", "carcass_C"]
"""A run's timeseries columns with the heat on (per wheel on a car): the tread ring's mean and hottest
surface, its mean bulk, the carcass (C)."""

_PARAM_FIELDS = {f.name: f for f in dataclasses.fields(ThermalParams)}
_KEYS = {"enabled", "initial_C", "air_C", "road_C", "step_s", "compound"} | set(_PARAM_FIELDS)


@dataclass(frozen=True)
class ThermalSetup:
    """enabled; initial_C (C; None: the tire's T0); air_C, road_C (C; None: the start); step_s (s);
    compound: what a tire on ISOTHERMAL_COMPOUND runs on; params: the ThermalParams."""

    enabled: bool = DEFAULT_ENABLED
    initial_C: float | None = None
    air_C: float | None = None
    road_C: float | None = None
    step_s: float = 0.01
    params: ThermalParams = ThermalParams()
    compound: str = DEFAULT_COMPOUND

    def start_C(self, tire_T0_C: float) -> dict[str, float]:
        """{'initial_C', 'air_C', 'road_C'}: the three temperatures (C) a tire whose isothermal T0
        is tire_T0_C starts from."""
        t0 = tire_T0_C if self.initial_C is None else self.initial_C
        return {"initial_C": t0, "air_C": t0 if self.air_C is None else self.air_C,
                "road_C": t0 if self.road_C is None else self.road_C}


def thermal_setup(data: dict[str, Any]) -> ThermalSetup:
    """The `[thermal]` table of a scenario (ScenarioError naming the key on bad input)."""
    tbl = check_keys(data.get("thermal"), _KEYS, "thermal")
    enabled = tbl.get("enabled", DEFAULT_ENABLED)
    if not isinstance(enabled, bool):
        raise ScenarioError("thermal.enabled", f"must be true or false, got {enabled!r}")
    temps = {}
    for key in ("initial_C", "air_C", "road_C"):
        if key in tbl:
            v = number(tbl[key], f"thermal.{key}")
            if not v > -273.15:
                raise ScenarioError(f"thermal.{key}", f"must lie above absolute zero (-273.15 C), got {tbl[key]!r}")
            temps[key] = v
    step = number(tbl.get("step_s", 0.01), "thermal.step_s", 1e-4, 1.0)
    compound = tbl.get("compound", DEFAULT_COMPOUND)
    from .friction import COMPOUNDS

    if compound not in COMPOUNDS:
        raise ScenarioError("thermal.compound", f"unknown compound {compound!r} (known: {', '.join(COMPOUNDS)})")
    kw = {}
    for key, f in _PARAM_FIELDS.items():
        if key not in tbl:
            continue
        v = tbl[key]
        if f.type in ("bool", bool):
            if not isinstance(v, bool):
                raise ScenarioError(f"thermal.{key}", f"must be true or false, got {v!r}")
        elif f.type in ("int", int):
            if isinstance(v, bool) or not isinstance(v, int):
                raise ScenarioError(f"thermal.{key}", f"must be an integer, got {v!r}")
        else:
            v = number(v, f"thermal.{key}")
        kw[key] = v
    try:
        params = ThermalParams(**kw)
    except ThermalError as exc:
        field, _, problem = str(exc).partition(" ")
        raise ScenarioError(field, problem) from None
    return ThermalSetup(enabled, temps.get("initial_C"), temps.get("air_C"), temps.get("road_C"),
                        step, params, compound)


def thermal_tire_params(params, setup: ThermalSetup):
    """The TireParams a run uses: with the heat on, T0 = the start and, on the isothermal
    default compound, `setup.compound` instead (module docstring); unchanged with the heat off."""
    if not setup.enabled:
        return params
    return dataclasses.replace(params, friction=_heated_friction(params.friction, setup))


def _heated_friction(fp, setup: ThermalSetup):
    """The FrictionParams a tire runs on with the heat on (`thermal_tire_params`)."""
    changes = {"temperature_C": float(setup.start_C(fp.temperature_C)["initial_C"])}
    if not fp.branches_csv and fp.compound == ISOTHERMAL_COMPOUND:
        changes["compound"] = setup.compound
    return dataclasses.replace(fp, **changes)


def check_start(setup: ThermalSetup, friction_params, prefix: str = "thermal") -> None:
    """With the heat on, the start, air and road temperatures must lie within the branches'
    temperatures of the compound the tire will run on (`thermal_tire_params`; ScenarioError
    on `prefix`.initial_C, .air_C or .road_C, naming the temperature and the range).  With
    it off, `scenario.tire_params` checks the tire's T0."""
    if not setup.enabled:
        return
    from .friction import compound_path, load_branches

    fp = _heated_friction(friction_params, setup)
    branches = load_branches(fp.branches_csv) if fp.branches_csv else load_branches(compound_path(fp.compound))
    T = branches.temperatures_C
    if len(T) < 2:
        raise ScenarioError(f"{prefix}.enabled", "the friction branches must tabulate two or more temperatures (the "
                            "thermal model does not extrapolate a single table with WLF); set [thermal] "
                            "enabled = false to run at a fixed T0")
    _check_range(setup.start_C(fp.temperature_C), float(T[0]), float(T[-1]), prefix)


def _check_range(start_C: dict[str, float], lo: float, hi: float, prefix: str = "thermal") -> None:
    for key, t in start_C.items():
        if not lo <= t <= hi:
            raise ScenarioError(f"{prefix}.{key}", f"{t:g} C lies outside the friction branches' range {lo:g}..{hi:g} C "
                                f"(the tire does not extrapolate them)")


def make_heat(tire, setup: ThermalSetup) -> TireHeat | None:
    """A TireHeat on `tire` (built from `thermal_tire_params`), coupled to its friction (None
    when disabled).  A start, air or road temperature outside the friction branches' range
    of every road surface is a ScenarioError naming the key."""
    if not setup.enabled:
        return None
    st = setup.start_C(tire.params.friction.temperature_C)
    heat = TireHeat.for_tire(tire, setup.params, st["initial_C"], st["air_C"], st["road_C"], setup.step_s)
    try:
        ranges = [law.temperature_range_C() for law in tire.surfaces]
        if all(r is not None for r in ranges):
            _check_range(st, max(r[0] for r in ranges), min(r[1] for r in ranges))
        heat.couple(tire)
    except ThermalError as exc:
        field, _, problem = str(exc).partition(": ")
        raise ScenarioError(field, problem) from None
    return heat


def heat_summary(heat: TireHeat | None, initial: dict[str, float] | None, tire=None, work0=None) -> dict[str, Any]:
    """summary.json's thermal block of one wheel: initial and final temperatures (C), the ring's
    heat ledger (J), and the tire's friction and damping work since t = 0 (`work0`: the
    tire's (friction_J, body_damping_J) then), which the ledger's inputs must add up to."""
    if heat is None:
        return {"enabled": False}
    out = {"enabled": True, "compound": (tire.params.friction.branches_csv or tire.params.friction.compound)
           if tire is not None else None, "initial": initial, "final": heat.temperatures_C(), "ledger_J": heat.ring.balance_J(),
           "air_C": heat.ring.air_C, "road_C": heat.ring.road_C, "step_s": heat.step_s,
           "temperature_range_C": list(heat.temperature_range_C)}
    if tire is not None and work0 is not None:
        out["tire_work_J"] = {"friction_J": tire.energy.friction_J - work0[0],
                              "body_damping_J": tire.energy.body_damping_J - work0[1]}
    return out


def heat_columns(heat: TireHeat) -> tuple[float, ...]:
    """The HEAT_COLUMNS of a tire's heat now (C)."""
    T = heat.temperatures_C()
    return tuple(T[k] for k in HEAT_COLUMNS)
