"""The `mjtire` command line: `sweep` outputs, overrides and one-line errors (exit 2)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mjtire.cli import main

ROOT = Path(__file__).resolve().parent.parent
COARSE = "sweep.settle={window_s = 0.01, min_time_s = 0.02, max_time_s = 0.04, tol = 0.05}"


def tiny(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text('kind = "sweep"\nname = "tiny"\n[footprint]\nshape = "rectangle"\n'
                    "[sweep]\nslip = [0.0, 0.04, 0.08]\n")
    return path


def cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "mjtire.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, env=env, timeout=300)


def test_sweep_subprocess_writes_the_contract(tmp_path):
    out = tmp_path / "out"
    r = cli("sweep", tiny(tmp_path), "--out", out, "--set", COARSE, "--set", "footprint.shape=trapezoid",
            "--jobs", "1")
    assert r.returncode == 0, r.stderr
    header = (out / "curve.csv").read_text().splitlines()[0].split(",")
    assert header == ["slip", "slip_angle_deg", "mu_x", "mu_y", "Fx_N", "Fy_N", "Mz_Nm", "Fz_N", "speed_mps",
                      "load_N", "settled"]
    assert len((out / "curve.csv").read_text().splitlines()) == 4
    summary = json.loads((out / "summary.json").read_text())
    for key in ("mu_max", "slip_at_mu_max", "Cx", "Cx_per_FN", "mu_y_max", "slip_angle_at_mu_y_max_deg",
                "max_body_displacement_m", "n_points", "wall_time_s", "scenario"):
        assert key in summary
    assert summary["scenario"]["footprint"]["shape"] == "trapezoid"
    assert summary["scenario"]["sweep"]["settle"]["max_time_s"] == 0.04
    assert summary["tire_params"]["footprint"]["shape"] == "trapezoid"
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("override, field", [
    ("sweep.bogus=1", "sweep.bogus"),
    ("footprint.colour=red", "footprint.colour"),
])
def test_bad_key_subprocess_one_line_exit_2(tmp_path, override, field):
    r = cli("sweep", tiny(tmp_path), "--out", tmp_path / "o", "--set", override)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and field in lines[0]


@pytest.mark.parametrize("override, field", [
    ("sweep.load_N=abc", "sweep.load_N"),
    ("sweep.speed_mps=fast", "sweep.speed_mps"),
    ("footprint.pressure_Pa=-1e5", "footprint.pressure_Pa"),
    ("footprint.pressure_Pa=high", "footprint.pressure_Pa"),
    ("footprint.shape=hexagon", "footprint.shape"),
    ("tire.preset=truck", "tire.preset"),
    ("sweep.slip.num=0", "sweep.slip"),
    ("friction.branches_csv=nope.csv", "friction.branches_csv"),
    ("tire.body_substeps=20", "tire.body_substeps"),  # too long a body step for the coupling
    ("tire.tread.n_slices=0", "tire.tread.n_slices"),
])
def test_bad_values_main_exit_2(tmp_path, capsys, override, field):
    rc = main(["sweep", str(tiny(tmp_path)), "--out", str(tmp_path / "o"), "--set", override])
    err = capsys.readouterr().err
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], err
    assert not (tmp_path / "o" / "curve.csv").exists()


def test_bad_value_subprocess(tmp_path):
    r = cli("sweep", tiny(tmp_path), "--out", tmp_path / "o", "--set", "footprint.pressure_Pa=-1")
    assert r.returncode == 2 and "Traceback" not in r.stderr and "footprint.pressure_Pa" in r.stderr


def test_missing_file_wrong_kind_and_bad_jobs(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    veh = tmp_path / "veh.toml"
    veh.write_text('kind = "vehicle"\n')
    assert main(["sweep", str(veh), "--out", str(tmp_path / "o")]) == 2
    assert "kind" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "sweep"\n[sweep\n')
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["sweep", str(tiny(tmp_path)), "--out", str(tmp_path / "o"), "--jobs", "0", "--set", COARSE]) == 2
    assert "--jobs" in capsys.readouterr().err


def test_main_resume_and_restart(tmp_path, capsys):
    args = ["sweep", str(tiny(tmp_path)), "--out", str(tmp_path / "o"), "--set", COARSE, "--jobs", "1"]
    assert main(args) == 0
    assert "3 points (3 computed)" in capsys.readouterr().out
    assert main(args) == 0
    assert "3 points (0 computed)" in capsys.readouterr().out
    assert main(args + ["--restart"]) == 0
    assert "3 points (3 computed)" in capsys.readouterr().out
