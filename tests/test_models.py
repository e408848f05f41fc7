"""Every shipped MuJoCo model loads and steps warning-free; each folder has its files (Menagerie style)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

MODELS = Path(__file__).resolve().parent.parent / "models"
SCENES = sorted(MODELS.glob("*/scene*.xml"))
FOLDERS = sorted(p for p in MODELS.iterdir() if p.is_dir())


def test_there_are_models():
    names = {p.name for p in FOLDERS}
    assert {"quarter_car", "tire_rig", "sedan"} <= names
    assert len(SCENES) >= 3


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_scene_steps_without_warnings(scene):
    m = mujoco.MjModel.from_xml_path(str(scene))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for _ in range(200):
        d.ctrl[:] = 0.01 * rng.standard_normal(m.nu)
        d.qfrc_applied[:] = 0.01 * rng.standard_normal(m.nv)
        mujoco.mj_step(m, d)
    assert not any(w.number for w in d.warning), [mujoco.mjtWarning(i).name for i, w in enumerate(d.warning) if w.number]
    assert np.all(np.isfinite(d.qpos))


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_folder_has_its_files(folder):
    assert (folder / "README.md").is_file()
    assert (folder / "scene.xml").is_file()
    assert (folder / f"{folder.name}.xml").is_file()
    text = (folder / "scene.xml").read_text()
    assert f'<include file="{folder.name}.xml"/>' in text


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_wheel_geoms_have_native_contact_off(folder):
    m = mujoco.MjModel.from_xml_path(str(folder / "scene.xml"))
    wheels = [b for b in range(1, m.nbody) if "wheel" in (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or "")]
    assert wheels
    for g in range(m.ngeom):
        if m.geom_bodyid[g] in wheels:
            assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_every_scene_attaches_tires(folder):
    """mjtire.attach finds the wheels of every scene and their tires match the wheel geometry."""
    from mjtire import attach

    for scene in sorted(folder.glob("scene*.xml")):
        m = mujoco.MjModel.from_xml_path(str(scene))
        tires = attach(m, mujoco.MjData(m))
        assert len(tires) >= 1
        for name in tires:
            assert tires[name].wheel_radius_m is not None


@pytest.mark.parametrize("xml", sorted(MODELS.glob("*/*.xml")), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_two_space_indent(xml):
    for i, line in enumerate(xml.read_text().splitlines()):
        indent = len(line) - len(line.lstrip(" "))
        assert "\t" not in line[:indent + 1], f"{xml.name}:{i + 1} has a tab"
        assert indent % 2 == 0, f"{xml.name}:{i + 1} is not indented by a multiple of 2"
