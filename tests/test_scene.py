"""The road from the scene: ray casts against plane, box, heightfield; slopes, bumps, edges, the car's own geoms."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire import Tire, TireElement
from mjtire.brakes import Brake, find_brake
from mjtire.road import SceneRoad
from mjtire.vehicle import settle_vertical

MODELS = Path(__file__).resolve().parent.parent / "models"
QC = MODELS / "quarter_car"


@pytest.fixture(scope="module")
def tire():
    return Tire()


ROADS = """
<mujoco>
  <compiler angle="radian"/>
  <option timestep="0.001"/>
  <worldbody>
    <!-- a ramp whose top face passes through the origin, tilted by pitch about y -->
    <geom name="ramp" type="box" size="2 2 0.1" pos="{px} 0 {pz}" euler="0 {pitch} 0"/>
    <geom name="high" type="box" size="0.5 0.5 0.05" pos="10 0 0.05" group="{group}"/>
    <geom name="ground" type="plane" size="20 20 0.1" pos="0 0 -1"/>
    <body name="car" pos="0 0 0.5">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="350" diaginertia="1 1 1"/>
      <!-- a visible chassis geom under the wheel centre: never road -->
      <geom name="skirt" type="box" size="0.05 0.05 0.01" pos="0 0 -0.2" contype="0" conaffinity="0"/>
      <body name="wheel">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="10" diaginertia="0.2 0.4 0.2"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def roads(pitch=0.0, group=0):
    return ROADS.format(pitch=pitch, group=group, px=-0.1 * math.sin(pitch), pz=-0.1 * math.cos(pitch))


def element_on(xml, tire, **kw):
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    return m, d, TireElement(m, d, t, **kw)


def place(m, d, x, z):
    d.qpos[0], d.qpos[1] = x, z - 0.5
    mujoco.mj_forward(m, d)


def test_flat_road_load_and_frame_through_rays(tire):
    """On a level box the rays give the radial spring's load, the road normal and a contact on the surface."""
    m, d, el = element_on(roads(), tire)
    assert el.road.mode == "rays"
    k, R = tire.params.radial_stiffness_N_per_m, tire.params.lattice.radius_m
    place(m, d, 0.3, R - 0.012)
    kin = el.kinematics()
    assert kin.normal_load_N == pytest.approx(k * 0.012, rel=1e-9)
    assert kin.normal == pytest.approx((0, 0, 1), abs=1e-12)
    assert kin.contact_m == pytest.approx((0.3, 0.0, 0.0), abs=1e-9)
    assert kin.road_geom == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ramp")  # through the car's own skirt
    assert 7 < el.contact.rays <= 9  # centre + 2 x 3 fan rays, and again past the skirt


@pytest.mark.parametrize("grade", [0.15, -0.3])
def test_slope_uses_the_local_normal(tire, grade):
    """On a tilted box the load is the spring on the depth below the tilted surface and the
    heading lies in it; the contact is straight 'below' the wheel along the normal."""
    pitch = -math.atan(grade)  # rises towards +x for grade > 0
    m, d, el = element_on(roads(pitch), tire)
    k, R = tire.params.radial_stiffness_N_per_m, tire.params.lattice.radius_m
    n = np.array([math.sin(pitch), 0.0, math.cos(pitch)])
    x = 0.4
    z_surface = grade * x
    h_perp = R - 0.01  # centre 1 cm deeper than the unloaded radius, measured along the normal
    centre = np.array([x, 0, z_surface]) + h_perp * n
    place(m, d, centre[0], centre[2])
    kin = el.kinematics()  # cast down world z first, then again along the normal found
    assert kin.normal == pytest.approx(tuple(n), abs=1e-9)
    assert kin.normal_load_N == pytest.approx(k * 0.01, rel=1e-6)
    assert np.asarray(kin.heading) @ n == pytest.approx(0.0, abs=1e-12)
    assert kin.contact_m == pytest.approx(tuple(centre - h_perp * n), abs=1e-9)


def test_fast_plane_path_equals_the_rays(tire):
    """A single plane is computed analytically; the rays give the same contact at any pose, cambered too."""
    m = mujoco.MjModel.from_xml_path(str(QC / "scene.xml"))
    d = mujoco.MjData(m)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "wheel")
    fast = SceneRoad(m, bid, 0.316)
    rays = SceneRoad(m, bid, 0.316)
    assert fast.mode == "plane"
    rays.mode = "rays"
    mujoco.mj_forward(m, d)
    for z, camber in ((0.30, 0.0), (0.305, 0.05), (0.29, -0.1)):
        c = np.array([1.0, 0.2, z])
        a = np.array([0.0, math.cos(camber), math.sin(camber)])
        f, r = fast.query(d, c, a), rays.query(d, c, a)
        assert f.in_contact and r.in_contact
        assert f.depth_m == pytest.approx(r.depth_m, abs=1e-12)
        assert f.point_m == pytest.approx(r.point_m, abs=1e-12)
        assert f.normal == pytest.approx(r.normal, abs=1e-12)
        assert f.depth_m == pytest.approx(0.316 * math.cos(camber) - z, abs=1e-12)


def test_over_the_edge_or_off_the_road_is_airborne(tire):
    m, d, el = element_on(roads(), tire)
    R = tire.params.lattice.radius_m
    place(m, d, 2.0 + 0.5 * R, R - 0.01)  # beyond the box's edge, the ground plane 1 m below
    kin = el.kinematics()
    assert kin.normal_load_N == 0.0 and kin.road_geom == -1 and not kin.in_contact
    with el.installed():
        d.qvel[0] = 5.0
        mujoco.mj_step(m, d)
    assert el.last.force.fz_N == 0.0 and el.last.force_world_N == (0.0, 0.0, 0.0)


def test_excluded_group_is_not_road(tire):
    R = tire.params.lattice.radius_m
    for group, excluded, road in ((0, (), "high"), (3, (3,), None)):
        m, d, el = element_on(roads(group=group), tire, exclude_groups=excluded)
        place(m, d, 10.0, 0.1 + R - 0.01)
        kin = el.kinematics()
        if road is None:
            assert kin.normal_load_N == 0.0  # the excluded box is seen through; the ground is far below
        else:
            assert kin.road_geom == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, road)
            assert kin.normal_load_N == pytest.approx(0.01 * tire.params.radial_stiffness_N_per_m, rel=1e-6)


def test_fan_ray_meets_a_curb_before_the_centre_does(tire):
    """A curb ahead loads the tire through its front before the wheel is over it; the load
    then acts along the ray towards the centre (backwards and up)."""
    R = tire.params.lattice.radius_m
    m, d, el = element_on(roads(), tire)
    place(m, d, 10.0 - 0.5 - 0.1, R - 0.005)  # 10 cm before the 10 cm high box
    kin = el.kinematics()
    assert kin.road_geom == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "high")
    assert kin.normal[0] < -0.2 and kin.normal[2] > 0.5
    assert kin.normal_load_N > 0.01 * tire.params.radial_stiffness_N_per_m


@pytest.mark.slow
def test_box_bump_gives_a_load_peak_and_the_load_returns(tire):
    """Rolling at 10 m/s over a 2 cm bump (suspension quarter car): the load peaks well above
    the static load and returns to it within 2 % a second later."""
    m = mujoco.MjModel.from_xml_path(str(QC / "scene_bump.xml"))
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    mujoco.mj_forward(m, d)
    settle_vertical(m, d, el)
    d.qvel[0], d.qvel[3] = 10.0, 10.0 / t.rolling_radius_m
    x, load = [], []
    with el.installed():
        while d.time < 1.8:
            mujoco.mj_step(m, d)
            x.append(float(d.qpos[0]))
            load.append(el.last.kinematics.normal_load_N)
    x, load = np.array(x), np.array(load)
    static = float(np.mean(load[(x > 0.5) & (x < 2.5)]))
    assert static == pytest.approx(360 * 9.81, rel=0.02)
    on = (x > 2.8) & (x < 3.5)
    assert load[on].max() > 1.5 * static
    assert np.mean(load[x > x[-1] - 1.5]) == pytest.approx(static, rel=0.02)


def braking_run(tire, scene, seconds=0.3):
    m = mujoco.MjModel.from_xml_path(str(QC / scene))
    d = mujoco.MjData(m)
    t = tire.copy()
    t.reset()
    el = TireElement(m, d, t)
    br = Brake(m, d, find_brake(m, el.joint_id))
    d.qpos[1] = -360 * 9.81 / t.params.radial_stiffness_N_per_m
    d.qvel[0], d.qvel[2] = 20.0, 20.0 / t.rolling_radius_m
    fx = []
    with el.installed(), br.installed():
        d.ctrl[1] = 900.0
        while d.time < seconds - 1e-9:
            mujoco.mj_step(m, d)
            fx.append(el.last.force.fx_N)
    return el, float(d.qvel[0]), np.array(fx)


def test_plane_and_flat_heightfield_agree(tire):
    """The same braking run on the plane (fast path) and on a flat heightfield (rays): within 1 %."""
    el_p, v_p, fx_p = braking_run(tire, "scene.xml")
    el_h, v_h, fx_h = braking_run(tire, "scene_hfield.xml")
    assert el_p.road.mode == "plane" and el_h.road.mode == "rays"
    assert v_h == pytest.approx(v_p, rel=0.01)
    assert np.mean(fx_h) == pytest.approx(np.mean(fx_p), rel=0.01)
    assert np.mean(fx_p) < -1500.0
