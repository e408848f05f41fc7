"""Killed and interrupted work: workers die with their parent, resumed sweeps give the same bits,
runs keep their timeseries and recording, Dask (a LocalCluster, and a scheduler and workers in
their own processes) gives the process pool's curve bit for bit, and MuJoCo's warnings become
one-line errors without a MUJOCO_LOG.TXT."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjtire import sweep as S
from mjtire.mj_warnings import MujocoWarning, collected

ROOT = Path(__file__).resolve().parent.parent
# Every point runs to max_time_s (tol is never met): a fixed, short amount of work per point,
# long enough (about 0.15 s wall) that a sweep killed after two journaled points (polled every
# 0.1 s) still has points to run: at 0.12 s a point took 20 ms, and a sweep once ended first.
FIXED = "{ window_s = 0.02, min_time_s = 0.04, max_time_s = 1.0, tol = 1e-9 }"
# Long enough that the sweep cannot finish between its first point and the kill: at 0.8 s a point
# took 0.2 s wall, and a loaded machine once let the rest of the sweep end first (exit 0, not 130).
SLOW = "{ window_s = 0.05, min_time_s = 0.1, max_time_s = 5.0, tol = 1e-9 }"


def scenario(tmp_path, settle=FIXED, slips="[0.0, 0.03, 0.06, 0.1, 0.15, 0.25]") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f'kind = "sweep"\nname = "rel"\n[footprint]\nshape = "rectangle"\n'
                    f"[sweep]\nslip = {slips}\nstiffness = false\nsettle = {settle}\n"
                    f"ramp = {{ slip_per_s = 5.0 }}\n")
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """(scenario path, curve.csv bytes) of a clean run on the process pool (2 jobs)."""
    d = tmp_path_factory.mktemp("reference")
    path = scenario(d)
    S.run_sweep(S.load_sweep(path), d / "pool", jobs=2, progress=False)
    return path, (d / "pool" / "curve.csv").read_bytes()


def env() -> dict:
    return dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
                MJTIRE_PROGRESS="0")


def cli(*args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mjtire.cli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env(), cwd=ROOT)


def descendants(pid: int) -> list[int]:
    """Live (not zombie) descendants of pid, from /proc."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if fields[0] != "Z":
                parent[int(d.name)] = int(fields[1])
    out, frontier = [], [pid]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        frontier += kids
    return out


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_for(cond, timeout_s: float, what: str):
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        v = cond()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def journal_points(out: Path) -> int:
    p = out / S.JOURNAL
    return sum(1 for ln in p.read_text().splitlines() if '"kind": "point"' in ln) if p.exists() else 0


# -- MuJoCo's warnings ----------------------------------------------------------

def test_mujoco_warning_is_one_line_with_cause_and_time(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/><geom size=".1"/></body>'
                                       '</worldbody></mujoco>')
    d = mujoco.MjData(m)
    before = mujoco.get_mju_user_warning()
    with collected() as warns:
        for _ in range(3):
            mujoco.mj_step(m, d)
            warns.check(d.time)
        d.qvel[0] = np.nan
        mujoco.mj_step(m, d)
        with pytest.raises(MujocoWarning) as exc:
            warns.check(d.time)
    assert mujoco.get_mju_user_warning() is before  # the process-wide hook is restored
    text = str(exc.value)
    assert "bad velocity" in text and "QVEL" in text and "t = 0.0" in text and "\n" not in text
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


# -- sweeps: the same bits, whatever the jobs and kills -------------------------------

@pytest.mark.slow
def test_sweep_bits_do_not_depend_on_jobs_or_kills(tmp_path, reference):
    path, clean = reference
    spec = S.load_sweep(path)
    for jobs in (1, 3):
        S.run_sweep(spec, tmp_path / f"jobs{jobs}", jobs=jobs, progress=False)
        assert (tmp_path / f"jobs{jobs}" / "curve.csv").read_bytes() == clean
    # Killed (SIGKILL to the parent) after some points, then resumed with another job count.
    out = tmp_path / "killed"
    proc = cli("sweep", path, "--out", out, "--jobs", "2")
    wait_for(lambda: journal_points(out) >= 2 or proc.poll() is not None, 120, "two journaled points")
    workers = descendants(proc.pid)
    proc.kill()
    proc.communicate(timeout=20)  # returns once no worker holds the pipes
    assert proc.returncode == -signal.SIGKILL
    n_before = journal_points(out)
    assert 2 <= n_before < 6, n_before
    wait_for(lambda: not any(alive(p) for p in workers), 5, "the workers to exit")
    res = S.run_sweep(spec, out, jobs=1, progress=False)
    assert res.summary["n_reused"] >= 2 and res.summary["n_computed"] >= 1
    assert (out / "curve.csv").read_bytes() == clean


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_sweep_workers_die_with_their_parent(tmp_path, sig):
    out = tmp_path / "out"
    proc = cli("sweep", scenario(tmp_path, SLOW), "--out", out, "--jobs", "2")
    wait_for(lambda: len(descendants(proc.pid)) >= 2, 120, "two workers")  # (spawned: and the resource tracker)
    wait_for(lambda: journal_points(out) >= 1, 120, "a first point")  # then the workers are mid-point
    workers = descendants(proc.pid)
    t0 = time.monotonic()
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=20)  # EOF on the pipes: no worker holds them open
    assert time.monotonic() - t0 < 10.0
    wait_for(lambda: not any(alive(p) for p in workers), 5, "the workers to exit")
    if sig == signal.SIGKILL:
        return
    assert proc.returncode == (143 if sig == signal.SIGTERM else 130), err
    assert "Traceback" not in err and err.strip().splitlines() == [err.strip().splitlines()[0]]
    assert f"interrupted ({signal.Signals(sig).name})" in err and "points.jsonl" in err
    lines = (out / S.JOURNAL).read_text().splitlines()
    assert 1 <= len(lines) < 6
    for line in lines:  # intact: every line whole
        json.loads(line)


# -- runs: the timeseries and the recording survive ----------------------------------

@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:RRD file has no footer")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killed_run_keeps_timeseries_and_recording(tmp_path, sig):
    out, rrd = tmp_path / "out", tmp_path / "run.rrd"
    proc = cli("run", ROOT / "scenarios" / "abs_known_slip.toml", "--out", out, "--rrd", rrd,
               "--set", "brake.mode=torque", "--set", "brake.torque_Nm=0", "--set", "stop.time_s=60",
               "--set", "stop.speed_mps=1")
    def rows_written():
        p = out / "timeseries.csv"
        return proc.poll() is not None or (p.exists() and len(p.read_text().splitlines()) > 10)

    wait_for(rows_written, 120, "a checkpoint with rows")
    time.sleep(0.5)
    assert proc.poll() is None
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=30)
    lines = (out / "timeseries.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[0] == "t_s" and "mu_eff" in header and len(lines) > 10
    rows = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    assert rows.shape[1] == len(header) and np.all(np.diff(rows[:, 0]) > 0)
    from rerun.chunk import RrdReader

    assert sum(1 for _ in RrdReader(str(rrd)).stream()) > 0  # readable, footer or not
    if sig == signal.SIGTERM:
        assert proc.returncode == 143 and "Traceback" not in err, err
        assert "interrupted (SIGTERM)" in err and "timeseries.csv" in err
        verify = subprocess.run(["rerun", "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
        assert verify.returncode == 0, verify.stderr  # closed with its footer


# -- Dask, for real ------------------------------------------------------------------

@pytest.mark.slow
def test_dask_local_cluster_matches_the_process_pool(tmp_path, monkeypatch, reference):
    distributed = pytest.importorskip("dask.distributed")
    monkeypatch.setenv("PYTHONPATH", env()["PYTHONPATH"])
    path, clean = reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        res = S.run_sweep(S.load_sweep(path), tmp_path / "dask", jobs=2, progress=False,
                          dask_address=cl.scheduler_address)
    assert res.summary["n_computed"] == 6
    assert (tmp_path / "dask" / "curve.csv").read_bytes() == clean


@pytest.mark.slow
def test_dask_scheduler_and_workers_as_processes_survive_a_killed_worker(tmp_path, reference):
    pytest.importorskip("dask.distributed")
    path, clean = reference
    sf = tmp_path / "scheduler.json"
    procs = [subprocess.Popen(["dask", "scheduler", "--scheduler-file", str(sf), "--port", "0", "--no-dashboard"],
                              env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        wait_for(lambda: sf.exists() and sf.stat().st_size > 0, 60, "the scheduler")
        for name in ("a", "b"):
            procs.append(subprocess.Popen(["dask", "worker", "--scheduler-file", str(sf), "--nthreads", "1",
                                           "--no-nanny", "--no-dashboard", "--name", name], env=env(),
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(sf.read_text())["address"]
        out = tmp_path / "dask"
        sweep = cli("sweep", path, "--out", out, "--dask", address, "--jobs", "6")
        wait_for(lambda: journal_points(out) >= 1 or sweep.poll() is not None, 180, "a first point")
        procs[1].kill()  # worker a, with points still queued or running on it
        _, err = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, err
        assert journal_points(out) >= 6
        assert (out / "curve.csv").read_bytes() == clean
    finally:
        for p in reversed(procs):
            p.kill()
            p.wait(timeout=30)


def test_run_that_goes_unstable_names_mujocos_cause(tmp_path, monkeypatch, capsys):
    # The car's speed turned NaN mid-run: MuJoCo warns (and resets its data); the run stops with
    # exit 3 naming the cause and the step's time, keeps its timeseries, and writes no MUJOCO_LOG.TXT.
    import math

    import mjtire.vehicle as V
    from mjtire.cli import main

    control = V.QuarterCar.control

    def control_then_nan(self, t):
        control(self, t)
        if t > 0.0105:
            self.data.qvel[self.x_dof] = math.nan

    monkeypatch.setattr(V.QuarterCar, "control", control_then_nan)
    monkeypatch.chdir(tmp_path)
    rc = main(["run", str(ROOT / "scenarios" / "abs_known_slip.toml"), "--out", str(tmp_path / "out"),
               "--set", "stop.time_s=0.05"])
    err = capsys.readouterr().err.strip()
    assert rc == 3 and err.splitlines() == [err]
    assert "bad velocity" in err and "t = 0.011" in err, err
    assert len((tmp_path / "out" / "timeseries.csv").read_text().splitlines()) > 5
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
