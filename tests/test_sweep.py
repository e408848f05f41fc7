"""mjtire.sweep: plan, chunks, journal/resume, outputs, hooks (coarse settling, no timings)."""
import csv
import json
import math
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from mjtire import sweep as S
from mjtire.scenario import ScenarioError

# Coarse settling: the tests check plumbing, not physics.
COARSE = "{ window_s = 0.01, min_time_s = 0.02, max_time_s = 0.04, tol = 0.05 }"


def scenario(tmp_path, sweep_extra="", output="", slip="[0.0, 0.05, 0.1]", angle="0.0", name="tiny"):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'kind = "sweep"\nname = "{name}"\n[footprint]\nshape = "rectangle"\npressure_Pa = 1.0e5\n'
                    f"[sweep]\nspeed_mps = 27.0\nload_N = 2000.0\nslip = {slip}\nslip_angle_deg = {angle}\n"
                    f"settle = {COARSE}\n{sweep_extra}\n" + (f"[output]\n{output}\n" if output else ""))
    return path


def read_curve(path):
    with open(path) as f:
        return list(csv.DictReader(f))


# -- scenario validation ------------------------------------------------------
def test_spec_defaults_and_settle_override(tmp_path):
    spec = S.load_sweep(scenario(tmp_path))
    assert spec.slips == (0.0, 0.05, 0.1) and spec.slip_angles_deg == (0.0,)
    assert spec.criterion.window_s == 0.01 and spec.criterion.max_time_s == 0.04
    assert not spec.snapshots and not spec.block_history and spec.stiffness
    spec = S.load_sweep(scenario(tmp_path), ["sweep.settle.tol=0.01", "footprint.shape=trapezoid"])
    assert spec.criterion.tol == 0.01 and spec.criterion.window_s == 0.01
    assert spec.params.footprint.shape == "trapezoid" and spec.scenario["footprint"]["shape"] == "trapezoid"


def test_default_slip_is_the_31_point_curve(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text('kind = "sweep"\n')
    spec = S.load_sweep(p)
    assert len(spec.slips) == 31 and spec.slips[0] == 0.0 and math.isclose(spec.slips[-1], 0.3)
    assert spec.speeds_mps == (27.0,) and spec.loads_N == (2000.0,)


@pytest.mark.parametrize("override, field", [
    ("sweep.bogus=1", "sweep.bogus"),
    ("bogus=1", "bogus"),
    ("sweep.load_N=abc", "sweep.load_N"),
    ("sweep.load_N=-5", "sweep.load_N"),
    ("sweep.speed_mps=[10, 0]", "sweep.speed_mps[1]"),
    ("sweep.slip=[0.1, 2.0]", "sweep.slip[1]"),
    ("sweep.slip={start = 0, stop = 0.3}", "sweep.slip.num"),
    ("sweep.settle.window_s=0", "sweep.settle.window_s"),
    ("sweep.settle.wait=1", "sweep.settle.wait"),
    ("sweep.scheduler=threads", "sweep.scheduler"),
    ("output.snapshots=1", "output.snapshots"),
    ("output.movie=true", "output.movie"),
    ("footprint.pressure_Pa=-1", "footprint.pressure_Pa"),
    ("footprint.pressure_Pa=abc", "footprint.pressure_Pa"),
    ("footprint.shape=hexagon", "footprint.shape"),
    ("tire.temperature_C=900", "tire.temperature_C"),
    ("kind=vehicle", "kind"),
])
def test_bad_values_name_the_field(tmp_path, override, field):
    with pytest.raises(ScenarioError) as exc:
        S.load_sweep(scenario(tmp_path), [override])
    assert exc.value.field == field, str(exc.value)


def test_hash_follows_physics_not_names(tmp_path):
    path = scenario(tmp_path)
    h = S.load_sweep(path).scenario_hash
    assert S.load_sweep(path, ["name=other", "description=x", "sweep.scheduler=processes"]).scenario_hash == h
    assert S.load_sweep(path, ["footprint.pressure_Pa=2e5"]).scenario_hash != h
    assert S.load_sweep(path, ["sweep.settle.tol=0.01"]).scenario_hash != h


# -- plan and chunks --------------------------------------------------------
def test_plan_chains_follow_the_longer_axis(tmp_path):
    spec = S.load_sweep(scenario(tmp_path, slip="[0.0, 0.03]", angle="{ start = 0, stop = 10, num = 5 }"))
    chains = S.plan_points(spec)
    assert [len(c) for c in chains] == [5, 5]
    assert [p.slip for p in chains[1]] == [0.03] * 5
    assert [p.slip_angle_deg for p in chains[0]] == [0.0, 2.5, 5.0, 7.5, 10.0]
    assert [p.index for c in chains for p in c] == list(range(10))
    spec = S.load_sweep(scenario(tmp_path), ["sweep.speed_mps=[10, 20]", "sweep.load_N=[1000, 2000]"])
    chains = S.plan_points(spec)
    assert len(chains) == 4 and all(len(c) == 3 for c in chains)
    assert sorted({(c[0].speed_mps, c[0].load_N, c[0].group) for c in chains}) == [
        (10.0, 1000.0, 0), (10.0, 2000.0, 1), (20.0, 1000.0, 2), (20.0, 2000.0, 3)]


def test_split_interleaves_the_points():
    chain = [S.PointSpec(i, 27.0, 2000.0, 0.01 * i, 0.0, 0, 0) for i in range(7)]
    chunks = S.split_chains([chain], 2)
    assert [[p.index for p in c] for c in chunks] == [[0, 2, 4, 6], [1, 3, 5]]
    assert len(S.split_chains([chain], 1)) == 1
    assert len(S.split_chains([chain[:1]], 4)) == 1
    # Enough chains for the workers: chains stay whole.
    assert [len(c) for c in S.split_chains([chain, chain], 2)] == [7, 7]
    runs = S._missing_runs(chain, {0, 3, 4})
    assert [[p.index for p in r] for r in runs] == [[1, 2], [5, 6]]


def test_journal_skips_torn_lines_and_other_scenarios(tmp_path):
    j = S.Journal(tmp_path / "points.jsonl", "abc")
    j.append({"kind": "point", "index": 0})
    with open(j.path, "a") as f:
        f.write(json.dumps({"hash": "zzz", "kind": "point", "index": 1}) + "\n")
        f.write('{"hash": "abc", "kind": "point", "ind')
    assert [r["index"] for r in j.read_new()] == [0]
    with open(j.path, "a") as f:
        f.write('ex": 2}\n')
    assert [r["index"] for r in j.read_new()] == [2]


# -- running ----------------------------------------------------------------
def test_tiny_sweep_outputs(tmp_path):
    out = tmp_path / "out"
    res = S.run_sweep(S.load_sweep(scenario(tmp_path, output="snapshots = true\nblock_history = true")), out, jobs=1,
                      progress=False)
    rows = read_curve(out / "curve.csv")
    assert list(rows[0]) == S.CURVE_COLUMNS and len(rows) == 3
    assert [float(r["slip"]) for r in rows] == [0.0, 0.05, 0.1]
    for r in rows:
        assert math.isclose(float(r["mu_x"]), -float(r["Fx_N"]) / float(r["Fz_N"]), rel_tol=1e-6)
        assert float(r["Fz_N"]) == 2000.0 and r["settled"] in ("0", "1")
    assert float(rows[1]["mu_x"]) > 0.2  # braking gives positive mu_x
    summary = json.loads((out / "summary.json").read_text())
    for key in S.SUMMARY_KEYS:
        assert key in summary
    assert summary["n_points"] == 3 and summary["Cx"] > 0
    assert math.isclose(summary["Cx_per_FN"], summary["Cx"] / 2000.0)
    assert summary["mu_y_max"] is None and summary["slip_angle_at_mu_y_max_deg"] is None
    assert summary["scenario"]["sweep"]["slip"] == [0.0, 0.05, 0.1]
    assert summary["tire_params"]["footprint"]["pressure_Pa"] == 1.0e5
    assert res.rows[1]["slip"] == 0.05
    for i in range(3):
        snap = np.load(out / f"snapshot_{i}.npz")
        nx, ny = snap["x0"].shape
        assert snap["ux"].shape == snap["uy"].shape == snap["y0"].shape == (nx, ny)
        assert len(snap["x_m"]) == len(snap["stress_x_Pa"]) == len(snap["pressure_Pa"]) > 0
    hist = read_curve(out / "block_history.csv")
    assert list(hist[0]) == S.BLOCK_HISTORY_COLUMNS
    x = np.array([float(h["x_m"]) for h in hist])
    contact = np.array([int(h["in_contact"]) for h in hist])
    assert contact[0] == 0 and contact.any() and contact[-1] == 0  # enters and leaves
    assert np.all(np.diff(x) < 0)  # the block moves from the leading to the trailing edge


def test_cornering_figures(tmp_path):
    out = tmp_path / "out"
    S.run_sweep(S.load_sweep(scenario(tmp_path, slip="0.0", angle="[0.0, 1.0, 2.0]")), out, jobs=1, progress=False)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mu_max"] is None and summary["Cx"] is None
    assert summary["mu_y_max"] > 0 and summary["slip_angle_at_mu_y_max_deg"] in (1.0, 2.0)
    rows = read_curve(out / "curve.csv")
    assert [float(r["slip_angle_deg"]) for r in rows] == [0.0, 1.0, 2.0]
    assert float(rows[2]["mu_y"]) > 0


def test_resume_computes_only_the_missing_points(tmp_path):
    path = scenario(tmp_path, slip="[0.0, 0.02, 0.04, 0.06]")
    out = tmp_path / "out"
    spec = S.load_sweep(path)
    first = S.run_sweep(spec, out, jobs=1, progress=False).summary
    assert first["n_computed"] == 4
    lines = (out / "points.jsonl").read_text().splitlines()
    kept = [ln for ln in lines if json.loads(ln).get("index") not in (2, 3)]
    # An interrupted run: points 2 and 3 missing, the last line torn by the kill.
    (out / "points.jsonl").write_text("\n".join(kept) + "\n" + lines[-1][:20])
    before = {r["index"]: r for r in map(json.loads, kept) if r["kind"] == "point"}
    again = S.run_sweep(spec, out, jobs=1, progress=False).summary
    assert again["n_computed"] == 2 and again["n_reused"] == 2 and again["n_points"] == 4
    rows = read_curve(out / "curve.csv")
    assert len(rows) == 4
    for i in (0, 1):
        assert math.isclose(float(rows[i]["mu_x"]), before[i]["mu_x"], rel_tol=1e-8, abs_tol=1e-12)
    # Nothing left to do, and C_x is reused too.
    assert S.run_sweep(spec, out, jobs=1, progress=False).summary["n_computed"] == 0
    # Another scenario in the same directory reuses nothing; --restart recomputes all.
    other = S.load_sweep(path, ["footprint.pressure_Pa=1.2e5"])
    assert S.run_sweep(other, out, jobs=1, progress=False).summary["n_computed"] == 4
    assert S.run_sweep(spec, out, jobs=1, restart=True, progress=False).summary["n_computed"] == 4


def test_two_jobs_match_one_job(tmp_path):
    # Every point starts from free rolling and ramps to its slip: the chunking changes no bit.
    path = scenario(tmp_path, slip="[0.0, 0.01, 0.02, 0.03]", sweep_extra="stiffness = false")
    spec = S.load_sweep(path)
    one = S.run_sweep(spec, tmp_path / "one", jobs=1, progress=False).rows
    two = S.run_sweep(spec, tmp_path / "two", jobs=2, progress=False).rows
    assert one == two


def test_dask_missing_is_a_clear_error(tmp_path, monkeypatch):
    # Whether or not dask is installed (the test extra installs it): a None
    # entry in sys.modules makes `import dask.distributed` raise ImportError.
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ScenarioError) as exc:
        S.run_sweep(S.load_sweep(scenario(tmp_path), ["sweep.scheduler=dask"]), tmp_path / "o", progress=False)
    assert exc.value.field == "sweep.scheduler" and "dask" in exc.value.problem


# -- hooks ------------------------------------------------------------------
class _Args:
    def __init__(self, scenario, out, **kw):
        self.scenario, self.out = str(scenario), str(out)
        self.overrides, self.rrd, self.jobs, self.restart = [], None, 1, False
        self.__dict__.update(kw)


def test_rerun_recorder_hook(tmp_path, monkeypatch):
    calls = []

    class FakeRecorder:
        def __init__(self, path, kind):
            calls.append(("init", path, kind))

        def log_curve(self, rows):
            calls.append(("curve", rows))

        def log_snapshot(self, t, tire, point=None):
            calls.append(("snapshot", t))

        def close(self):
            calls.append(("close",))

    monkeypatch.setitem(sys.modules, "mjtire.recording", types.SimpleNamespace(RerunRecorder=FakeRecorder))
    args = _Args(scenario(tmp_path, output="snapshots = true"), tmp_path / "out", rrd=str(tmp_path / "s.rrd"))
    assert S.sweep_main(args) == 0
    assert calls[0] == ("init", str(tmp_path / "s.rrd"), "sweep")
    assert [c[0] for c in calls[1:]] == ["snapshot"] * 3 + ["curve", "close"]
    rows = calls[-2][1]
    assert len(rows) == 3 and set(rows[0]) == set(S.CURVE_COLUMNS)


def test_rerun_recorder_snapshots_from_workers(tmp_path, monkeypatch):
    calls = []

    class FakeRecorder:
        def __init__(self, path, kind):
            pass

        def log_snapshot(self, t, tire, point=None):
            calls.append(("snapshot", point))

        def log_snapshot_file(self, path, point=None, t=None):
            calls.append(("file", Path(path).name, point))

        def log_curve(self, rows):
            calls.append(("curve", len(rows)))

        def close(self):
            calls.append(("close",))

    monkeypatch.setitem(sys.modules, "mjtire.recording", types.SimpleNamespace(RerunRecorder=FakeRecorder))
    args = _Args(scenario(tmp_path, output="snapshots = true", sweep_extra="stiffness = false"), tmp_path / "o",
                 rrd=str(tmp_path / "s.rrd"), jobs=2)
    assert S.sweep_main(args) == 0
    assert calls == [("file", f"snapshot_{i}.npz", i) for i in range(3)] + [("curve", 3), ("close",)]
    calls.clear()
    args.jobs, args.restart = 1, True
    assert S.sweep_main(args) == 0
    assert calls == [("snapshot", i) for i in range(3)] + [("curve", 3), ("close",)]


def test_progress_hook(tmp_path, monkeypatch):
    seen = []

    class Bar:
        def __init__(self, total, desc):
            seen.append(("init", total, desc))

        def update(self, n=1):
            seen.append(("update", n))

        def close(self):
            seen.append(("close",))

    monkeypatch.setitem(sys.modules, "mjtire.progress", types.SimpleNamespace(progress_bar=Bar))
    S.run_sweep(S.load_sweep(scenario(tmp_path)), tmp_path / "out", jobs=1)
    assert seen[0] == ("init", 3 + 2, "tiny")  # 3 points and the two points of C_x
    assert sum(n for k, *n in seen if k == "update" for n in n) == 5 and seen[-1] == ("close",)


def test_dask_scheduler_matches_processes(tmp_path):
    pytest.importorskip("dask.distributed")
    spec = S.load_sweep(scenario(tmp_path, sweep_extra="stiffness = false"))
    local = S.run_sweep(spec, tmp_path / "p", jobs=2, progress=False).rows
    dask_spec = S.load_sweep(scenario(tmp_path, sweep_extra='stiffness = false\nscheduler = "dask"'))
    res = S.run_sweep(dask_spec, tmp_path / "d", jobs=2, progress=False)
    assert [r["slip"] for r in res.rows] == [r["slip"] for r in local]
    assert [r["mu_x"] for r in res.rows] == [r["mu_x"] for r in local]  # same chunks, same numbers
    assert S.run_sweep(dask_spec, tmp_path / "d", jobs=2, progress=False).summary["n_computed"] == 0
