"""Tire sizes: designations, scaling, presets, steps from the tire's stiffness, the radius check on attach."""

import subprocess
import sys
from pathlib import Path

import mujoco
import pytest

from mjtire import ParameterError, Tire, TireElement, TireElementError, TireParams, TireSize, attach, tire_from_size
from mjtire.params import PRESETS, STEP_MARGIN

ROOT = Path(__file__).resolve().parent.parent


def test_designation_geometry():
    s = TireSize.parse("205/55 R16")
    assert s.outer_radius_m == pytest.approx(0.31595)
    assert s.section_height_m == pytest.approx(0.11275)
    lt = TireSize.parse("LT235/75R15 104/101S")
    assert lt.light_truck and lt.outer_radius_m == pytest.approx(0.5 * 15 * 0.0254 + 0.235 * 0.75)
    assert TireSize.parse("225/45 ZR17 94W").rim_diameter_m == pytest.approx(17 * 0.0254)


@pytest.mark.parametrize("bad", ["205/55", "205-55 R16", "R16 205/55", "", "205/5 R16", "2050/55 R16"])
def test_bad_designation_names_the_field(bad):
    with pytest.raises(ParameterError, match="tire.size"):
        TireSize.parse(bad)


def test_reference_size_is_the_default_tire():
    assert tire_from_size("205/55 R16") == TireParams() == PRESETS["passenger"]()


@pytest.mark.parametrize("name, radius_mm, width_mm", [("sport", 317.2, 225), ("compact", 291.6, 175),
                                                        ("light_truck", 366.8, 235)])
def test_presets_scale_with_their_size(name, radius_mm, width_mm):
    p = PRESETS[name]()
    ref = TireParams()
    assert p.lattice.radius_m * 1e3 == pytest.approx(radius_mm, abs=0.1)
    assert p.lattice.tread_width_m / ref.lattice.tread_width_m == pytest.approx(width_mm / 205)
    assert p.footprint.width_m == pytest.approx(p.lattice.tread_width_m)
    assert p.tread_on_block_frequency_radps() * p.body_dt_s <= STEP_MARGIN
    mass = p.lattice.mass_tread_kg + p.lattice.mass_sidewall_kg
    assert (15.0 < mass < 17.0) if name == "light_truck" else (6.0 < mass < 10.0)
    # A bigger, harder-pumped light-truck tire is stiffer; the compact one softer.
    k = p.radial_stiffness_N_per_m / ref.radial_stiffness_N_per_m
    assert {"sport": 1.0 < k < 1.4, "compact": 0.8 < k < 1.0, "light_truck": 1.6 < k < 2.0}[name]


def test_small_tire_gets_shorter_steps_instead_of_a_refusal():
    """A 3 cm wheel: the default steps would be refused; the size picks stable ones."""
    p = tire_from_size(radius_m=0.03, width_m=0.02)
    assert p.lattice.radius_m == 0.03
    assert p.dt_s < TireParams().dt_s
    assert p.tread_on_block_frequency_radps() * p.body_dt_s <= STEP_MARGIN
    with pytest.raises(ParameterError, match="body step"):
        p.replace(dt_s=1e-4, body_substeps=5).validate()
    tire = Tire(p)
    assert tire.rolling_radius_m == 0.03


TOY = """
<mujoco>
  <compiler angle="radian"/>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 1"/>
    <body name="car" pos="0 0 0.03">
      <joint type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1e-3 1e-3 1e-3"/>
      <body name="wheel">
        <joint name="spin" type="hinge" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="0.05" diaginertia="1e-5 2e-5 1e-5"/>
        <geom name="rim" type="{geom}" size="{size}" euler="1.5707963 0 0" contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.mark.parametrize("geom, size", [("cylinder", "0.03 0.01"), ("ellipsoid", "0.03 0.03 0.01"), ("sphere", "0.03")])
def test_radius_mismatch_is_refused_with_both_numbers(geom, size):
    m = mujoco.MjModel.from_xml_string(TOY.format(geom=geom, size=size))
    d = mujoco.MjData(m)
    with pytest.raises(TireElementError, match=r"tire radius 0.3160 m and wheel 'wheel' radius 0.0300 m"):
        TireElement(m, d, Tire())
    TireElement(m, d, Tire(), check_radius=False)  # explicitly off
    el = TireElement(m, d, Tire(tire_from_size(radius_m=0.0295, width_m=0.02)))  # within 5 %
    assert el.wheel_radius_m == pytest.approx(0.03, rel=1e-6)
    tires = attach(m, d, params="from_geometry")
    assert tires["wheel"].tire.params.lattice.radius_m == pytest.approx(0.03, rel=1e-6)


def test_mesh_wheel_radius():
    verts = " ".join(f"{0.3 * c:.6f} {y} {0.3 * s:.6f}" for c, s in ((1, 0), (0, 1), (-1, 0), (0, -1)) for y in (-0.1, 0.1))
    xml = TOY.replace('<geom name="rim" type="{geom}" size="{size}" euler="1.5707963 0 0"',
                      '<geom name="rim" type="mesh" mesh="rim"')
    xml = xml.replace("<worldbody>", f'<asset><mesh name="rim" vertex="{verts}"/></asset>\n  <worldbody>')
    m = mujoco.MjModel.from_xml_string(xml)
    el = TireElement(m, mujoco.MjData(m), Tire(), check_radius=False)
    assert el.wheel_radius_m == pytest.approx(0.3, rel=1e-6)
    with pytest.raises(TireElementError, match=r"radius 0.3000 m \(geom rim\) differ by 5 % \(more than 5 %\)"):
        TireElement(m, mujoco.MjData(m), Tire())  # 0.316 m on a 0.300 m wheel: 5.3 % apart


def test_cli_bad_size_exits_2(tmp_path):
    scen = tmp_path / "s.toml"
    scen.write_text((ROOT / "scenarios" / "abs_known_slip.toml").read_text().replace('preset = "passenger"', ""))
    r = subprocess.run([sys.executable, "-m", "mjtire.cli", "run", str(scen), "--out", str(tmp_path / "out"),
                        "--set", "model.mjcf=quarter_car/scene.xml", "--set", "tire.size='205/55 Q16'"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2, r.stderr
    assert "tire.size" in r.stderr and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
