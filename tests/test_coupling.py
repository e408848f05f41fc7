"""The tire-MuJoCo coupling at the time steps MuJoCo users run (0.25-2 ms).

The element closes the stiff rim-belt loop inside the tire (the spin is
integrated in the tire's body steps), so the host's step must change
neither the forces nor the braking: these runs compare 0.25/0.5/1/2 ms.
"""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire.mujoco_element import TireElement
from mjtire.scenario import load_toml
from mjtire.tire import Tire
from mjtire.vehicle import run_vehicle

ROOT = Path(__file__).resolve().parent.parent
QC = str(ROOT / "models" / "quarter_car" / "scene.xml")
STEPS = (0.00025, 0.0005, 0.001, 0.002)


@pytest.fixture(scope="module")
def tire():
    return Tire()


def run_quarter_car(tire, dt, v0, torque_Nm, seconds, integrator="implicitfast", omega0=None):
    """Quarter car from rolling at v0 (spin omega0, default free rolling) with a
    constant hinge torque; times and Fx per step."""
    m = mujoco.MjModel.from_xml_path(QC)
    m.opt.timestep = dt
    m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    d.qpos[1] = -360 * 9.81 / t.params.radial_stiffness_N_per_m
    d.qvel[0] = v0
    d.qvel[2] = v0 / t.rolling_radius_m if omega0 is None else omega0
    fx, times = [], []
    with el.installed():
        for _ in range(round(seconds / dt)):  # a step count: MuJoCo restarts the clock of a run that blows up
            d.ctrl[0] = torque_Nm
            mujoco.mj_step(m, d)
            fx.append(el.last.force.fx_N)
            times.append(d.time)
    return np.array(times), np.array(fx), el


@pytest.mark.parametrize("dt", STEPS)
def test_driven_rolling_settles_to_the_same_force_at_every_step(tire, dt):
    """20 m/s, 100 N m drive: Fx = T / R_e less the rim's share of the car's
    acceleration; the same mean at every step, no ringing."""
    t, fx, el = run_quarter_car(tire, dt, 20.0, 100.0, 0.8)
    tail = t > 0.5
    load = el.last.kinematics.normal_load_N
    mean = fx[tail].mean()
    # Drive torque = R Fx + I alpha, car: M a = Fx; with I / R^2 << M nearly all goes to Fx.
    R, I, M = el.tire.rolling_radius_m, 0.4, 360.0 + 10.0
    expected = 100.0 / R / (1.0 + I / (M * R ** 2))
    assert mean == pytest.approx(expected, rel=0.03)
    assert fx[tail].std() < 0.05 * load


def test_driven_rolling_mean_force_agrees_across_steps_and_integrators(tire):
    ref = run_quarter_car(tire, 0.0005, 20.0, 100.0, 0.8)[1]
    ref_mean = ref[-600:].mean()
    for integ in ("euler", "implicit", "implicitfast"):
        t, fx, el = run_quarter_car(tire, 0.002, 20.0, 100.0, 0.8, integrator=integ)
        assert fx[t > 0.5].mean() == pytest.approx(ref_mean, rel=0.02), integ
        assert fx[t > 0.5].std() < 0.05 * el.last.kinematics.normal_load_N, integ


@pytest.mark.parametrize("dt", (0.0005, 0.001, 0.002))
def test_a_standing_wheel_nudged_into_turning_comes_to_rest(tire, dt):
    """At standstill a small spin (0.2 rad/s) winds the tread up; the car and
    wheel come to rest and the force dies away instead of ringing (at 2 ms
    the one-step-late force used to grow to 2.2 kN)."""
    t, fx, el = run_quarter_car(tire, dt, 0.0, 0.0, 0.6, omega0=0.2)
    early, late = np.abs(fx[t < 0.1]).max(), np.abs(fx[t > 0.5]).max()
    assert late < 0.1 * early
    assert late < 0.05 * el.last.kinematics.normal_load_N


@pytest.mark.slow
def test_abs_stop_time_independent_of_the_step():
    scenario = load_toml(ROOT / "scenarios" / "abs_known_slip.toml")
    times = {}
    for dt in (0.0005, 0.001, 0.002):
        s = {**scenario, "model": {**scenario["model"], "timestep_s": dt}}
        times[dt] = run_vehicle(s, ROOT / "scenarios").summary["stop_time_s"]
    for value in times.values():
        assert value == pytest.approx(times[0.0005], rel=0.03), times


def test_a_runaway_spin_stops_with_where_and_when():
    """A spin that goes non-finite inside the tire's own integration stops the advance with a message."""
    from mjtire.tire import SpinCoupling, TireError, WheelState

    t = Tire()
    t.synchronize(0.0, WheelState(20.0, 0.0, 19.0 / t.rolling_radius_m, 3000.0))
    with pytest.raises(TireError, match=r"non-finite at t = .* in the wheel's spin"):
        t.advance(2e-3, SpinCoupling(1e-300, 1e300))
