"""Render each shipped kind of Rerun recording as a person sees it in the viewer.

    python tools/render_recordings.py                  # all, into docs/figures/rerun_<name>.png
    python tools/render_recordings.py --only abs car_abs --out /tmp/shots
    python tools/render_recordings.py --no-shoot       # build and check the recordings only

For each entry of RECORDINGS it runs the shipped scenario with ``--rrd``
(`python -m mjtire.cli`), checks the recording's blueprint against its
contents (`mjtire.recording_check.check_recording`: no empty view, no noise
plotted as a signal) and opens it with the screenshot tool
(``../shared/tools/rerun-shot/shoot.sh``, or $RERUN_SHOT: the Rerun web
viewer in headless Chromium) to save a PNG.  Not part of CI: it needs
Chromium and takes about a minute per recording on two cores.  A PNG is
made only when its recording passes the check.

The recordings are written to --work (default a temporary folder) and kept
there.  The screenshot waits RR_MIN_WAIT seconds at least (default here 90:
a loaded machine streams a 2 MiB recording into the viewer slowly, and a
shot taken earlier shows half the run).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SHOT = Path(os.environ.get("RERUN_SHOT", REPO.parent / "shared" / "tools" / "rerun-shot" / "shoot.sh"))

#: name -> (verb, scenario, extra arguments).  Vehicle runs have the heat on (the default), so
#: their shots show the tread-temperature views too.
RECORDINGS = {
    "abs": ("run", "abs_known_slip.toml", []),
    "sweep": ("sweep", "shape_rectangle.toml", ["--jobs", "1"]),
    "sweep_snapshots": ("sweep", "snapshots.toml", ["--jobs", "1"]),
    "car_abs": ("run", "car_abs_100kmh.toml", []),
    "car_step_steer": ("run", "car_step_steer.toml", []),
}


def build(name: str, work: Path) -> Path:
    verb, scenario, extra = RECORDINGS[name]
    rrd = work / f"{name}.rrd"
    cmd = [sys.executable, "-m", "mjtire.cli", verb, str(REPO / "scenarios" / scenario), "--out", str(work / name),
           "--rrd", str(rrd), *extra]
    if verb == "sweep":
        cmd.append("--restart")
    env = {k: v for k, v in os.environ.items() if k != "RERUN"}
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, cwd=REPO)
    print(f"{name}: {rrd.stat().st_size / 2**20:.2f} MiB in {time.perf_counter() - t0:.1f} s")
    return rrd


def shoot(rrd: Path, png: Path, max_wait_s: int, tries: int = 2) -> bool:
    """The screenshot (True when made); a second try when the browser times out (a loaded machine)."""
    env = dict(os.environ)
    env.setdefault("RR_MIN_WAIT", "90")
    png.parent.mkdir(parents=True, exist_ok=True)
    ok = False
    for _ in range(tries):
        ok = subprocess.run(["bash", str(SHOT), str(rrd), str(png), str(max_wait_s)], env=env).returncode == 0
        if ok:
            break
    console = png.parent / (png.name + ".console.txt")
    for c in (console, png.with_suffix(".console.txt")):
        if c.exists():
            c.unlink()  # the browser's log: thousands of lines, not a figure
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", choices=sorted(RECORDINGS), default=None)
    ap.add_argument("--out", default=str(REPO / "docs" / "figures"), help="where the PNGs go")
    ap.add_argument("--work", default=None, help="where the recordings go (default: a temporary folder)")
    ap.add_argument("--no-shoot", action="store_true", help="build and check only")
    ap.add_argument("--max-wait", type=int, default=150, help="seconds the screenshot tool waits at most")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(REPO))
    from mjtire.recording_check import check_recording

    work = Path(args.work or tempfile.mkdtemp(prefix="mjtire_rrd_"))
    work.mkdir(parents=True, exist_ok=True)
    failed = False
    for name in args.only or list(RECORDINGS):
        rrd = build(name, work)
        problems = check_recording(rrd)
        for p in problems:
            print(f"{name}: {p}")
        failed = failed or bool(problems)
        if not problems and not args.no_shoot and not shoot(rrd, Path(args.out) / f"rerun_{name}.png", args.max_wait):
            print(f"{name}: no screenshot (see the tool's output above)")
            failed = True
    print(f"recordings in {work}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
