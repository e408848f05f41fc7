"""Every shipped scenario loads and resolves; the sweep studies are all there."""
import math

import pytest

from mjtire.scenario import SCENARIO_DIR, load_toml, scenario_kind, tire_params
from mjtire.sweep import load_sweep, plan_points

SCENARIOS = sorted(SCENARIO_DIR.glob("*.toml"))
# Files of other tools (no `kind`): the friction theory's specs.
NOT_RUN_FILES = ("theory_", "single_block_check")

SWEEP_STUDIES = [
    "shape_rectangle", "shape_ellipse", "shape_trapezoid",
    "size_p0100", "size_p0125", "size_p0150", "size_p0300",
    "load_3000", "load_5000", "load_7000",
    "speed_10", "speed_30", "speed_40", "speed_10_6000N", "speed_30_6000N", "speed_40_6000N",
    "cornering", "combined_slip", "snapshots", "block_history",
]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_loads_and_resolves(path):
    data = load_toml(path)
    if "kind" not in data and path.stem.startswith(NOT_RUN_FILES):
        pytest.skip("not a sweep or vehicle scenario")
    kind = scenario_kind(data)
    if kind == "sweep":
        spec = load_sweep(path)
        assert sum(len(c) for c in plan_points(spec)) >= 1
    elif kind == "car":
        from mjtire.maneuvers import WHEELS, resolve_car, wheel_tire_params

        resolve_car(data, path.parent)
        for w in WHEELS:
            wheel_tire_params(data.get("tires") or {}, w, path.parent)
    elif kind == "transient":
        from mjtire.transient import spec_from_dict

        spec_from_dict(data, path.parent)
    else:
        tire_params(data, path.parent)


def test_sweep_studies_are_shipped():
    names = {p.stem for p in SCENARIOS}
    assert not set(SWEEP_STUDIES) - names


@pytest.mark.parametrize("name", SWEEP_STUDIES)
def test_study_header_and_settings(name):
    path = SCENARIO_DIR / f"{name}.toml"
    text = path.read_text()
    assert text.startswith("#") and "MODEL.md section 7" in text.split("kind")[0]
    spec = load_sweep(path)
    fp, v, load = spec.params.footprint, spec.speeds_mps, spec.loads_N
    assert spec.params.friction.temperature_C == 80.0
    if name.startswith("speed_"):
        assert v == (float(name.split("_")[1]),)
        assert (load, fp.pressure_Pa) == (((6000.0,), 3e5) if name.endswith("6000N") else ((2000.0,), 1e5))
    else:
        assert v == (27.0,)
    if name.startswith("shape_"):
        assert fp.shape == name[6:] and load == (2000.0,) and fp.pressure_Pa == 1e5
    if name.startswith("size_"):
        assert fp.shape == "rectangle" and load == (2000.0,)
        assert math.isclose(fp.pressure_Pa, int(name[6:]) * 1e3)
    if name.startswith("load_"):
        assert fp.shape == "ellipse" and fp.pressure_Pa == 3e5 and load == (float(name[5:]),)


def test_study_curves():
    rect = load_sweep(SCENARIO_DIR / "shape_rectangle.toml")
    assert len(rect.slips) == 31 and rect.slips[0] == 0.0 and math.isclose(rect.slips[-1], 0.3)
    corner = load_sweep(SCENARIO_DIR / "cornering.toml")
    assert corner.slips == (0.0,) and corner.slip_angles_deg[0] == 0.0 and corner.slip_angles_deg[-1] == 10.0
    comb = load_sweep(SCENARIO_DIR / "combined_slip.toml")
    assert comb.slips == (0.0, 0.03) and len(plan_points(comb)) == 2
    assert load_sweep(SCENARIO_DIR / "snapshots.toml").snapshots
    bh = load_sweep(SCENARIO_DIR / "block_history.toml")
    assert bh.block_history and bh.slips == (0.05,)
