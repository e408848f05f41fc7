"""The default tire under refinement, and the fast tire against it (bench/convergence.py measures more).

Means over many periods of the belt's friction-driven oscillation at the
mu-slip peak (it runs at every step size; a mean over whole periods is the
steady value a rig reports)."""

import math

import numpy as np
import pytest

from mjtire import rig
from mjtire.params import TireParams, fast_tire
from mjtire.tire import Tire

SPEED, LOAD = 27.0, 2000.0
FAST_MAX_DELTA_MU = 0.03
"""The fast tire's stated largest deviation in mu from the full one (README: 0.030 over the curves)."""


def mean_mu(params: TireParams, slip: float, slip_angle_deg: float = 0.0, settle_s: float = 0.6,
            mean_s: float = 1.2) -> float:
    """|mu| along the slip (x) or across it (y), mean over mean_s after settle_s, 1 ms host steps."""
    tire = Tire(params)
    tire.synchronize(0.0, rig.wheel_state(SPEED, slip, math.radians(slip_angle_deg), LOAD, tire.rolling_radius_m))
    for _ in range(int(round(settle_s / 1e-3))):
        tire.advance(1e-3)
    f = [tire.advance(1e-3) for _ in range(int(round(mean_s / 1e-3)))]
    mu = [x.fx_N if slip_angle_deg == 0.0 else x.fy_N for x in f]
    return abs(float(np.mean(mu))) / LOAD


@pytest.mark.slow
def test_halving_the_tread_step_moves_the_peak_mu_by_less_than_a_third_of_a_percent():
    """At the peak columns break loose within a step; a cold weight predicted from
    the previous step's speed alone moved mu by 0.67 % per halving here."""
    p = TireParams()
    coarse = mean_mu(p, 0.05)
    fine = mean_mu(p.replace(dt_s=p.dt_s / 2, body_substeps=2 * p.body_substeps), 0.05)
    assert abs(fine / coarse - 1.0) < 3e-3, (coarse, fine)


@pytest.mark.slow
@pytest.mark.parametrize("slip, angle", [(0.05, 0.0), (0.15, 0.0), (0.0, 3.0)])
def test_the_fast_tire_stays_within_its_stated_deviation(slip, angle):
    full, fast = mean_mu(TireParams(), slip, angle), mean_mu(fast_tire(), slip, angle)
    assert abs(fast - full) <= FAST_MAX_DELTA_MU, (full, fast)
