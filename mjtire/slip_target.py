"""The slip of a tire's braking peak, from a quick rig sweep (ABS `target_slip = "auto"`).

Algorithm (a) of MODEL.md section 8 assumes the optimum slip s* is known.
`optimum_slip(params, load_N, speed_mps)` finds it the way a test engineer
would: a mu-slip curve of this tire on the rig (`mjtire.rig.steady_state`
with continuation, slip 0 to `max_slip` in steps of `step`), at the wheel's
static load and the run's initial speed, and its maximum.  The curve is
memoized per (tire parameters, load to the nearest 50 N, speed to the
nearest 0.5 m/s, step, max_slip): the four wheels of a car share two sweeps.
"""

from __future__ import annotations

import functools

import numpy as np

from .params import TireParams
from .rig import SettleCriterion, steady_state

# A quick sweep: the default settling windows, but at most 0.5 s a point.
QUICK = SettleCriterion(max_time_s=0.5)
LOAD_QUANTUM_N = 50.0
SPEED_QUANTUM_MPS = 0.5


def optimum_slip(params: TireParams, load_N: float, speed_mps: float, step: float = 0.005,
                 max_slip: float = 0.12) -> float:
    """s* (the slip of the largest mu_x) of this tire at the load and speed (see the module docstring)."""
    slips, mu = mu_slip_quick(params, load_N, speed_mps, step, max_slip)
    return float(slips[int(np.argmax(mu))])


def mu_slip_quick(params: TireParams, load_N: float, speed_mps: float, step: float = 0.005,
                  max_slip: float = 0.12) -> tuple[np.ndarray, np.ndarray]:
    """(slips, mu_x) of the quick sweep (memoized; see the module docstring)."""
    if not (load_N > 0 and speed_mps > 0 and 0 < step < max_slip < 1):
        raise ValueError(f"need load > 0, speed > 0 and 0 < step < max_slip < 1, got {load_N}, {speed_mps}, "
                         f"{step}, {max_slip}")
    load = max(round(load_N / LOAD_QUANTUM_N), 1) * LOAD_QUANTUM_N
    speed = max(round(speed_mps / SPEED_QUANTUM_MPS), 1) * SPEED_QUANTUM_MPS
    slips, mu = _sweep(params, load, speed, float(step), float(max_slip))
    return np.array(slips), np.array(mu)


@functools.lru_cache(maxsize=32)
def _sweep(params: TireParams, load_N: float, speed_mps: float, step: float, max_slip: float):
    from .tire import Tire

    tire = Tire(params)
    slips = tuple(float(s) for s in np.round(np.arange(0.0, max_slip + 0.5 * step, step), 10))
    mu = tuple(steady_state(tire, speed_mps, s, 0.0, load_N, QUICK).mu_x for s in slips)
    return slips, mu
