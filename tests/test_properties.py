"""Properties that must hold for any operating point (hypothesis draws the inputs).

- Mirror symmetry: the tire mirrored about its rolling axis (a symmetric footprint
  as it is, a trapezoid with its ratio inverted) at the mirrored slip angle gives
  the same F_x and the mirrored F_y and M_z, at every instant of a transient.
- Friction never exceeds the larger branch's maximum times the load, in total and
  on every column.
- The friction and body damping ledgers never decrease: dissipation is >= 0.
- A tire at rest, or rolling with exactly no slip, stays undeformed and force-free.

Examples are few and fixed (derandomize): each runs the tire for tens of ms.
"""

import dataclasses as dc
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mjtire import Tire, TireParams, WheelState
from mjtire.friction import compound_path, load_branches

FEW = settings(max_examples=15, deadline=None, derandomize=True, database=None,
               suppress_health_check=[HealthCheck.too_slow])
_TIRES: dict[tuple, Tire] = {}


def tire_for(shape: str, ratio: float = 2.0, gradient: float = 0.0) -> Tire:
    """A reset tire with this footprint (built once per footprint, then reused)."""
    key = (shape, ratio, gradient)
    if key not in _TIRES:
        p = TireParams()
        _TIRES[key] = Tire(p.replace(footprint=dc.replace(p.footprint, shape=shape, trapezoid_ratio=ratio,
                                                          inlet_gradient=gradient)))
    t = _TIRES[key]
    t.reset()
    return t


def wheel(speed, slip, angle_rad, load, radius) -> WheelState:
    vx = speed * math.cos(angle_rad)
    return WheelState(vx, speed * math.sin(angle_rad), (1.0 - slip) * vx / radius, load)


def run(tire: Tire, phases, dt=1e-3):
    """[(WheelState, duration_s)] -> list of (force, energy ledger after each advance)."""
    out = []
    for w, duration in phases:
        tire.synchronize(tire.t, w)
        for _ in range(round(duration / dt)):
            f = tire.advance(dt)
            out.append((f, dc.replace(tire.energy)))
    return out


speeds = st.floats(0.5, 40.0)
slips = st.floats(-0.3, 1.0)
angles = st.floats(0.1, 10.0)
loads = st.floats(300.0, 6000.0)
footprints = st.one_of(
    st.tuples(st.sampled_from(["rectangle", "ellipse"]), st.just(2.0), st.sampled_from([-0.2, 0.0, 0.2])),
    st.tuples(st.just("trapezoid"), st.sampled_from([0.5, 0.8, 2.0, 3.0]), st.just(0.0)))


@FEW
@given(footprints, speeds, slips, angles, loads)
def test_mirrored_slip_angle_mirrors_fy_and_mz(footprint, speed, slip, angle_deg, load):
    shape, ratio, gradient = footprint
    th = math.radians(angle_deg)
    a = tire_for(shape, ratio, gradient)
    fa = [f for f, _ in run(a, [(wheel(speed, slip, th, load, a.rolling_radius_m), 0.03)])]
    b = tire_for(shape, 1.0 / ratio if shape == "trapezoid" else ratio, gradient)  # may be a, reset
    fb = [f for f, _ in run(b, [(wheel(speed, slip, -th, load, b.rolling_radius_m), 0.03)])]
    tol = 1e-7 * load
    for x, y in zip(fa, fb):
        assert abs(x.fx_N - y.fx_N) <= tol and abs(x.road_fx_N - y.road_fx_N) <= tol
        assert abs(x.fy_N + y.fy_N) <= tol and abs(x.road_fy_N + y.road_fy_N) <= tol
        assert abs(x.mz_Nm + y.mz_Nm) <= 0.1 * tol
    assert abs(fa[-1].fy_N) > 1e-6 * load  # the mirror compared something


def _branch_max(T_C: float = 80.0) -> float:
    cold, hot = load_branches(compound_path("passenger")).at(T_C)
    return float(max(cold.max(), hot.max()))


@FEW
@given(footprints, speeds, slips, slips, st.floats(-10.0, 10.0), loads)
def test_friction_never_exceeds_the_branch_maximum_times_the_load(footprint, speed, s1, s2, angle_deg, load):
    t = tire_for(*footprint)
    th = math.radians(angle_deg)
    R = t.rolling_radius_m
    mu_max = _branch_max(t.params.friction.temperature_C)
    for f, _ in run(t, [(wheel(speed, s1, th, load, R), 0.02), (wheel(speed, s2, -th, load, R), 0.02)]):
        assert math.hypot(f.road_fx_N, f.road_fy_N) <= mu_max * load * (1 + 1e-9)
    snap = t.tread_snapshot()
    assert np.all(np.hypot(snap["stress_x_Pa"], snap["stress_y_Pa"]) <= mu_max * snap["pressure_Pa"] * (1 + 1e-9))


@FEW
@given(footprints, speeds, slips, slips, st.floats(-10.0, 10.0), loads)
def test_dissipated_energy_never_decreases(footprint, speed, s1, s2, angle_deg, load):
    t = tire_for(*footprint)
    th = math.radians(angle_deg)
    R = t.rolling_radius_m
    prev = dc.replace(t.energy)
    for _, e in run(t, [(wheel(speed, s1, th, load, R), 0.02), (wheel(0.5 * speed, s2, 0.5 * th, load, R), 0.02)]):
        assert e.friction_J >= prev.friction_J and e.body_damping_J >= prev.body_damping_J
        prev = e


@FEW
@given(footprints, st.floats(0.0, 40.0), st.floats(0.0, 8000.0), st.floats(0.001, 0.05))
def test_a_tire_without_slip_stays_at_rest(footprint, speed, load, duration):
    """At rest, or rolling with v_x = Omega R_e exactly: no force, no deformation, no dissipation."""
    t = tire_for(*footprint)
    omega = speed / t.rolling_radius_m
    for f, e in run(t, [(WheelState(omega * t.rolling_radius_m, 0.0, omega, load), duration)]):
        assert (f.fx_N, f.fy_N, f.mz_Nm, f.road_fx_N, f.road_fy_N) == (0.0,) * 5
        assert (e.rim_work_J, e.friction_J, e.body_damping_J) == (0.0, 0.0, 0.0)
    assert t.max_body_displacement_m() == 0.0
