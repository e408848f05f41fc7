"""The scenario's `[thermal]` table: the tire's heat (mjtire.thermal) in vehicle and car runs.

    [thermal]
    enabled = true          # default false (DEFAULT_ENABLED, see below)
    initial_C = 80.0        # every node's start (default: the tire's friction.temperature_C)
    air_C = 80.0            # ambient air (default: initial_C)
    road_C = 80.0           # road surface (default: initial_C)
    step_s = 0.01           # the thermal step (s)
    surface_thickness_m = 1e-3   # ... and any other ThermalParams field

With the heat on, each tread column's friction law follows the surface
temperature of its ring cell (`TireHeat.couple`), and summary.json gives
each wheel's initial and final surface, bulk, carcass and gas temperatures
and the heat ledger.

Air and road default to the tire's own temperature: with no work done the
tread then stays at today's fixed T0.  The default compound is only
tabulated (and only meaningful: its Arrhenius shift makes it glassy below
~50 C) at 60-100 C, and the tire refuses to leave that range rather than
extrapolate (`ThermalRangeError`, exit 3): 20 C air would cool a long run's
tread out of it, and a locked wheel heats its flat spot past 100 C within a
second (scenarios/locked_wheel.toml with the heat on stops with it within 1 s).  That is why the
heat is off by default in vehicle and car runs too (DEFAULT_ENABLED): on by
default, the shipped locked-wheel runs would fail.  Sweeps keep a fixed T0.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from .limits import ScenarioError
from .scenario import check_keys, number
from .thermal import ThermalError, ThermalParams, TireHeat

DEFAULT_ENABLED = False
"""Vehicle and car runs: heat off unless `[thermal] enabled = true` (module docstring)."""

_PARAM_FIELDS = {f.name: f for f in dataclasses.fields(ThermalParams)}
_KEYS = {"enabled", "initial_C", "air_C", "road_C", "step_s"} | set(_PARAM_FIELDS)


@dataclass(frozen=True)
class ThermalSetup:
    """enabled; initial_C, air_C, road_C (C; None: the tire's temperature_C, then initial_C);
    step_s (s); params: the ThermalParams."""

    enabled: bool
    initial_C: float | None = None
    air_C: float | None = None
    road_C: float | None = None
    step_s: float = 0.01
    params: ThermalParams = ThermalParams()


def thermal_setup(data: dict[str, Any], default_enabled: bool) -> ThermalSetup:
    """The `[thermal]` table of a scenario (ScenarioError naming the key on bad input)."""
    tbl = check_keys(data.get("thermal"), _KEYS, "thermal")
    enabled = tbl.get("enabled", default_enabled)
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
    return ThermalSetup(enabled, temps.get("initial_C"), temps.get("air_C"), temps.get("road_C"), step, params)


def check_start(setup: ThermalSetup, friction_params, field: str = "thermal.initial_C") -> None:
    """With the heat on, the start (initial_C, default the tire's temperature_C) must lie
    within the branches' temperatures of the tire's compound (ScenarioError on `field`)."""
    if not setup.enabled:
        return
    from .friction import compound_path, load_branches

    fp = friction_params
    branches = load_branches(fp.branches_csv) if fp.branches_csv else load_branches(compound_path(fp.compound))
    T = branches.temperatures_C
    t0 = fp.temperature_C if setup.initial_C is None else setup.initial_C
    if len(T) < 2:
        raise ScenarioError("thermal.enabled", "the friction branches must tabulate two or more temperatures (the "
                            "thermal model does not extrapolate a single table with WLF)")
    if not T[0] <= t0 <= T[-1]:
        raise ScenarioError(field, f"{t0:g} C lies outside the friction branches' range {T[0]:g}..{T[-1]:g} C "
                            f"(the tire does not extrapolate them)")


def make_heat(tire, setup: ThermalSetup) -> TireHeat | None:
    """A TireHeat on `tire`, coupled to its friction (None when disabled).  initial_C
    defaults to the tire's T0, air and road to initial_C.  A start outside the
    friction branches' range is a ScenarioError on thermal.initial_C."""
    if not setup.enabled:
        return None
    t0 = tire.params.friction.temperature_C if setup.initial_C is None else setup.initial_C
    air = t0 if setup.air_C is None else setup.air_C
    road = t0 if setup.road_C is None else setup.road_C
    heat = TireHeat.for_tire(tire, setup.params, t0, air, road, setup.step_s)
    try:
        ranges = [law.temperature_range_C() for law in tire.surfaces]
        if all(r is not None for r in ranges):
            lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
            if not lo <= t0 <= hi:
                raise ScenarioError("thermal.initial_C", f"{t0:g} C lies outside the friction branches' range "
                                    f"{lo:g}..{hi:g} C (the tire does not extrapolate them)")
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
    out = {"enabled": True, "initial": initial, "final": heat.temperatures_C(), "ledger_J": heat.ring.balance_J(),
           "air_C": heat.ring.air_C, "road_C": heat.ring.road_C, "step_s": heat.step_s,
           "temperature_range_C": list(heat.temperature_range_C)}
    if tire is not None and work0 is not None:
        out["tire_work_J"] = {"friction_J": tire.energy.friction_J - work0[0],
                              "body_damping_J": tire.energy.body_damping_J - work0[1]}
    return out
