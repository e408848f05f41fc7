"""The car-level API: attach, brakes and drive through actuators, parking on a slope, reverse slip,
outputs for MuJoCo-side code, independence of tires and MjData."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire import TIRE_FIELDS, Tire, TireElement, TireElementError, WheelState, attach
from mjtire.brakes import Brake, find_brake

ROOT = Path(__file__).resolve().parent.parent
SEDAN = ROOT / "models" / "sedan"
QC = ROOT / "models" / "quarter_car" / "scene.xml"
CORNERS = ["front_left_wheel", "front_right_wheel", "rear_left_wheel", "rear_right_wheel"]


def sedan(scene="scene.xml", **kw):
    m = mujoco.MjModel.from_xml_path(str(SEDAN / scene))
    d = mujoco.MjData(m)
    return m, d, attach(m, d, **kw)


def test_attach_finds_four_wheels_their_spin_hinges_brakes_and_motors():
    m, d, tires = sedan()
    assert tires.names == CORNERS
    assert [tires[n].hinge for n in CORNERS] == [n.replace("wheel", "spin") for n in CORNERS]  # beside the steer hinge
    assert all(tires.brakes[n] is not None and tires.motors[n] >= 0 for n in CORNERS)
    assert len({id(tires[n].tire) for n in CORNERS}) == 4  # one tire each
    with tires.installed():
        assert mujoco.get_mjcb_passive() is not None and mujoco.get_mjcb_act_bias() is not None
    assert mujoco.get_mjcb_passive() is None and mujoco.get_mjcb_act_bias() is None and mujoco.get_mjcb_sensor() is None


def test_standing_car_carries_its_weight_and_copies_outputs_to_mujoco():
    m, d, tires = sedan(userdata=True)
    mujoco.mj_resetDataKeyframe(m, d, 0)  # "standing"
    with tires.installed():
        tires.set_brake(500.0)
        for _ in range(100):
            mujoco.mj_step(m, d)
    loads = [tires.reading(n).normal_load_N for n in CORNERS]
    weight = float(m.body_subtreemass[1]) * 9.81
    assert sum(loads) == pytest.approx(weight, rel=1e-3)
    assert np.max(np.abs(d.qvel)) < 1e-3
    for k, n in enumerate(CORNERS):
        f = tires[n].fields
        assert f[TIRE_FIELDS.index("fz_N")] == loads[k] and f[TIRE_FIELDS.index("in_contact")] == 1.0
        assert np.array_equal(d.userdata[16 * k:16 * k + 16], f)
        s = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n.replace("wheel", "tire"))
        assert np.array_equal(d.sensordata[m.sensor_adr[s]:m.sensor_adr[s] + 16], f)
    assert np.array_equal(tires.fields()[:, 2], [tires[n].last.force_world_N[2] for n in CORNERS])


@pytest.mark.slow
def test_parked_on_a_15_percent_slope_with_brakes_held():
    """The car settles on the slope and then moves less than 1 mm in 5 s (at MuJoCo's default 2 ms step).
    It settles for 2 s with extra damping on its free joint: its fore-aft mode on the tires (4-5 Hz) is
    damped by the tires' Kelvin-Voigt dampers alone, under 1 %, and would ring for many seconds."""
    m, d, tires = sedan("scene_slope.xml")
    m.opt.timestep = 0.002
    phi = -math.atan(0.15)
    n = np.array([math.sin(phi), 0.0, math.cos(phi)])
    mujoco.mj_resetDataKeyframe(m, d, 0)  # "standing" on level ground, turned onto the slope
    d.qpos[0:3] = d.qpos[2] * n
    tilted = np.zeros(4)
    mujoco.mju_mulQuat(tilted, np.array([math.cos(phi / 2), 0.0, math.sin(phi / 2), 0.0]), d.qpos[3:7].copy())
    d.qpos[3:7] = tilted
    mujoco.mj_forward(m, d)
    path, along = [], []
    damping = m.dof_damping.copy()
    m.dof_damping[0:6] = (2e4, 2e4, 2e4, 5e3, 5e3, 5e3)
    with tires.installed():
        tires.set_brake(3000.0)
        while d.time < 7.0 - 1e-9:
            if d.time > 2.0 - 1e-9:
                m.dof_damping[:] = damping
            mujoco.mj_step(m, d)
            if d.time > 2.0 - 1e-9:
                path.append(d.qpos[0:3].copy())
                along.append(sum(tires[c].last.force.fx_N for c in CORNERS))
    path = np.array(path)
    moved = np.linalg.norm(path - path[0], axis=1)
    assert moved.max() < 1e-3
    assert np.linalg.norm(path[-250:].mean(0) - path[:250].mean(0)) < 2e-4  # no creep, only a decaying ringing
    # The tires carry the slope: their forces along the road add up to the weight's component.
    assert np.mean(along) == pytest.approx(float(m.body_subtreemass[1]) * 9.81 * math.sin(-phi), rel=0.01)
    assert all(tires.brakes[c].sticking for c in CORNERS)


def lifted_quarter_car(spin):
    """The quarter car held off the road (no gravity, no tire force), its wheel spinning."""
    m = mujoco.MjModel.from_xml_path(str(QC))
    m.opt.gravity[:] = 0.0
    d = mujoco.MjData(m)
    el = TireElement(m, d, Tire())
    br = Brake(m, d, find_brake(m, el.joint_id))
    d.qpos[1] = 0.2
    d.qvel[2] = spin
    return m, d, el, br


@pytest.mark.parametrize("spin", [30.0, -30.0])
def test_brake_stops_a_spinning_wheel_and_never_reverses_it(spin):
    m, d, el, br = lifted_quarter_car(spin)
    T, inertia = 60.0, 0.4
    omegas = []
    with el.installed(), br.installed():
        d.ctrl[1] = T
        for _ in range(400):
            mujoco.mj_step(m, d)
            omegas.append(float(d.qvel[2]))
    w = np.abs(omegas)
    assert np.all(np.diff(w) <= 1e-12)  # the spin only ever shrinks
    assert np.sign(omegas[0]) == np.sign(spin) and np.all(np.array(omegas) * spin >= -1e-12)  # never past zero
    assert w[-1] < 1e-9  # and then held
    slide = w > 1.0
    rate = -np.diff(w)[slide[1:]] / m.opt.timestep
    assert rate == pytest.approx(T / inertia, rel=1e-6)  # sliding: exactly the commanded torque
    assert br.torque_Nm * np.sign(spin) >= 0 or abs(br.torque_Nm) < 1e-6


def test_brake_holds_against_a_weaker_drive_and_yields_to_a_stronger_one():
    m, d, el, br = lifted_quarter_car(0.0)
    with el.installed(), br.installed():
        d.ctrl[1] = 200.0
        d.ctrl[0] = 150.0  # drive motor below the brake: held
        for _ in range(100):
            mujoco.mj_step(m, d)
        assert abs(d.qvel[2]) < 1e-9
        d.ctrl[0] = 300.0  # above it: spins up with the difference only
        w0 = float(d.qvel[2])
        for _ in range(100):
            mujoco.mj_step(m, d)
        assert (d.qvel[2] - w0) / (100 * m.opt.timestep) == pytest.approx(100.0 / 0.4, rel=1e-3)


def quarter_car_run(v, torque, seconds=0.4):
    m = mujoco.MjModel.from_xml_path(str(QC))
    d = mujoco.MjData(m)
    el = TireElement(m, d, Tire())
    br = Brake(m, d, find_brake(m, el.joint_id))
    d.qpos[1] = -360 * 9.81 / el.tire.params.radial_stiffness_N_per_m
    d.qvel[0], d.qvel[2] = v, v / el.tire.rolling_radius_m
    with el.installed(), br.installed():
        d.ctrl[1] = torque
        while d.time < seconds - 1e-9:
            mujoco.mj_step(m, d)
    return el


def test_reverse_braking_gives_positive_slip_like_forward():
    fwd, rev = quarter_car_run(10.0, 700.0), quarter_car_run(-10.0, 700.0)
    assert fwd.last.slip.slip_ratio > 0.005 and rev.last.slip.slip_ratio > 0.005
    assert rev.last.slip.slip_ratio == pytest.approx(fwd.last.slip.slip_ratio, rel=0.1)
    assert fwd.last.force.fx_N < 0 < rev.last.force.fx_N  # the force opposes the travel in both


def test_slip_angle_sign_follows_the_lateral_sliding_in_both_directions():
    """theta > 0 when the wheel slides to its left, forwards and backwards, and Fy < 0 then."""
    tire = Tire()
    for vx in (10.0, -10.0):
        tire.reset()
        tire.synchronize(0.0, WheelState(vx, 0.5, vx / tire.rolling_radius_m, 3000.0))
        f = tire.advance(0.25)
        assert tire.slip.slip_angle_rad == pytest.approx(math.atan2(0.5, 10.0))
        assert f.fy_N < -100.0


def run_sedan(commands, steps, threads=1):
    """Step sedans with the given brake commands (one MjData each, one model), alternately."""
    m = mujoco.MjModel.from_xml_path(str(SEDAN / "scene.xml"))
    runs = []
    for cmd in commands:
        d = mujoco.MjData(m)
        d.qvel[0] = 15.0
        tires = attach(m, d, threads=threads)
        tires.match_spin()
        runs.append((d, tires, cmd))
    for _, tires, _ in runs:
        tires.install()
    try:
        for _, tires, cmd in runs:
            tires.set_brake(cmd)
        for _ in range(steps):
            for d, _, _ in runs:
                mujoco.mj_step(m, d)
    finally:
        for _, tires, _ in runs:
            tires.uninstall()
    return [(d.qpos.copy(), d.qvel.copy(), tires.fields()) for d, tires, _ in runs]


def test_four_tires_and_two_mjdata_are_independent():
    """Two sedans on one model, braked differently wheel by wheel, stepped alternately: each is
    bit-identical to running alone (tires, brakes and the road lookup keep no shared state)."""
    a = {"front_left_wheel": 900.0, "front_right_wheel": 0.0, "rear_left_wheel": 300.0, "rear_right_wheel": 0.0}
    b = {"front_left_wheel": 0.0, "front_right_wheel": 1500.0, "rear_left_wheel": 0.0, "rear_right_wheel": 600.0}
    steps = 60
    (alone_a,), (alone_b,) = run_sedan([a], steps), run_sedan([b], steps)
    both = run_sedan([a, b], steps)
    for got, ref in zip(both, (alone_a, alone_b)):
        for x, y in zip(got, ref):
            assert np.array_equal(x, y)
    assert not np.array_equal(alone_a[1], alone_b[1])
    fx = alone_a[2][:, TIRE_FIELDS.index("fx_N")]
    assert fx[0] < fx[2] < -100.0 and abs(fx[1]) < abs(fx[2])  # the harder a wheel is braked, the more it pulls


def test_tires_advancing_on_threads_match_one_by_one():
    """attach(..., threads=2): the four tires' compiled steps run concurrently, bit-identical to serial."""
    a = {"front_left_wheel": 900.0, "front_right_wheel": 0.0, "rear_left_wheel": 300.0, "rear_right_wheel": 0.0}
    (serial,), (threaded,) = run_sedan([a], 40), run_sedan([a], 40, threads=2)
    for x, y in zip(serial, threaded):
        assert np.array_equal(x, y)


def test_bad_wheel_names_and_missing_actuators_are_named():
    m = mujoco.MjModel.from_xml_path(str(SEDAN / "scene.xml"))
    d = mujoco.MjData(m)
    with pytest.raises(TireElementError, match="no body with a spin hinge matches '\\*axle\\*'"):
        attach(m, d, wheels="*axle*")
    with pytest.raises(TireElementError, match="no body named 'front_wheel'"):
        attach(m, d, wheels=["front_wheel"])
    tires = attach(m, d, wheels=["front_*"])
    assert tires.names == CORNERS[:2]
    with pytest.raises(TireElementError, match="no wheel 'rear_left_wheel'"):
        tires.set_brake({"rear_left_wheel": 100.0})
    two = mujoco.MjModel.from_xml_string("""
<mujoco><worldbody><geom type="plane" size="0 0 1"/>
  <body name="wheel" pos="0 0 0.31"><joint type="slide" axis="0 0 1"/><joint name="spin" type="hinge" axis="0 1 0"/>
    <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/></body></worldbody></mujoco>""")
    t2 = attach(two, mujoco.MjData(two))
    assert t2.brakes["wheel"] is None
    with pytest.raises(TireElementError, match='add <general joint="spin" gainprm="0" biastype="user"'):
        t2.set_brake(100.0)
    with pytest.raises(TireElementError, match="no motor on hinge 'spin'"):
        t2.set_drive(100.0)


def test_mujoco_rollout_on_two_threads_gives_each_trajectory_the_bits_of_its_own_loop():
    """`mujoco.rollout` of four initial states (speeds, brake commands) on two MjData in two threads,
    each MjData with its own tires: every trajectory equals an mj_step loop from its state on a fresh
    car bit for bit.  A thread's next trajectory starts back in time, where its tires reset."""
    from mujoco import rollout

    m = mujoco.MjModel.from_xml_path(str(SEDAN / "scene.xml"))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    steps, cases = 30, [(10.0, 0.0), (15.0, 1200.0), (20.0, 400.0), (25.0, 2500.0)]

    def car(speed):
        d = mujoco.MjData(m)
        d.qvel[0] = speed
        tires = attach(m, d)
        tires.match_spin()
        x = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, x, spec)
        return d, tires, x

    states, controls, loops = [], [], []
    for speed, brake in cases:
        d, tires, x = car(speed)
        with tires.installed():
            tires.set_brake(brake)
            ctrl = d.ctrl.copy()
            traj = np.empty((steps, x.size))
            for i in range(steps):
                mujoco.mj_step(m, d)
                mujoco.mj_getState(m, d, traj[i], spec)
        states.append(x)
        controls.append(np.tile(ctrl, (steps, 1)))
        loops.append(traj)
    cars = [car(5.0) for _ in range(2)]
    for _, tires, _ in cars:
        tires.install()
    try:
        got, _ = rollout.rollout(m, [d for d, _, _ in cars], np.array(states), np.array(controls), nstep=steps)
    finally:
        for _, tires, _ in cars:
            tires.uninstall()
    for traj, ref in zip(got, loops):
        assert np.array_equal(traj, ref)
    lost = [speed - traj[-1, 1 + m.nq] for (speed, _), traj in zip(cases, loops)]  # time, qpos, qvel
    assert abs(lost[0]) < 0.01 < 0.1 < lost[2] < lost[1]  # rolling keeps its speed, braking sheds it
