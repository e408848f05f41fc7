"""ABS controllers: decisions at control instants only, never a negative torque, period checks."""

import math

import pytest

from mjtire.abs import AbsError, AbsMeasurement, GradientAbs, KnownSlipAbs, WheelDecelAbs, check_period


def meas(s=0.0, F=0.0, w=80.0, v=27.0):
    return AbsMeasurement(slip=s, braking_force_N=F, omega_radps=w, car_speed_mps=v)


def test_period_must_be_multiple_of_physics_step():
    assert check_period(0.03, 1e-3) == 30
    assert check_period(0.03, 5e-4) == 60
    with pytest.raises(AbsError, match="integer multiple"):
        check_period(0.03, 7e-4)
    with pytest.raises(AbsError, match="integer multiple"):
        KnownSlipAbs(period_s=0.0305, physics_dt_s=1e-3)


def test_known_slip_steps_only_at_control_instants_and_never_negative():
    c = KnownSlipAbs(target_slip=0.05, torque_step_Nm=200, period_s=0.03, physics_dt_s=1e-3)
    torques = []
    for k in range(300):
        t = k * 1e-3
        s = 0.0 if t < 0.15 else 0.5
        torques.append(c.update(t, meas(s)))
    assert min(torques) >= 0.0
    # Changes only at multiples of 30 steps.
    changes = [k for k in range(1, 300) if torques[k] != torques[k - 1]]
    assert all(k % 30 == 0 for k in changes)
    assert max(torques) == 1000.0  # raised at t = 0, 0.03, ..., 0.12 (5 times), lowered after
    assert torques[-1] == 0.0
    c.reset()
    assert c.torque_Nm == 0.0


def test_gradient_rule():
    c = GradientAbs(torque_step_Nm=100, period_s=0.01, physics_dt_s=1e-3)
    assert c.update(0.00, meas(s=0.02, F=2000)) == 100   # first decision: raise
    assert c.update(0.01, meas(s=0.03, F=2500)) == 200   # F up, s up: raise
    assert c.update(0.02, meas(s=0.08, F=2400)) == 100   # F down, s up: past the peak, lower
    assert c.update(0.03, meas(s=0.06, F=2600)) == 0     # F up, s down: lower
    assert c.update(0.04, meas(s=0.05, F=2500)) == 100   # F down, s down: raise
    assert c.update(0.045, meas(s=0.5, F=0)) == 100      # between instants: held


def test_gradient_never_negative():
    c = GradientAbs(torque_step_Nm=100, period_s=0.01)
    for k in range(20):
        # always "past the peak": F falls while s rises
        T = c.update(k * 0.01, meas(s=0.1 + 0.01 * k, F=3000 - 10 * k))
        assert T >= 0
    assert c.torque_Nm == 0


def test_wheel_decel_releases_holds_reapplies():
    R = 0.3
    c = WheelDecelAbs(wheel_radius_m=R, torque_step_Nm=100, period_s=0.01, physics_dt_s=1e-3,
                      release_decel_mps2=14.0, hold_decel_mps2=3.0, release_steps=2)
    w, t = 90.0, 0.0
    phases = []
    # apply while the wheel follows the car (8 m/s^2)
    for _ in range(10):
        c.update(t, meas(w=w, s=math.nan, F=math.nan, v=None))
        phases.append(c.phase)
        w -= 8.0 / R * 0.01
        t += 0.01
    assert set(phases) == {"apply"}
    T_apply = c.torque_Nm
    # the wheel starts to lock: 40 m/s^2 of wheel deceleration
    for _ in range(3):
        w -= 40.0 / R * 0.01
        c.update(t, meas(w=w))
        t += 0.01
    assert c.phase == "release" and c.torque_Nm < T_apply
    # it spins back up
    for _ in range(3):
        w += 30.0 / R * 0.01
        c.update(t, meas(w=w))
        t += 0.01
    assert c.phase == "hold"
    held = c.torque_Nm
    w += 0.0
    c.update(t, meas(w=w))
    assert c.phase == "apply" and c.torque_Nm > held
    assert c.torque_Nm >= 0


def test_bad_parameters():
    with pytest.raises(AbsError):
        KnownSlipAbs(target_slip=1.5)
    with pytest.raises(AbsError):
        KnownSlipAbs(torque_step_Nm=-1)
    with pytest.raises(AbsError):
        WheelDecelAbs(release_decel_mps2=1.0, hold_decel_mps2=2.0)


def test_mean_sampling_decides_on_the_period_mean_not_the_last_sample():
    from mjtire.abs import AbsMeasurement, KnownSlipAbs

    def run(sampling):
        c = KnownSlipAbs(target_slip=0.05, torque_step_Nm=100.0, period_s=0.01, physics_dt_s=0.001,
                         initial_torque_Nm=500.0, sampling=sampling)
        torque = None
        for n in range(11):  # 0, 0.08, 0, 0.08, ..., then 0.09 at t = 0.01 s: above s*, the mean below
            slip = 0.09 if n == 10 else 0.08 * (n % 2)
            torque = c.update(n * 0.001, AbsMeasurement(slip=slip, braking_force_N=0.0, omega_radps=80.0))
        return torque

    assert run("instant") == 500.0 + 100.0 - 100.0  # up at t = 0 (s = 0), down at 0.01 s (s = 0.09)
    assert run("mean") == 500.0 + 100.0 + 100.0  # the mean over the period is below s*
