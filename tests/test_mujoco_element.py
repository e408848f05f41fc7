"""The MuJoCo tire element: kinematics, time keying, registry, errors, and the steady rig curve."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire.mujoco_element import TireElement, TireElementError, installed_elements
from mjtire.rig import SettleCriterion, steady_state
from mjtire.tire import Tire

MODELS = Path(__file__).resolve().parent.parent / "models"
QC = str(MODELS / "quarter_car" / "scene.xml")


@pytest.fixture(scope="module")
def tire():
    return Tire()


def quarter_car(tire, v=20.0, slip=0.0, path=QC):
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    d.qpos[1] = -360 * 9.81 / t.params.radial_stiffness_N_per_m
    d.qvel[0] = v
    d.qvel[2] = (1 - slip) * v / t.rolling_radius_m
    mujoco.mj_forward(m, d)
    return m, d, el


def test_passive_callback_restored():
    assert mujoco.get_mjcb_passive() is None


def test_kinematics_and_load(tire):
    m, d, el = quarter_car(tire, v=20.0, slip=0.1)
    k = el.kinematics()
    assert k.heading == pytest.approx((1, 0, 0))
    assert k.left == pytest.approx((0, 1, 0))
    assert k.v_x_mps == pytest.approx(20.0)
    assert k.omega_radps == pytest.approx(0.9 * 20.0 / el.tire.rolling_radius_m)
    assert k.camber_rad == pytest.approx(0.0)
    assert k.normal_load_N == pytest.approx(360 * 9.81, rel=1e-9)
    d.qvel[1] = -0.3  # compressing: the damper adds to the spring
    mujoco.mj_forward(m, d)
    k = el.kinematics()
    assert k.normal_load_N > 360 * 9.81 and el.normal_load_N() == k.normal_load_N  # the lean path, bit for bit
    d.qpos[1] = 0.01  # lifted off: airborne
    mujoco.mj_forward(m, d)
    assert el.kinematics().normal_load_N == 0.0 and el.normal_load_N() == 0.0


def test_braking_force_acts_backwards_and_spins_wheel_up(tire):
    m, d, el = quarter_car(tire, v=20.0, slip=0.1)
    with el.installed():
        for _ in range(30):
            d.qvel[2] = 0.9 * d.qvel[0] / el.tire.rolling_radius_m  # hold the slip
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        assert el.last.force.fx_N < 0
        assert el.last.force_world_N[0] < 0
        # The passive force pushes the car back and spins the wheel forward (road drags the bottom back).
        assert d.qfrc_passive[0] < 0 and d.qfrc_passive[2] > 0
    assert mujoco.get_mjcb_passive() is None


def test_constant_slip_matches_rig_steady_state(tire):
    """The quarter car held at constant speed and slip reproduces the rig's steady mu_x within 2 %."""
    v, s = 27.0, 0.05
    m, d, el = quarter_car(tire, v=v, slip=s)
    load = el.kinematics().normal_load_N
    crit = SettleCriterion(window_s=0.06, min_time_s=0.12, max_time_s=0.6)
    ref = steady_state(tire.copy(), v, s, 0.0, load, criterion=crit, fresh=True)
    n = int(round(ref.time_s / m.opt.timestep))
    fx = []
    with el.installed():
        for _ in range(n):
            d.qvel[0] = v
            d.qvel[2] = (1 - s) * v / el.tire.rolling_radius_m
            mujoco.mj_step(m, d)
            fx.append(el.last.force.fx_N / el.last.force.fz_N)
    mu = -float(np.mean(fx[-120:]))  # the rig's result: the mean over its last two windows
    assert mu == pytest.approx(ref.mu_x, rel=0.02)
    assert mu > 0.3


def test_extra_forward_calls_change_nothing(tire):
    def run(extra):
        m, d, el = quarter_car(tire, v=20.0, slip=0.0)
        with el.installed():
            m.dof_frictionloss[2] = 800.0
            for _ in range(60):
                mujoco.mj_step(m, d)
                for _ in range(extra):
                    mujoco.mj_forward(m, d)
        return d.qpos.copy(), d.qvel.copy(), el.advances
    a, b = run(0), run(3)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[2] == 60 and b[2] == 61  # the last mj_forward is at a new time: one advance


def test_two_mjdata_alternately_match_each_alone(tire):
    def setup(torque):
        m, d, el = quarter_car(tire, v=20.0)
        m.dof_frictionloss[2] = torque
        return m, d, el
    alone = []
    for torque in (600.0, 1200.0):
        m, d, el = setup(torque)
        with el.installed():
            for _ in range(50):
                mujoco.mj_step(m, d)
        alone.append(d.qvel.copy())
    (m1, d1, e1), (m2, d2, e2) = setup(600.0), setup(1200.0)
    with e1.installed(), e2.installed():
        assert installed_elements(d1) == [e1]
        for _ in range(50):
            mujoco.mj_step(m1, d1)
            mujoco.mj_step(m2, d2)
    assert np.array_equal(d1.qvel, alone[0]) and np.array_equal(d2.qvel, alone[1])
    assert not np.array_equal(alone[0], alone[1])


def test_two_mjdata_stepped_in_two_threads_at_once_match_each_alone(tire):
    """Two quarter cars stepped concurrently, one per thread (the tires' kernels release the
    GIL, the MuJoCo callback is one for the process): each ends bit for bit where it ends alone."""
    import threading

    def setup(torque):
        m, d, el = quarter_car(tire, v=20.0)
        m.dof_frictionloss[2] = torque
        return m, d, el

    def steps(m, d, n=60):
        for _ in range(n):
            mujoco.mj_step(m, d)

    alone = []
    for torque in (600.0, 1200.0):
        m, d, el = setup(torque)
        with el.installed():
            steps(m, d)
        alone.append(d.qvel.copy())
    cars = [setup(600.0), setup(1200.0)]
    with cars[0][2].installed(), cars[1][2].installed():
        threads = [threading.Thread(target=steps, args=(m, d)) for m, d, _ in cars]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    assert all(el.advances == 60 for _, _, el in cars)
    assert np.array_equal(cars[0][1].qvel, alone[0]) and np.array_equal(cars[1][1].qvel, alone[1])


def test_reset_data_resets_the_tire(tire):
    m, d, el = quarter_car(tire, v=20.0, slip=0.05)
    with el.installed():
        for _ in range(20):
            mujoco.mj_step(m, d)
        assert el.tire.t > 0.015
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        assert el.tire.t == pytest.approx(m.opt.timestep)  # reset at 0, advanced one step
        assert el.tire.energy.rim_work_J == 0.0 or abs(el.tire.energy.rim_work_J) < 1.0


def test_state_copy_roundtrip(tire):
    m, d, el = quarter_car(tire, v=20.0, slip=0.05)
    with el.installed():
        for _ in range(10):
            mujoco.mj_step(m, d)
        state, qpos, qvel, t = el.get_state(), d.qpos.copy(), d.qvel.copy(), d.time
        for _ in range(10):
            mujoco.mj_step(m, d)
        ref = d.qvel.copy()
        el.set_state(state)
        d.qpos[:], d.qvel[:], d.time = qpos, qvel, t
        for _ in range(10):
            mujoco.mj_step(m, d)
    assert np.array_equal(d.qvel, ref)


def test_install_chains_and_restores_previous_callback(tire):
    calls = []

    def user_cb(m, d):
        calls.append(d.time)

    m, d, el = quarter_car(tire)
    mujoco.set_mjcb_passive(user_cb)
    try:
        with el.installed():
            mujoco.mj_step(m, d)
            assert el.advances == 1
        assert mujoco.get_mjcb_passive() is user_cb
        assert len(calls) == 1
    finally:
        mujoco.set_mjcb_passive(None)


def test_missing_body_and_hinge(tire):
    m = mujoco.MjModel.from_xml_path(QC)
    d = mujoco.MjData(m)
    with pytest.raises(TireElementError, match="no body named 'front_wheel'"):
        TireElement(m, d, tire, body="front_wheel")
    with pytest.raises(TireElementError, match="no joint named 'axle'"):
        TireElement(m, d, tire, hinge="axle")


XML = """
<mujoco>
  <option timestep="{dt}" integrator="{integ}"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="car" pos="0 0 0.3">
      <joint type="slide" axis="1 0 0"/>
      <joint type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="350" diaginertia="1 1 1"/>
      <body name="wheel">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/>
        <geom name="tyre" type="cylinder" size="0.316 0.1" euler="1.5708 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_native_contact_refused_or_disabled(tire):
    m = mujoco.MjModel.from_xml_string(XML.format(dt=0.001, integ="Euler"))
    d = mujoco.MjData(m)
    with pytest.raises(TireElementError, match="geom tyre has native contact on"):
        TireElement(m, d, tire)
    el = TireElement(m, d, tire, native_contact="disable")
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tyre")
    assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
    assert el.hinge == "spin"


def test_rk4_and_bad_timestep_refused(tire):
    m = mujoco.MjModel.from_xml_string(XML.format(dt=0.001, integ="RK4"))
    with pytest.raises(TireElementError, match="RK4"):
        TireElement(m, mujoco.MjData(m), tire, native_contact="disable")
    m = mujoco.MjModel.from_xml_string(XML.format(dt=0.00075, integ="Euler"))
    with pytest.raises(TireElementError, match="integer multiple or fraction of the tire's body step"):
        TireElement(m, mujoco.MjData(m), tire, native_contact="disable")
    m = mujoco.MjModel.from_xml_string(XML.format(dt=0.004, integ="Euler"))
    with pytest.raises(TireElementError, match="largest verified step 0.002 s"):
        TireElement(m, mujoco.MjData(m), tire, native_contact="disable")
    # RK4 switched on after construction is caught in the callback (the step aborts).
    m = mujoco.MjModel.from_xml_string(XML.format(dt=0.001, integ="Euler"))
    d = mujoco.MjData(m)
    el = TireElement(m, d, tire.copy(), native_contact="disable")
    with el.installed():
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        with pytest.raises(TireElementError, match="RK4"):
            mujoco.mj_step(m, d)
    assert mujoco.get_mjcb_passive() is None


def test_tire_rig_model_holds_the_slip(tire):
    m = mujoco.MjModel.from_xml_path(str(MODELS / "tire_rig" / "scene.xml"))
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    v, s = 20.0, 0.08
    R = t.rolling_radius_m
    d.qpos[1] = -360 * 9.81 / t.params.radial_stiffness_N_per_m
    d.qvel[0], d.qvel[3] = v, (1 - s) * v / R
    d.ctrl[:] = (v, (1 - s) * v / R, 0.0)
    with el.installed():
        for _ in range(100):
            mujoco.mj_step(m, d)
    assert el.last.slip.slip_ratio == pytest.approx(s, abs=2e-3)
    assert el.last.force.fx_N < -0.3 * el.last.force.fz_N
    assert not any(w.number for w in d.warning)


def test_a_wheel_steered_left_is_pushed_left_and_twisted_back(tire):
    """The rig's wheel yawed 2 deg left of its path (slip angle -2 deg in the wheel frame):
    the road pushes it to the left of its path, and the aligning moment turns the heading
    back towards the velocity (negative about +z).  The world force and the torque on the
    steering hinge carry the rig's steady Fy and Mz at the same slip angle and load."""
    m = mujoco.MjModel.from_xml_path(str(MODELS / "tire_rig" / "scene.xml"))
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    v, th, R = 20.0, math.radians(2.0), t.rolling_radius_m
    d.qpos[1] = -360 * 9.81 / t.params.radial_stiffness_N_per_m
    d.qpos[2] = th  # steer
    d.qvel[0], d.qvel[3] = v, v * math.cos(th) / R  # free rolling along the heading
    d.ctrl[:] = (v, v * math.cos(th) / R, th)
    fy_world, steer_torque = [], []
    with el.installed():
        for _ in range(300):
            mujoco.mj_step(m, d)
            fy_world.append(el.last.force_world_N[1])
            steer_torque.append(d.qfrc_passive[2])
    s, load = el.last.slip, el.last.kinematics.normal_load_N
    assert s.slip_angle_rad == pytest.approx(-th, rel=0.01)
    ref = steady_state(tire.copy(), s.v_c_mps, s.slip_ratio, s.slip_angle_rad, load, SettleCriterion(max_time_s=0.6),
                       fresh=True)
    assert ref.fy_N > 0 and ref.mz_Nm < 0  # the rig's own signs for a negative slip angle
    assert np.mean(fy_world[-100:]) == pytest.approx(ref.fy_N * math.cos(th) + ref.fx_N * math.sin(th), rel=0.02)
    assert np.mean(steer_torque[-100:]) == pytest.approx(ref.mz_Nm, rel=0.02)  # steer axis through the centre


TWO = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="car" pos="0 0 0.316">
      <joint type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="700" diaginertia="1 1 1"/>
      <body name="left" pos="0 0.8 0">
        <joint name="left_spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/>
      </body>
      <body name="right" pos="0 -0.8 0">
        <joint name="right_spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_two_tires_in_one_model(tire):
    m = mujoco.MjModel.from_xml_string(TWO)
    d = mujoco.MjData(m)
    R = tire.rolling_radius_m
    tl, tr = tire.copy(), tire.copy()
    tl.reset(), tr.reset()
    el, er = TireElement(m, d, tl, body="left"), TireElement(m, d, tr, body="right")
    d.qpos[0] = 0.0
    m.body_pos[1][2] = R - 0.01  # both tires compressed by 1 cm: F_N = k * 0.01
    d.qvel[:] = (20.0, 20.0 / R, 20.0 / R)
    m.dof_frictionloss[2] = 600.0  # left rolls freely, right brakes
    with el.installed(), er.installed():
        assert installed_elements(d) == [el, er]
        for _ in range(40):
            mujoco.mj_step(m, d)
    assert el.advances == er.advances == 40
    assert el.last.kinematics.normal_load_N == pytest.approx(0.01 * tire.params.radial_stiffness_N_per_m, rel=1e-6)
    assert abs(el.last.force.fx_N) < 0.2 * abs(er.last.force.fx_N)
    # The brake's 600 N m carried by the road at the rolling radius; the belt still rings
    # after the brake's step at t = 0 (1.7 % off at 40 ms in a run of 2026-12-16).
    assert er.last.force.fx_N * tire.rolling_radius_m == pytest.approx(-600.0, rel=0.1)
    assert el.last.kinematics.centre_m[1] == pytest.approx(0.8) and er.last.kinematics.centre_m[1] == pytest.approx(-0.8)
    assert mujoco.get_mjcb_passive() is None


TILTED = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="car" pos="0 0 {z}">
      <joint type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="300" diaginertia="1 1 1"/>
      <body name="wheel" euler="{roll} 0 0">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.mark.parametrize("roll_deg", [5.0, -5.0])
def test_the_element_passes_the_camber_it_measures(tire, roll_deg):
    """A wheel rolled by +5 deg about its heading leans its top to the right: the tire gets camber
    -5 deg (> 0 leaning left), the camber spin -Omega sin(camber) in its spin, and the load shifts
    to the side it leans to."""
    t = tire.copy()
    t.reset()
    R = t.rolling_radius_m
    m = mujoco.MjModel.from_xml_string(TILTED.format(z=R - 0.005, roll=roll_deg))
    d = mujoco.MjData(m)
    el = TireElement(m, d, t, body="wheel")
    d.qvel[0], d.qvel[1] = 10.0, 10.0 / R
    with el.installed():
        for _ in range(40):
            mujoco.mj_step(m, d)
    w = el.tire.wheel
    assert w.camber_rad == pytest.approx(-math.radians(roll_deg), rel=1e-6)
    assert w.spin_radps == pytest.approx(-w.omega_radps * math.sin(w.camber_rad), rel=1e-3)
    snap = el.tire.tread_snapshot()
    left = snap["pressure_Pa"][snap["y_m"] > 0].sum()
    right = snap["pressure_Pa"][snap["y_m"] < 0].sum()
    assert (left > 1.2 * right) if w.camber_rad > 0 else (right > 1.2 * left)


def test_the_wrench_fields_and_last_are_the_steps_own(tire):
    """The compiled step applies F = Fx h + Fy l + Fz n and Mz n at c - R_e w (the module
    docstring's step 6) and writes the same numbers to `fields`; `last`, built when first
    asked for, describes the step even after a later `kinematics()` call, `force` and `slip`
    are its parts, and all three are None before the first step and after `reset`."""
    t = tire.copy()
    t.reset()
    R = t.rolling_radius_m
    m = mujoco.MjModel.from_xml_string(TILTED.format(z=R - 0.005, roll=5.0))  # camber: Fy, Mz and a lever arm
    d = mujoco.MjData(m)
    el = TireElement(m, d, t, body="wheel")
    d.qvel[0], d.qvel[1] = 10.0, 10.0 / R
    m.dof_frictionloss[1] = 150.0  # braking: Fx
    assert el.last is None and el.force is None and el.slip is None
    with el.installed():
        for _ in range(30):
            mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)  # a new time: one more advance, whose wrench is in qfrc_passive now
        last = el.last
        k, f = last.kinematics, last.force
        h, left, n, a, c = (np.array(v) for v in (k.heading, k.left, k.normal, k.axis, k.centre_m))
        assert f.fx_N < 0 and abs(f.fy_N) > 10.0 and abs(f.mz_Nm) > 0.1 and f.fz_N == k.normal_load_N > 0
        assert last.force_world_N == pytest.approx(tuple(f.fx_N * h + f.fy_N * left + f.fz_N * n), abs=1e-9)
        assert last.torque_world_Nm == pytest.approx(tuple(f.mz_Nm * n), abs=1e-12)
        w = n - (n @ a) * a
        assert np.linalg.norm(w) < 1 - 1e-4  # the camber tilts the lever off the normal
        assert last.point_world_m == pytest.approx(tuple(c - R * w / np.linalg.norm(w)), abs=1e-12)
        qfrc = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, np.array(last.force_world_N), np.array(last.torque_world_Nm),
                          np.array(last.point_world_m), el.body_id, qfrc)
        assert np.allclose(d.qfrc_passive, qfrc, rtol=1e-12, atol=1e-9)
        assert el.force == f == el.tire.force and el.slip == last.slip == el.tire.slip
        s = last.slip
        assert el.fields.tolist() == [*last.force_world_N, *last.torque_world_Nm, *k.contact_m, f.fx_N, f.fy_N, f.fz_N,
                                      f.mz_Nm, s.slip_ratio, s.slip_angle_rad, 1.0]
        def velocities(v):  # the kinematics at a new velocity, without a callback
            d.qvel[0] = v
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_comVel(m, d)
        velocities(3.0)
        assert el.kinematics().v_x_mps == pytest.approx(3.0, rel=1e-3) and el.last is last  # built once a step
        mujoco.mj_step(m, d)  # at the time of the mj_forward above: no advance
        assert el.last is last
        mujoco.mj_step(m, d)  # an advance at about 3 m/s, then kinematics at 9 m/s before `last` is first asked for
        velocities(9.0)
        assert el.kinematics().v_x_mps == pytest.approx(9.0, rel=1e-3)
        assert el.last.kinematics.v_x_mps == pytest.approx(3.0, rel=1e-2) == el.tire.wheel.vx_mps
        assert el.last.t_s == pytest.approx(el.tire.t - m.opt.timestep, abs=1e-12)
        el.reset()
        assert el.last is None and el.force is None and el.slip is None and not el.fields.any()
