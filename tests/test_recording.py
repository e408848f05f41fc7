"""Rerun recordings read back with rerun's own reader (rerun.chunk.RrdReader)."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import textwrap
import types

import numpy as np
import pytest

rr = pytest.importorskip("rerun")
import pyarrow as pa  # noqa: E402  (rerun's dependency)
from rerun.chunk import RrdReader  # noqa: E402

from mjtire.io import write_csv_atomic  # noqa: E402
from mjtire.recording import TIMESERIES_COLUMNS, NullRecorder, Recorder, RerunRecorder, make_recorder, stress_colors  # noqa: E402
from mjtire.recording_images import lattice_pictures  # noqa: E402


@pytest.fixture(autouse=True)
def _rerun_on(monkeypatch):
    # RERUN=off makes rerun skip the file silently: never test with it.
    monkeypatch.delenv("RERUN", raising=False)


def _env():
    env = {k: v for k, v in os.environ.items() if k != "RERUN"}
    return env


def read_column(path, entity, component, timeline):
    """(times, values) of one component of an entity on a time line, sorted by time."""
    t, v = [], []
    for ch in RrdReader(str(path)).stream().filter(content=entity, components=component, has_timeline=timeline):
        rb = ch.to_record_batch()
        col = rb.column(timeline)
        if pa.types.is_duration(col.type):  # nanoseconds -> seconds
            t += [x / 1e9 for x in col.cast(pa.int64()).to_pylist()]
        else:
            t += col.to_pylist()
        v += rb.column(component).to_pylist()
    order = sorted(range(len(t)), key=lambda i: t[i])
    return [t[i] for i in order], [v[i] for i in order]


def read_static(path, entity, component):
    out = []
    for ch in RrdReader(str(path)).stream().filter(content=entity, components=component, is_static=True):
        out += ch.to_record_batch().column(component).to_pylist()
    return out


def read_images(path, entity, timeline):
    """(times, [(rows, cols, 4) uint8 arrays]) of an image entity on a time line, sorted by time."""
    t, imgs = [], []
    for ch in RrdReader(str(path)).stream().filter(content=entity, has_timeline=timeline):
        rb = ch.to_record_batch()
        if "Image:buffer" not in rb.schema.names:
            continue
        col = rb.column(timeline)
        tt = [x / 1e9 for x in col.cast(pa.int64()).to_pylist()] if pa.types.is_duration(col.type) else col.to_pylist()
        for ti, b, f in zip(tt, rb.column("Image:buffer").to_pylist(), rb.column("Image:format").to_pylist()):
            t.append(ti)
            imgs.append(np.array(b[0], dtype=np.uint8).reshape(f[0]["height"], f[0]["width"], 4))
    order = sorted(range(len(t)), key=lambda i: t[i])
    return [t[i] for i in order], [imgs[i] for i in order]


def entities(path):
    return {line.split()[0] for line in RrdReader(str(path)).store().summary().splitlines()}


def synthetic_row(t):
    v_c = 27.0 - 9.0 * t
    s = 0.05 + 0.02 * np.sin(40 * t)
    return {"t_s": t, "v_c_mps": v_c, "v_R_mps": (1 - s) * v_c, "slip": s, "brake_torque_Nm": 200.0 * int(t / 0.03),
            "Fx_N": -3000.0 * (1 + t), "Fy_N": 10.0 * t, "Fz_N": 3531.6, "Mz_Nm": -2.0 * t,
            "mu_eff": 3000.0 * (1 + t) / 3531.6}


# -- a vehicle run with a real tire ------------------------------------------------
@pytest.fixture(scope="module")
def vehicle_run(tmp_path_factory):
    """A short rig run logged with a fake MuJoCo data/element; returns what the test needs."""
    import mjtire
    from mjtire.rig import TireTestRig

    os.environ.pop("RERUN", None)
    d = tmp_path_factory.mktemp("vehicle")
    tire = mjtire.Tire()
    element = types.SimpleNamespace(tire=tire, body_id=1)
    data = types.SimpleNamespace(xpos=np.zeros((2, 3)), xquat=np.tile([1.0, 0.0, 0.0, 0.0], (2, 1)))
    rig = TireTestRig(tire, speed=20.0, normal_load=3500.0, slip=0.08)
    rows, poses, blocks = [], [], []
    path = d / "run.rrd"
    rec = RerunRecorder(path, kind="vehicle", snapshot_dt=0.02, magnification=10.0, checkpoint_s=0.01)

    def step(tr):
        t = tr.t
        ang = 30.0 * t
        data.xpos[1] = [20.0 * t, 0.0, 0.3]
        data.xquat[1] = [np.cos(ang / 2), 0.0, np.sin(ang / 2), 0.0]
        row = synthetic_row(t)
        row["Fx_N"], row["Mz_Nm"] = tr.force.fx_N, tr.force.mz_Nm
        rows.append(row)
        poses.append((data.xpos[1].copy(), data.xquat[1].copy()))
        rec.log_step(t, row, data, element)
        blocks.append(tr.column_state(*rec._column))

    with rec:
        rig.run(0.05, dt_out=1e-3, callback=step)
        t_snap = tire.t + 0.5
        x0, u = tire.block_positions(), tire.body_displacement()
        snap = tire.tread_snapshot()
        rec.log_snapshot(t_snap, tire)
    write_csv_atomic(d / "timeseries.csv", list(TIMESERIES_COLUMNS), [[r[c] for c in TIMESERIES_COLUMNS] for r in rows])
    return types.SimpleNamespace(path=path, dir=d, rows=rows, poses=poses, blocks=blocks, t_snap=t_snap, x0=x0, u=u,
                                 snap=snap, column=rec._column)


def test_vehicle_timeseries_equal_the_csv(vehicle_run):
    with open(vehicle_run.dir / "timeseries.csv") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 50
    for col in TIMESERIES_COLUMNS[1:]:
        t, v = read_column(vehicle_run.path, f"/timeseries/{col}", "Scalars:scalars", "sim_time")
        assert len(v) == len(table), col
        np.testing.assert_allclose(t, [float(r["t_s"]) for r in table], atol=1e-9)
        np.testing.assert_allclose([x[0] for x in v], [float(r[col]) for r in table], rtol=1e-8, atol=1e-12,
                                   err_msg=col)


def test_vehicle_entities_and_timelines(vehicle_run):
    names = entities(vehicle_run.path)
    for e in ("/world/wheel", "/world/wheel/spin", "/world/wheel/spin/shape", "/world/wheel/spin/rim",
              "/lattice/u_x/image", "/footprint/pressure/image", "/footprint/shear/image", "/footprint/sliding/image",
              "/tread_block/stress_x_Pa", "/tread_block/stress_y_Pa", "/tread_block/x_m"):
        assert e in names, e
    assert "/lattice/u_y/image" not in names  # braking straight: no lateral displacement to draw
    for line in RrdReader(str(vehicle_run.path)).store().summary().splitlines():
        if "static=False" in line:
            assert "'sim_time'" in line and "log_time" not in line, line
    (entry,) = RrdReader(str(vehicle_run.path)).recordings()
    assert entry.application_id == "mjtire"
    assert len(RrdReader(str(vehicle_run.path)).blueprints()) == 1


def test_wheel_pose_from_mujoco_data(vehicle_run):
    # The centre on world/wheel (the 3D view follows it), the rotation on world/wheel/spin.
    t, tr = read_column(vehicle_run.path, "/world/wheel", "Transform3D:translation", "sim_time")
    _, q = read_column(vehicle_run.path, "/world/wheel/spin", "Transform3D:quaternion", "sim_time")
    assert len(tr) == len(vehicle_run.poses)
    np.testing.assert_allclose(np.array(tr).reshape(-1, 3), [p for p, _ in vehicle_run.poses], rtol=1e-6)
    # MuJoCo's wxyz becomes rerun's xyzw.
    np.testing.assert_allclose(np.array(q).reshape(-1, 4), [np.r_[w[1:], w[0]] for _, w in vehicle_run.poses],
                               rtol=1e-6, atol=1e-7)


def test_lattice_snapshots(vehicle_run):
    t, imgs = read_images(vehicle_run.path, "/lattice/u_x/image", "sim_time")
    # Every 20 ms from the first step (1, 21, 41 ms) plus the explicit one.
    assert [round(x, 4) for x in t] == [0.001, 0.021, 0.041, round(vehicle_run.t_snap, 4)]
    x0, u = vehicle_run.x0, vehicle_run.u
    pics = lattice_pictures(x0[0], x0[1], u[0], u[1])
    np.testing.assert_array_equal(imgs[-1], pics[0].rgba)
    # Unrolled around the circumference (one pixel column per body block).  Braked, the belt
    # (tread rows, the middle of the image) is pulled back further (u_x more negative) than the
    # sidewalls tied to the rim (top and bottom rows): darker on the viridis scale (min..max).
    assert imgs[-1].shape[1] == u.shape[1]  # (2, nx, ny): nx columns
    bright = imgs[-1][..., :3].astype(float).sum(axis=-1)
    h = bright.shape[0]
    assert bright[h // 2 - 1:h // 2 + 1].mean() < min(bright[0].mean(), bright[-1].mean()) - 150
    assert pics[0].lo < pics[0].hi < 0  # mm: the whole belt is pulled back
    _, labels = read_column(vehicle_run.path, "/lattice/u_x_labels", "Points2D:positions", "sim_time")
    assert len(labels[-1]) == 2  # the colour bar's two end labels


def test_footprint_images(vehicle_run):
    s = vehicle_run.snap
    assert len(s["x_m"]) > 10
    _, shear = read_images(vehicle_run.path, "/footprint/shear/image", "sim_time")
    _, press = read_images(vehicle_run.path, "/footprint/pressure/image", "sim_time")
    img, p = shear[-1], press[-1]
    assert img.shape[0] == len(np.unique(s["row"]))  # one pixel row per tread row
    # Opaque exactly where a tread column is in contact, transparent elsewhere.
    assert int((img[..., 3] == 255).sum()) == len(s["x_m"]) == int((p[..., 3] == 255).sum())
    # One colour scale for p and |sigma| (kPa), fixed over the run; |sigma| < p while it grips.
    _, pmax = read_column(vehicle_run.path, "/footprint/pressure_Pa", "Scalars:scalars", "sim_time")
    _, smax = read_column(vehicle_run.path, "/footprint/stress_Pa", "Scalars:scalars", "sim_time")
    assert pmax[-1][0] == pytest.approx(float(np.max(s["pressure_Pa"])))
    mag = np.hypot(s["stress_x_Pa"], s["stress_y_Pa"])
    assert smax[-1][0] == pytest.approx(float(mag.max()))
    assert len({tuple(c) for c in img[img[..., 3] == 255][:, :3].tolist()}) > 3  # a stress field, not one colour


def test_stress_colors_are_viridis():
    rgb = stress_colors(np.array([0.0, 1.0, 2.0]), 2.0)
    assert rgb[0].tolist() == [68, 1, 84] and rgb[-1].tolist() == [253, 231, 37]


def test_tread_block_against_time(vehicle_run):
    t, sx = read_column(vehicle_run.path, "/tread_block/stress_x_Pa", "Scalars:scalars", "sim_time")
    _, x = read_column(vehicle_run.path, "/tread_block/x_m", "Scalars:scalars", "sim_time")
    assert len(sx) == len(vehicle_run.blocks) == 50
    np.testing.assert_allclose([v[0] for v in sx], [b["stress_x_Pa"] for b in vehicle_run.blocks], rtol=1e-12)
    np.testing.assert_allclose([v[0] for v in x], [b["x_m"] for b in vehicle_run.blocks], rtol=1e-12)
    # It starts ahead of the footprint and moves backwards (x decreases while rolling).
    assert x[0][0] > 0 and x[-1][0] < x[0][0]
    text = read_static(vehicle_run.path, "/tread_block/about", "TextDocument:text")
    assert f"column {vehicle_run.column[1]}" in str(text)


# -- sweeps ------------------------------------------------------------------------
def sweep_rows():
    rows = []
    for s in np.linspace(0.0, 0.3, 7):
        mu = 1.1 * np.sin(1.9 * np.arctan(12 * s))
        rows.append({"slip": s, "slip_angle_deg": 0.0, "mu_x": mu, "mu_y": 0.0, "Fx_N": -mu * 3500,
                     "Fy_N": 0.0, "Mz_Nm": -3.0 * s, "Fz_N": 3500.0, "speed_mps": 27.0, "load_N": 3500.0})
    return rows


def test_sweep_curve(tmp_path):
    rows = sweep_rows()
    path = tmp_path / "sweep.rrd"
    with RerunRecorder(path, kind="sweep") as rec:
        rec.log_curve(rows[:3])
        rec.log_curve(rows)  # grown list: the curves are re-sent whole
    t, v = read_column(path, "/curves/mu_x", "Scalars:scalars", "point")
    assert sorted(set(t)) == list(range(7))
    last = {ti: vi[0] for ti, vi in zip(t, v)}
    np.testing.assert_allclose([last[i] for i in range(7)], [r["mu_x"] for r in rows])
    # On the slip time line: slip 0, 0.05, ..., 0.3 in permille (steps of 0.05 are not whole percent... they are).
    ts, _ = read_column(path, "/curves/mu_x", "Scalars:scalars", "slip_percent")
    assert sorted(set(ts)) == [0, 5, 10, 15, 20, 25, 30]
    names = entities(path)
    assert "/curves/Mz_Nm" in names and "/curves/Fx_N" in names
    assert "/curves/mu_y" not in names and "/curves/Fy_N" not in names  # zero under pure braking
    (bp,) = RrdReader(str(path)).blueprints()


def test_slip_timeline_units():
    from mjtire.recording import slip_timeline

    assert slip_timeline("slip", [0.0, 0.01, 0.3]) == ("slip_percent", 100.0)
    assert slip_timeline("slip", [0.0, 0.005]) == ("slip_permille", 1e3)
    assert slip_timeline("alpha", [0.0, 2.0, -4.0]) == ("slip_angle_deg", 1.0)
    assert slip_timeline("alpha", [0.5, 1.0]) == ("slip_angle_0.1deg", 10.0)


def test_sweep_snapshot_from_npz(tmp_path, vehicle_run):
    x0, u, snap = vehicle_run.x0, vehicle_run.u, vehicle_run.snap
    npz = tmp_path / "snapshot_7.npz"
    np.savez(npz, x0=x0[0], y0=x0[1], ux=u[0], uy=u[1], **snap, t_s=np.float64(0.25))
    path = tmp_path / "sweep.rrd"
    with RerunRecorder(path, kind="sweep") as rec:
        rec.set_points({7: (0.08, 0.0)})
        rec.log_snapshot_file(npz)
    t, imgs = read_images(path, "/lattice/u_x/image", "point")
    assert t == [7]
    np.testing.assert_array_equal(imgs[0], lattice_pictures(x0[0], x0[1], u[0], u[1])[0].rgba)
    ts, _ = read_images(path, "/footprint/shear/image", "sim_time")
    assert ts == [0.25]
    tp, _ = read_images(path, "/footprint/shear/image", "slip_percent")
    assert tp == [8]


# -- processes -----------------------------------------------------------------------
CHILD = textwrap.dedent('''
    import os, signal, sys
    import numpy as np
    from mjtire.recording import RerunRecorder
    mode, path = sys.argv[1], sys.argv[2]
    def row(t, a):
        return {"t_s": t, "v_c_mps": a + t, "slip": 0.1 * a}
    if mode == "kill":
        rec = RerunRecorder(path, checkpoint_s=0.1, chunk_rows=10**6)
        for i in range(36):            # checkpoints at t = 0.1, 0.2, 0.3
            rec.log_step(0.01 * i, row(0.01 * i, 1.0))
        os.kill(os.getpid(), signal.SIGKILL)
    elif mode == "parallel":
        a = float(sys.argv[3])
        with RerunRecorder(path, checkpoint_s=0.05) as rec:
            for i in range(2000):
                rec.log_step(0.001 * i, row(0.001 * i, a))
        print(rec.recording_id)
    elif mode == "global":
        import rerun as rr
        assert rr.get_global_data_recording() is None
        with RerunRecorder(path) as rec:
            rec.log_step(0.0, row(0.0, 1.0))
        assert rr.get_global_data_recording() is None, "we created a global recording"
        assert rr.get_thread_local_data_recording() is None
        rr.init("user_app", recording_id="user-recording")
        rr.save(sys.argv[3])
        rr.log("user/before", rr.Scalars(1.0))
        with RerunRecorder(path) as rec:
            rec.log_step(0.0, row(0.0, 2.0))
            rec.log_curve([{"slip": 0.0, "mu_x": 0.0}, {"slip": 0.1, "mu_x": 1.0}])
        g = rr.get_global_data_recording()
        assert g is not None and g.get_recording_id() == "user-recording"
        rr.log("user/after", rr.Scalars(2.0))
        rr.disconnect()
        print("ok")
''')


@pytest.fixture()
def child(tmp_path):
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    return script


@pytest.mark.filterwarnings("ignore:RRD file has no footer")
def test_killed_run_keeps_what_was_checkpointed(tmp_path, child):
    path = tmp_path / "killed.rrd"
    p = subprocess.run([sys.executable, str(child), "kill", str(path)], env=_env(), capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == -signal.SIGKILL, p.stderr
    t, v = read_column(path, "/timeseries/v_c_mps", "Scalars:scalars", "sim_time")
    assert len(t) >= 31  # rows 0..30 went out at the t = 0.3 checkpoint
    np.testing.assert_allclose(t, 0.01 * np.arange(len(t)), atol=1e-9)
    np.testing.assert_allclose([x[0] for x in v], 1.0 + 0.01 * np.arange(len(t)))


def test_two_runs_in_parallel_write_separate_complete_files(tmp_path, child):
    paths = [tmp_path / "a.rrd", tmp_path / "b.rrd"]
    procs = [subprocess.Popen([sys.executable, str(child), "parallel", str(p), str(a)], env=_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for p, a in zip(paths, (1.0, 5.0))]
    outs = [p.communicate(timeout=60) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    ids = []
    for path, a, (out, _) in zip(paths, (1.0, 5.0), outs):
        (entry,) = RrdReader(str(path)).recordings()
        assert entry.recording_id == out.strip()
        ids.append(entry.recording_id)
        t, v = read_column(path, "/timeseries/v_c_mps", "Scalars:scalars", "sim_time")
        assert len(t) == 2000
        np.testing.assert_allclose([x[0] for x in v], a + 0.001 * np.arange(2000))
    assert ids[0] != ids[1]


def test_users_global_recording_untouched(tmp_path, child):
    ours, user = tmp_path / "ours.rrd", tmp_path / "user.rrd"
    p = subprocess.run([sys.executable, str(child), "global", str(ours), str(user)], env=_env(), capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr
    assert {e for e in entities(user) if not e.startswith("/__")} == {"/user/before", "/user/after"}
    (entry,) = RrdReader(str(user)).recordings()
    assert entry.recording_id == "user-recording"
    assert "/timeseries/v_c_mps" in entities(ours)


def test_package_imports_without_rerun():
    code = "import sys, mjtire, mjtire.recording as r; r.NullRecorder().log_step(0, {}); print('rerun' in sys.modules)"
    p = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True, timeout=60)
    assert p.stdout.strip() == "False", p.stderr


def test_null_recorder_and_factory(tmp_path):
    assert isinstance(NullRecorder(), Recorder)
    assert isinstance(make_recorder(None), NullRecorder)
    with make_recorder(tmp_path / "x.rrd", kind="sweep") as rec:
        assert isinstance(rec, Recorder) and isinstance(rec, RerunRecorder)
    assert (tmp_path / "x.rrd").stat().st_size > 0
    with pytest.raises(ValueError):
        RerunRecorder(tmp_path / "y.rrd", kind="nonsense")


def test_log_tire_helper(tmp_path):
    import mjtire

    tire = mjtire.Tire()
    with RerunRecorder(tmp_path / "loop.rrd", snapshot_dt=None) as rec:
        rec.log_tire(0.0, tire, brake_torque_Nm=50.0)
    _, v = read_column(tmp_path / "loop.rrd", "/timeseries/brake_torque_Nm", "Scalars:scalars", "sim_time")
    assert v == [[50.0]]
    assert "/tread_block/x_m" in entities(tmp_path / "loop.rrd")
