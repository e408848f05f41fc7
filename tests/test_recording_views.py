"""Each kind of recording, built the way a user builds it, checked against its blueprint.

What a person opening the recording would check, without a viewer: every
view's entities exist and hold data (no "No data available."), no plot
draws round-off noise, curves against slip are time series on a slip time
line (x to the right, friction up), and the pictures are images.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rerun")

from mjtire.cli import main  # noqa: E402
from mjtire.recording_check import blueprint_views, check_recording, entity_contents, scalar_max_abs  # noqa: E402
from mjtire.scenario import SCENARIO_DIR  # noqa: E402


@pytest.fixture(autouse=True)
def _rerun_on(monkeypatch):
    monkeypatch.delenv("RERUN", raising=False)  # RERUN=off would skip the files


def _run(tmp_path, verb, scenario, *sets, jobs=None):
    rrd = tmp_path / f"{verb}.rrd"
    argv = [verb, str(SCENARIO_DIR / scenario), "--out", str(tmp_path / "out"), "--rrd", str(rrd)]
    for s in sets:
        argv += ["--set", s]
    if jobs is not None:
        argv += ["--jobs", str(jobs)]
    assert main(argv) == 0
    return rrd


def _names(views):
    return {v.name: v for v in views}


@pytest.fixture(scope="module")
def quarter_car(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("qc"), "run", "abs_known_slip.toml", "stop.time_s=0.15")


def test_quarter_car_recording_shows_what_it_holds(quarter_car):
    assert check_recording(quarter_car) == []
    views, timeline, n = blueprint_views(quarter_car)
    assert n == 1 and timeline == "sim_time"
    kinds = [v.kind for v in views]
    # 2D: lattice, footprint and (the heat on by default) the tread ring's temperatures.
    assert kinds.count("3D") == 1 and kinds.count("2D") == 3 and kinds.count("TimeSeries") >= 6
    # Pure braking: Mz and Fy are zero to round-off, so no view shows them; Fx and Fz are shown.
    peaks = scalar_max_abs(quarter_car)
    assert peaks["/timeseries/Mz_Nm"] < 1e-6 * peaks["/timeseries/Fz_N"]
    shown = {q for v in views for q in v.query}
    assert "/timeseries/Mz_Nm" not in shown and "/timeseries/Fy_N" not in shown
    assert {"/timeseries/Fx_N", "/timeseries/Fz_N", "/timeseries/slip"} <= shown
    # The tire as pictures: lattice and footprint are images, the wheel has a rim and the force arrow.
    c = entity_contents(quarter_car)
    for e in ("/lattice/u_x/image", "/footprint/pressure/image", "/footprint/shear/image", "/footprint/sliding/image"):
        assert "Image:buffer" in c[e].components, e
    assert "/lattice/u_y/image" not in c  # no lateral displacement under pure braking
    assert "Arrows3D:vectors" in c["/world/force"].components
    assert "Cylinders3D:radii" in c["/world/wheel/spin/rim"].components
    # The heat: the ring's strip and the footprint's T0 as images, the temperatures as series.
    for e in ("/thermal/ring/image", "/thermal/footprint/image"):
        assert "Image:buffer" in c[e].components, e
    assert {"/thermal/surface_C", "/thermal/surface_max_C", "/thermal/bulk_C", "/thermal/carcass_C"} <= shown


@pytest.fixture(scope="module")
def braking_sweep(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("sw"), "sweep", "shape_rectangle.toml",
                "sweep.slip={start = 0.0, stop = 0.12, num = 4}", "output.snapshots=true", jobs=1)


def test_sweep_recording_plots_curves_against_slip(braking_sweep):
    assert check_recording(braking_sweep) == []
    views, timeline, _ = blueprint_views(braking_sweep)
    assert timeline == "slip_percent"  # 0, 4, 8, 12 %
    series = [v for v in views if v.kind == "TimeSeries"]
    mu = next(v for v in series if v.name.startswith("friction coefficient"))
    assert mu.query == ("/curves/mu_x",)  # mu_y is zero under pure braking: not plotted
    assert not any("Mz" in q for v in views for q in v.query)
    assert not any("/curves/" in q for v in views if v.kind != "TimeSeries" for q in v.query)
    # The lattice and footprint of each point, on the same slip time line.
    c = entity_contents(braking_sweep)
    assert "slip_percent" in c["/lattice/u_x/image"].on["Image:buffer"]
    assert sorted(v.kind for v in views) == ["2D", "2D", "TimeSeries", "TimeSeries"]


def test_sweep_curve_values_on_the_slip_time_line(braking_sweep):
    from rerun.chunk import RrdReader

    t, v = [], []
    for ch in RrdReader(str(braking_sweep)).stream().filter(content="/curves/mu_x", components="Scalars:scalars",
                                                             has_timeline="slip_percent"):
        rb = ch.to_record_batch()
        t += rb.column("slip_percent").to_pylist()
        v += [x[0] for x in rb.column("Scalars:scalars").to_pylist()]
    order = np.argsort(t)
    assert [t[i] for i in order] == [0, 4, 8, 12]
    mu = np.array(v)[order]
    assert mu[0] == pytest.approx(0.0, abs=0.05) and mu[2] > 0.5  # friction grows with slip: up is up


def test_cornering_sweep_keeps_mu_y_and_mz(tmp_path):
    rrd = _run(tmp_path, "sweep", "cornering.toml", "sweep.slip_angle_deg=[1.0, 3.0]", jobs=1)
    assert check_recording(rrd) == []
    views, timeline, _ = blueprint_views(rrd)
    assert timeline == "slip_angle_deg"
    shown = {q for v in views for q in v.query}
    assert "/curves/mu_y" in shown and "/curves/Mz_Nm" in shown


@pytest.mark.slow
def test_car_recording_shows_the_car_and_four_footprints(tmp_path):
    rrd = _run(tmp_path, "run", "car_abs_100kmh.toml", "stop.time_s=0.3", "car.pre_roll_s=0.1")
    assert check_recording(rrd) == []
    views, timeline, _ = blueprint_views(rrd)
    by = _names(views)
    assert sum(v.kind == "3D" for v in views) == 1
    from mjtire.recording_car import CAR_HEAT_VIEW

    # The four footprints and (the heat on by default) the four tread rings' surface temperatures.
    assert sorted(n for n, v in by.items() if v.kind == "2D") == [f"footprint {w}: p, |sigma|, sliding (orange)"
                                                                 for w in ("fl", "fr", "rl", "rr")] + [CAR_HEAT_VIEW]
    c = entity_contents(rrd)
    for e in ("/world/car", "/world/wheels/fl", "/world/wheels/rr"):
        assert "Transform3D:quaternion" in c[e].components, e
    assert "Arrows3D:vectors" in c["/world/forces"].components and "LineStrips3D:strips" in c["/world/path"].components
    shown = {q for v in views for q in v.query}
    # Straight braking without drive: the drive torques are zero, so no plot of them.
    assert not any("drive_torque" in q for q in shown)
    assert {f"/timeseries/{w}_Fz_N" for w in ("fl", "fr", "rl", "rr")} <= shown
    assert {f"/thermal/{w}_surface_C" for w in ("fl", "fr", "rl", "rr")} <= shown
    for w in ("fl", "fr", "rl", "rr"):
        assert "Image:buffer" in c[f"/thermal/ring_{w}/image"].components, w


def test_check_finds_empty_views_and_noise(tmp_path):
    """The check itself: a blueprint with a view on missing data and one on noise fails."""
    import rerun as rr
    import rerun.blueprint as rrb

    p = tmp_path / "bad.rrd"
    rec = rr.RecordingStream("mjtire", recording_id="bad")
    rec.save(str(p))
    rec.send_columns("a/noise", indexes=[rr.TimeColumn("sim_time", duration=[0.0, 0.1])],
                     columns=rr.Scalars.columns(scalars=[1e-13, -2e-13]))
    rec.send_columns("a/real", indexes=[rr.TimeColumn("sim_time", duration=[0.0, 0.1])],
                     columns=rr.Scalars.columns(scalars=[1.0, 2.0]))
    rec.log("curves/mu", rr.LineStrips2D([[[0.0, 0.0], [0.1, 1.0]]]), static=True)
    rec.send_blueprint(rrb.Blueprint(rrb.Horizontal(rrb.TimeSeriesView(origin="/a", name="plots"),
                                                    rrb.Spatial2DView(origin="/lattice", name="lattice"),
                                                    rrb.Spatial2DView(origin="/curves", name="mu-slip")),
                                     rrb.TimePanel(timeline="sim_time")), make_active=True, make_default=True)
    rec.disconnect()
    problems = check_recording(p)
    assert any("'lattice'" in q and "empty" in q for q in problems)
    assert any("/a/noise" in q and "round-off" in q for q in problems)
    assert any("'mu-slip'" in q and "2D view" in q for q in problems)
    assert not any("/a/real" in q for q in problems)
