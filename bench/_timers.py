"""Timers around the parts of a vehicle's step, for the benchmarks' breakdowns.

`step_breakdown(run, plant_cls, loop_owner)` runs `run()` with timers
around: the tires' compiled steps (`element_step.element_call`, through each
element's compiled entry: the tire's call with its kernel, and the wrench;
the wall time of the section that runs them, one call or a threaded section), the element's Python glue
(kinematics and road, the step's arguments and checks: `TireElement._begin`
and `_finish`), the rest of the passive callback, the brakes' actuator
callback, MuJoCo's own step, the plant's Python (`control`, `after_step`,
`speed_mps`, `row` of `plant_cls`) and the rest of the loop
(`loop_owner.run_loop`).  Within those it also reports, apart, the element's
kinematics (`TireElement._frame`), the building of `TireElement.last` (in
the plant's Python) and the heat (`TireHeat.after_advance`).  Each timer
adds a few tenths of a microsecond per call.
"""

from __future__ import annotations

import contextlib
import functools
import os
import time
import types
from collections import defaultdict

import mujoco

from mjtire import brakes, mujoco_element, thermal, vehicle

PARTS = ("tire_steps", "element_glue", "callback_rest", "brakes", "mujoco", "plant_python", "loop_rest")
WITHIN = ("element_kinematics", "element_last", "heat")


@contextlib.contextmanager
def _instrumented(plant_cls, loop_owner):
    """Yields the timers' totals (s) and call counts, keyed as PARTS' sources and WITHIN."""
    total, calls = defaultdict(float), defaultdict(int)
    saved = []
    clock = time.perf_counter
    section = [False]  # inside the threaded kernel section: its calls are timed as a whole

    def wrap(owner, attr, key, start=False, outside_section=False, marks_section=False):
        fn = getattr(owner, attr)
        saved.append((owner, attr, fn))

        @functools.wraps(fn)
        def timed(*a, **k):
            if outside_section and section[0]:
                return fn(*a, **k)
            if start:  # the loop: count from here (not the static loads' steps before it)
                total.clear()
                calls.clear()
            section[0] = section[0] or marks_section
            t0 = clock()
            try:
                return fn(*a, **k)
            finally:
                total[key] += clock() - t0
                calls[key] += 1
                if marks_section:
                    section[0] = False
        setattr(owner, attr, timed)

    # The compiled steps: the serial call (each element's compiled entry, taken through
    # `entry_point`: one timed wrapper per entry, so that elements sharing one still share it)
    # and the threaded section.
    take, timed_entries = mujoco_element.entry_point, {}
    saved.append((mujoco_element, "entry_point", take))

    def timed_entry(dispatcher, args):
        fn = take(dispatcher, args)
        if fn not in timed_entries:
            holder = types.SimpleNamespace(fn=fn)
            wrap(holder, "fn", "tire_steps", outside_section=True)
            timed_entries[fn] = holder.fn
        return timed_entries[fn]
    mujoco_element.entry_point = timed_entry
    wrap(mujoco_element, "run_calls", "tire_steps", marks_section=True)
    wrap(mujoco_element.TireElement, "_begin", "element_glue")
    wrap(mujoco_element.TireElement, "_finish", "element_glue")
    wrap(mujoco_element.TireElement, "_frame", "element_kinematics")
    last = mujoco_element.TireElement.last  # a property: its getter timed, the property restored
    saved.append((mujoco_element.TireElement, "last", last))
    holder = types.SimpleNamespace(fget=last.fget)
    wrap(holder, "fget", "element_last")
    mujoco_element.TireElement.last = property(holder.fget)
    wrap(thermal.TireHeat, "after_advance", "heat")
    wrap(mujoco_element._PASSIVE, "dispatch", "passive_callback")
    wrap(brakes.Brake, "evaluate", "brakes")
    for attr in ("control", "after_step", "speed_mps", "row"):
        wrap(plant_cls, attr, "plant_python")
    wrap(loop_owner, "run_loop", "loop", start=True)
    mj = types.ModuleType("mujoco_timed")
    mj.__dict__.update(mujoco.__dict__)
    saved.append((vehicle, "mujoco", vehicle.mujoco))
    vehicle.mujoco = mj
    wrap(mj, "mj_step", "mj_step")
    try:
        yield total, calls
    finally:
        for owner, attr, fn in reversed(saved):
            setattr(owner, attr, fn)


def step_breakdown(run, plant_cls, loop_owner) -> dict:
    """`run()` timed in parts (module docstring): us per step and shares of PARTS, us per
    step of WITHIN, the steps and the kernel calls."""
    with _instrumented(plant_cls, loop_owner) as (total, calls):
        run()
    n = calls["mj_step"]
    # The tires' steps run inside the passive callback, the element's glue too; the brakes inside mj_step.
    parts = {
        "tire_steps": total["tire_steps"],
        "element_glue": total["element_glue"],
        "callback_rest": total["passive_callback"] - total["tire_steps"] - total["element_glue"],
        "brakes": total["brakes"],
        "mujoco": total["mj_step"] - total["passive_callback"] - total["brakes"],
        "plant_python": total["plant_python"],
        "loop_rest": total["loop"] - total["mj_step"] - total["plant_python"],
    }
    whole = sum(parts.values())
    return {"steps": n, "tire_step_calls": calls["tire_steps"],
            "us_per_step": {k: 1e6 * v / n for k, v in parts.items()},
            "share": {k: v / whole for k, v in parts.items()},
            "within_us_per_step": {k: 1e6 * total[k] / n for k in WITHIN},
            "loop_wall_s": total["loop"], "load_1min": os.getloadavg()[0]}
