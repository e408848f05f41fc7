"""The self-aligning moment Mz against closed forms (MODEL.md sections 1 and 6).

Mz is the moment of the footprint's friction about the footprint centre,
sum of x F_y - y F_x, positive when it turns the heading towards the velocity.
Two closed forms fix both of its terms:

- x F_y: the brush model (rigid carcass, constant mu, uniform pressure on a
  rectangle).  At a slip angle small enough that no bristle slides, the
  lateral stress grows linearly from the leading edge, k tan(theta) xi, so
  F_y = k tan(theta) w L^2 / 2 acts at the centroid of a triangle, L/6 behind
  the centre: the pneumatic trail is L/6 (L = F_N / (p w)).
- y F_x: a trapezoid (length linear across the width) carries more load on its
  long side.  At a slip where every block slides on the hot branch the
  braking stress is mu_hot p everywhere, so each row's F_x is proportional to
  its load and Mz = -F_x y_c, y_c the load centroid across the width.
"""

import dataclasses as dc
import math

import numpy as np
import pytest

from mjtire import Tire, TireParams
from mjtire.rig import SettleCriterion, steady_state, wheel_state

QUICK = SettleCriterion(max_time_s=0.6)


def trapezoid(ratio: float) -> Tire:
    p = TireParams()
    return Tire(p.replace(footprint=dc.replace(p.footprint, shape="trapezoid", trapezoid_ratio=ratio)))


def load_centroid_y(tire: Tire, ratio: float) -> float:
    """Closed form: row j of width dy at y_j has length proportional to 1 + kappa y_j / (w/2)."""
    lat, fp = tire.params.lattice, tire.params.footprint
    dy = lat.tread_width_m / lat.ny_tread
    y = -0.5 * lat.tread_width_m + dy * (np.arange(lat.ny_tread) + 0.5)
    kappa = (ratio - 1.0) / (ratio + 1.0)
    weight = 1.0 + kappa * y / (0.5 * fp.width_m)
    return float(np.sum(y * weight) / np.sum(weight))


@pytest.mark.parametrize("angle_deg", [0.25, 0.5])
def test_brush_model_pneumatic_trail_is_a_sixth_of_the_footprint_length(brush_tire, angle_deg):
    t = brush_tire()
    p = t.params
    k = p.tread.shear_modulus_top_Pa / p.tread.height_m  # bristle stiffness per area, Pa/m
    w, pr, load = p.footprint.width_m, p.footprint.pressure_Pa, 2000.0
    L = load / (pr * w)
    th = math.radians(angle_deg)
    assert k * math.tan(th) * L < 0.8 * 0.9 * pr  # no bristle reaches mu p: pure adhesion
    pt = steady_state(t, 10.0, 0.0, th, load, QUICK, fresh=True)
    fy_ref = k * math.tan(th) * w * L ** 2 / 2
    assert -pt.fy_N == pytest.approx(fy_ref, rel=0.02)
    assert pt.mz_Nm > 0  # aligning
    assert pt.mz_Nm / -pt.fy_N == pytest.approx(L / 6, rel=0.02)


@pytest.mark.parametrize("ratio", [2.0, 0.5])
def test_sliding_trapezoid_moment_is_the_braking_force_times_the_load_centroid(ratio):
    """s = 0.8 at 27 m/s: every block slides at > 20 m/s, where mu_hot is flat (within 2 %)."""
    t = trapezoid(ratio)
    t.synchronize(0.0, wheel_state(27.0, 0.8, 0.0, 2000.0, t.rolling_radius_m))
    t.advance(0.1)
    forces = [t.advance(1e-3) for _ in range(50)]  # ~30 pitches rolled: the column grid averages out
    fx = np.mean([f.road_fx_N for f in forces])
    mz = np.mean([f.mz_Nm for f in forces])
    assert abs(np.mean([f.road_fy_N for f in forces])) < 1e-6 * abs(fx)
    assert mz == pytest.approx(-fx * load_centroid_y(t, ratio), rel=0.02)


def test_braking_trapezoid_turns_towards_its_long_side():
    """Pure braking, s = 0.05: the longer shoulder (y > 0 for ratio 2) carries more braking force,
    so Mz = -sum y F_x > 0; the mirrored trapezoid gives the mirrored moment."""
    a = steady_state(trapezoid(2.0), 27.0, 0.05, 0.0, 2000.0, QUICK, fresh=True)
    b = steady_state(trapezoid(0.5), 27.0, 0.05, 0.0, 2000.0, QUICK, fresh=True)
    assert a.mz_Nm > 0 > b.mz_Nm
    assert a.mz_Nm == pytest.approx(-b.mz_Nm, rel=1e-6)
    # Partly sticking rows do not all reach the same mu (a longer row sticks over more of
    # its length), so the load centroid gives the moment only to ~10 % here (0.92 measured).
    estimate = -a.fx_N * load_centroid_y(trapezoid(2.0), 2.0)
    assert 0.8 * estimate < a.mz_Nm < 1.2 * estimate
