"""The bad-input corpus (tests/bad_inputs.toml): every case exits 2 with one line naming its key.

Each case runs `mjtire.cli.main` in this process (the cases fail at validation,
before any simulation) and must: return 2, print exactly one stderr line
`error: ...` that names the case's key, print no traceback, and leave nothing
behind (no new file in the case's directory, no MUJOCO_LOG.TXT in the working
directory).

`python tests/test_bad_inputs.py [PYTHONPATH]` runs every case as a separate
`python -m mjtire.cli` process instead (a 40 s limit each) and counts the
outcomes: clean errors, tracebacks, wrong exit codes, silent results (exit 0),
unclean exit-2 errors and hangs; with PYTHONPATH another checkout's code.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CORPUS = tomllib.loads((Path(__file__).with_name("bad_inputs.toml")).read_text())["cases"]
SCEN = ROOT / "scenarios"
QUICK_SWEEP = "--set sweep.slip=[0.05] --set sweep.stiffness=false"
QUICK_RUN = "--set stop.time_s=0.05"
CURVE = "slip,slip_angle_deg,mu_x,mu_y,Fx_N,Fy_N,Mz_Nm,Fz_N,speed_mps,load_N,settled\n"


def make_fixtures(d: Path) -> dict[str, str]:
    """The files the corpus refers to ($NAME -> path), written into d."""
    (d / "dir").mkdir()
    (d / "file.txt").write_text("just some text\n")
    (d / "binary").write_bytes(bytes(range(256)) * 8)
    (d / "u16.toml").write_bytes((SCEN / "shape_rectangle.toml").read_text().encode("utf-16"))
    (d / "u16t.toml").write_bytes((SCEN / "theory_passenger.toml").read_text().encode("utf-16"))
    (d / "u16.csv").write_bytes("T_C,v_mps,mu_cold,mu_hot\n80,0.01,0.5,0.5\n80,1,0.6,0.5\n".encode("utf-16"))
    (d / "onerow.csv").write_text("T_C,v_mps,mu_cold,mu_hot\n80,0.01,0.5,0.5\n")
    (d / "onetemp.csv").write_text("# D_m = 0.008\nT_C,v_mps,mu_cold,mu_hot\n80,0.01,0.5,0.5\n80,1,0.6,0.5\n")
    (d / "empty").write_text("")
    (d / "hdrmap.csv").write_text("x_m,y_m,p_Pa\n")
    qc = d / "vspin"
    shutil.copytree(ROOT / "models" / "quarter_car", qc)
    xml = (qc / "quarter_car.xml").read_text()
    (qc / "quarter_car.xml").write_text(xml.replace('name="wheel_spin" type="hinge" axis="0 1 0"',
                                                    'name="wheel_spin" type="hinge" axis="0 0 1"'))
    (d / "res").mkdir()
    (d / "res" / "curve.csv").write_text(CURVE + "0,0,0,0,0,0,0,2000,27,2000,1\n0.05,0,0.9,0,-1800,0,0,2000,27,2000,1\n")
    (d / "binres").mkdir()
    (d / "binres" / "curve.csv").write_bytes(b"\xff\xfe\x00\x01" * 64)
    wet = d / "wet.toml"
    wet.write_text((SCEN / "abs_known_slip.toml").read_text().replace('"quarter_car/scene.xml"',
                                                                      '"quarter_car/scene_wet.xml"'))
    return {"$S": str(SCEN / "shape_rectangle.toml"), "$V": str(SCEN / "abs_known_slip.toml"),
            "$C": str(SCEN / "car_abs_100kmh.toml"), "$T": str(SCEN / "theory_passenger.toml"),
            "$W": str(wet), "$OUT": str(d / "out"), "$DIR": str(d / "dir"), "$FILE": str(d / "file.txt"),
            "$BINRES": str(d / "binres"), "$BIN": str(d / "binary"), "$U16CSV": str(d / "u16.csv"),
            "$U16T": str(d / "u16t.toml"), "$U16": str(d / "u16.toml"), "$ONEROW": str(d / "onerow.csv"),
            "$ONETEMP": str(d / "onetemp.csv"),
            "$EMPTY": str(d / "empty"), "$HDRMAP": str(d / "hdrmap.csv"), "$VSPIN": str(qc / "scene.xml"),
            "$RES": str(d / "res"), "$Q": QUICK_SWEEP, "$R": QUICK_RUN}


def expand(text: str, fx: dict[str, str]) -> str:
    for name in sorted(fx, key=len, reverse=True):  # $U16CSV before $U16
        text = text.replace(name, fx[name])
    return text


def argv_of(case: dict, fx: dict[str, str]) -> list[str]:
    return shlex.split(expand(case["args"], fx))


def tree(d: Path) -> set[str]:
    return {str(p.relative_to(d)) for p in d.rglob("*")}


def _id(case: dict) -> str:
    return case["args"].replace(" ", "_")[:90]


@pytest.mark.parametrize("case", CORPUS, ids=[_id(c) for c in CORPUS])
def test_bad_input_is_one_clean_line(case, tmp_path, capsys, monkeypatch):
    from mjtire.cli import main

    fx = make_fixtures(tmp_path)
    before = tree(tmp_path)
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("MJTIRE_PROGRESS", "0")
    rc = main(argv_of(case, fx))
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert expand(case["key"], fx) in lines[0], err
    assert not list(work.iterdir()), "left behind in the working directory"
    assert tree(tmp_path) - {"cwd"} == before, "left behind next to the inputs"


# -- counting the outcomes of the whole corpus in separate processes ---------

def classify(rc: int | None, err: str, key: str, left: bool) -> str:
    if rc is None:
        return "hang"
    if "Traceback" in err:
        return "traceback"
    if rc == 0:
        return "silent"
    if rc != 2:
        return "wrong exit"
    lines = err.strip().splitlines()
    if len(lines) == 1 and lines[0].startswith("error: ") and key in lines[0] and not left:
        return "clean"
    return "unclean"


def count(pythonpath: str, limit_s: float = 40.0) -> dict[str, list[str]]:
    import tempfile

    out: dict[str, list[str]] = {}
    env = dict(os.environ, PYTHONPATH=pythonpath, MJTIRE_PROGRESS="0")
    for case in CORPUS:
        with tempfile.TemporaryDirectory() as tmp:
            d = Path(tmp)
            fx = make_fixtures(d)
            before = tree(d)
            (d / "cwd").mkdir()
            # Its own session: on a timeout the whole group goes (workers that outlive
            # their parent would hold the pipes open and load the machine).
            proc = subprocess.Popen([sys.executable, "-m", "mjtire.cli", *argv_of(case, fx)], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, errors="replace", cwd=d / "cwd", env=env,
                                    start_new_session=True)
            try:
                _, err = proc.communicate(timeout=limit_s)
                rc = proc.returncode
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, 9)
                proc.communicate()
                rc, err = None, ""
            left = bool(list((d / "cwd").iterdir())) or (tree(d) - {"cwd"}) != before
            kind = classify(rc, err, expand(case["key"], fx), left)
        out.setdefault(kind, []).append(case["args"])
        print(f"{kind:10s} {case['args']}", flush=True)
    return out


if __name__ == "__main__":
    res = count(sys.argv[1] if len(sys.argv) > 1 else str(ROOT))
    print({k: len(v) for k, v in res.items()}, "of", len(CORPUS))
