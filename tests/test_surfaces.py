"""Surfaces per road geom: a wet patch halves the locked-wheel friction, mu-split, user data, bad input."""

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire import ParameterError, Surface, Tire, TireElement, TireElementError, attach
from mjtire.brakes import Brake, find_brake
from mjtire.friction import FrictionLaw
from mjtire.params import FrictionParams

ROOT = Path(__file__).resolve().parent.parent
QC = ROOT / "models" / "quarter_car"
SEDAN = ROOT / "models" / "sedan"


def test_scaled_law_scales_both_branches():
    law = FrictionLaw.from_params(FrictionParams())
    half = law.scaled(0.5)
    for v in (1e-3, 0.03, 3.0):
        for r in (0.0, 0.01, np.inf):
            assert half.mu(v, r) == pytest.approx(0.5 * law.mu(v, r), rel=1e-12)
    assert half.r0_m == law.r0_m
    with pytest.raises(ParameterError, match="friction_scale"):
        law.scaled(0.0)


def test_locked_wheel_on_a_wet_patch_has_half_the_friction():
    """Locked at 20 m/s across the boundary onto friction scale 0.5: the road friction halves within 2 %."""
    m = mujoco.MjModel.from_xml_path(str(QC / "scene_wet.xml"))
    d = mujoco.MjData(m)
    tire = Tire()
    el = TireElement(m, d, tire, surfaces={"wet_patch": Surface(friction_scale=0.5)})
    br = Brake(m, d, find_brake(m, el.joint_id))
    d.qpos[0] = 12.0  # 3 m before the patch
    d.qpos[1] = -360 * 9.81 / tire.params.radial_stiffness_N_per_m
    d.qvel[0] = 20.0
    x, mu, v = [], [], []
    with el.installed(), br.installed():
        d.ctrl[br.actuator_id] = 20000.0
        while d.qpos[0] < 18.5:
            mujoco.mj_step(m, d)
            f = el.last.force
            x.append(float(d.qpos[0]))
            mu.append(-f.road_fx_N / f.fz_N)
            v.append(el.last.slip.v_c_mps)
    x, mu, v = map(np.array, (x, mu, v))
    dry, wet = (x > 13.0) & (x < 14.6), (x > 16.0) & (x < 18.5)
    assert el.last.slip.slip_ratio == 1.0
    law = el.surfaces.laws[0]
    speed_effect = law.mu(v[wet].mean()) / law.mu(v[dry].mean())  # the car slowed a little meanwhile
    assert mu[wet].mean() / mu[dry].mean() / speed_effect == pytest.approx(0.5, rel=0.02)
    assert mu[dry].mean() > 0.4
    # Per tread column, not the whole tire: with the footprint centre on the boundary, half
    # the footprint is on each surface and the friction lies halfway.
    across = np.abs(x - 15.0) < 0.011
    assert across.any()
    assert mu[across].mean() / mu[dry].mean() == pytest.approx(0.75, abs=0.06)


@pytest.mark.slow
def test_mu_split_brakes_each_side_on_its_own_surface():
    """Left wheels on the tire's own road, right wheels on half the friction: locked, the right
    tires pull half as hard and the car yaws towards the grippy side."""
    m = mujoco.MjModel.from_xml_path(str(SEDAN / "scene_split.xml"))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qvel[0] = 20.0
    tires = attach(m, d, surfaces={"split_right": Surface(friction_scale=0.5)})
    tires.match_spin()
    mu = {n: [] for n in tires.names}
    with tires.installed():
        tires.set_brake(20000.0)
        for _ in range(300):
            mujoco.mj_step(m, d)
            for n in tires.names:
                f = tires[n].last.force
                mu[n].append(-f.road_fx_N / f.fz_N)
    late = {n: float(np.mean(v[150:])) for n, v in mu.items()}
    for side in ("front", "rear"):
        assert late[f"{side}_right_wheel"] / late[f"{side}_left_wheel"] == pytest.approx(0.5, rel=0.03)
    assert d.qvel[5] > 0.02  # yaw rate towards +z: the car turns left, towards the grippy side


def test_friction_scale_from_geom_user_data():
    xml = (QC / "scene_wet.xml").read_text().replace(
        '<geom name="wet_patch" type="box"', '<geom name="wet_patch" user="0.6" type="box"').replace(
        '<include file="quarter_car.xml"/>', '<include file="quarter_car.xml"/>\n  <size nuser_geom="1"/>')
    m = mujoco.MjModel.from_xml_string(xml, {"quarter_car.xml": (QC / "quarter_car.xml").read_bytes()})
    el = TireElement(m, mujoco.MjData(m), Tire(), surface_user_index=0)
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "wet_patch")
    k = el.surfaces.surface_of[g]
    assert k > 0 and el.surfaces.surface_of[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "dry")] == 0
    assert np.allclose(el.surfaces.laws[k].table, 0.6 * el.surfaces.laws[0].table)
    with pytest.raises(TireElementError, match="surface_user_index"):
        TireElement(m, mujoco.MjData(m), Tire(), surface_user_index=1)


def test_bad_surfaces_are_named(tmp_path):
    m = mujoco.MjModel.from_xml_path(str(QC / "scene_wet.xml"))
    d = mujoco.MjData(m)
    with pytest.raises(TireElementError, match="surfaces.puddle: model has no geom named 'puddle'"):
        TireElement(m, d, Tire(), surfaces={"puddle": Surface(friction_scale=0.5)})
    with pytest.raises(ParameterError, match="surfaces.wet_patch.branches_csv: no such file"):
        TireElement(m, d, Tire(), surfaces={"wet_patch": Surface(branches_csv=str(tmp_path / "ice.csv"))})
    for key, value in (("surfaces.puddle.friction_scale", "0.5"), ("surfaces.wet_patch.branches_csv", "'ice.csv'")):
        r = subprocess.run([sys.executable, "-m", "mjtire.cli", "run", str(ROOT / "scenarios" / "wet_patch.toml"),
                            "--out", str(tmp_path / "out"), "--set", f"{key}={value}"],
                           capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 2, r.stderr
        assert key.rsplit(".", 1)[0] in r.stderr and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
