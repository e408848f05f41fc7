"""`mjtire tir` (sweeps -> MF 6.1 fit -> .tir) and `mjtire plot --tir`."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from mjtire.cli import main
from mjtire.magic_formula import MagicFormula, from_mjtire_camber
from mjtire.tir import read_tir
from mjtire.tir_export import load_tir_scenario

PUBLISHED = Path(__file__).parent / "data" / "published_mf61.tir"
ROOT = Path(__file__).resolve().parent.parent

SMALL = """kind = "tir"
name = "small"
[tire]
preset = "passenger"
fidelity = "fast"
[footprint]
pressure_Pa = 1.5e5
[tir]
loads_N = [3000.0, 5000.0]
slip = [-0.04, 0.0, 0.02, 0.08]
slip_angle_deg = [0.0, 1.0, 3.0, 8.0]
combined_slip = [0.03, 0.1]
combined_slip_angle_deg = [4.0]
camber_deg = [0.0, 4.0]
camber_slip_angle_deg = [-3.0, 0.0, 3.0]
settle = {max_time_s = 0.3}
"""


def test_shipped_tir_scenario_loads():
    spec = load_tir_scenario(ROOT / "fits" / "passenger_tir.toml")
    assert spec.loads_N == (2000.0, 4000.0, 6000.0, 8000.0) and spec.nominal_load_N == 4000.0
    assert set(spec.sweeps) == {"pure_x", "pure_y", "combined", "camber"}
    assert all(s.params == spec.params for s in spec.sweeps.values())
    assert spec.sweeps["pure_x"].slip_angles_deg == (0.0,) and spec.sweeps["pure_y"].slips == (0.0,)
    assert spec.sweeps["camber"].cambers_deg == (-4.0, 4.0) and spec.sweeps["camber"].slips == (0.0,)
    assert all(s.cambers_deg == (0.0,) for n, s in spec.sweeps.items() if n != "camber")


def test_shipped_tir_parses_and_matches_its_residuals():
    """fits/passenger.tir: an MF 6.1 file whose curves stay near the mjtire points it was fitted to."""
    tir = read_tir(ROOT / "fits" / "passenger.tir")
    assert tir.get("FITTYP") == 61 and tir.get("FNOMIN") == 4000.0
    for sec in ("MDI_HEADER", "UNITS", "MODEL", "DIMENSION", "OPERATING_CONDITIONS", "INERTIA", "VERTICAL",
                "LONGITUDINAL_COEFFICIENTS", "LATERAL_COEFFICIENTS", "ALIGNING_COEFFICIENTS", "SCALING_COEFFICIENTS"):
        assert sec in tir.sections
    report = json.loads((ROOT / "fits" / "passenger_fit.json").read_text())
    assert [e["load_N"] for e in report["residuals"]] == [2000.0, 4000.0, 6000.0, 8000.0]
    for e in report["residuals"]:
        assert e["Fx_rms_per_FN"] < 0.1 and e["Fy_rms_per_FN"] < 0.1
    mf = MagicFormula.from_tir(ROOT / "fits" / "passenger.tir")
    mux, muy = mf.peak_mu(4000.0)
    assert 0.8 < float(mux) < 1.3 and 0.8 < float(muy) < 1.3  # MODEL.md: a passenger compound peaks near 1.1
    assert float(mf.cornering_stiffness(4000.0)) == pytest.approx(report["headline"][1]["C_alpha_N_per_rad"])


@pytest.mark.slow
def test_tir_cli_fits_resumes_and_writes_its_files(tmp_path, capsys):
    (tmp_path / "s.toml").write_text(SMALL)
    out = tmp_path / "small.tir"
    assert main(["tir", str(tmp_path / "s.toml"), "--out", str(out), "--jobs", "1"]) in (0, 2)
    first = json.loads((tmp_path / "small_fit.json").read_text())
    assert (tmp_path / "small_fit.png").stat().st_size > 10000
    assert first["n_points"] == 2 * (4 + 4 + 2 + 3)
    # camber: MF gamma = -camber; mjtire's thrust at camber +4 deg (F_y > 0, to the lean) is the file's
    tir, mf = read_tir(out), MagicFormula.from_tir(out)
    assert tir.get("CAMMIN") == pytest.approx(-math.radians(4.0)) and tir.get("CAMMAX") == 0.0
    assert {(e["camber_deg"], e["load_N"]) for e in first["residuals_by_camber"]} == \
        {(c, L) for c in (0.0, 4.0) for L in (3000.0, 5000.0)}
    assert all(e["Fy_rms_per_FN"] < 0.1 for e in first["residuals_by_camber"])
    cam = [r for r in csv.DictReader(open(tmp_path / "small_sweeps" / "camber" / "curve.csv"))
           if float(r["slip_angle_deg"]) == 0.0]
    for r in cam:
        assert float(r["camber_deg"]) == 4.0 and float(r["Fy_N"]) > 0
        fy = float(mf.evaluate(float(r["load_N"]), 0.0, 0.0, from_mjtire_camber(math.radians(4.0))).fy_N)
        assert fy > 0 and abs(fy - float(r["Fy_N"])) < 0.05 * float(r["load_N"])
    assert all(h["K_gamma_N_per_rad"] < 0 for h in first["headline"])
    # the residuals reported are those of the written file against the sweep points
    rows = list(csv.DictReader(open(tmp_path / "small_sweeps" / "pure_x" / "curve.csv")))
    Fz = np.array([float(r["load_N"]) for r in rows])
    fx = np.array([float(r["Fx_N"]) for r in rows])
    model = mf.evaluate(Fz, -np.array([float(r["slip"]) for r in rows]), 0.0).fx_N
    for e in first["residuals"]:
        m = Fz == e["load_N"]
        assert np.max(np.abs(model[m] - fx[m]) / e["load_N"]) <= e["Fx_max_per_FN"] + 1e-9
    # braking (s > 0) brakes: the fitted MF gives F_x < 0 for kappa = -s < 0
    assert float(mf.evaluate(4000.0, -0.05, 0.0).fx_N) < 0
    text = out.read_text()
    # a rerun resumes every sweep from its journal and writes the same file
    assert main(["tir", str(tmp_path / "s.toml"), "--out", str(out), "--jobs", "1"]) in (0, 2)
    for name in ("pure_x", "pure_y", "combined", "camber"):
        assert json.loads((tmp_path / "small_sweeps" / name / "summary.json").read_text())["n_computed"] == 0
    assert out.read_text() == text


def test_bad_tir_scenarios_exit_2(tmp_path, capsys):
    cases = {"kind.toml": SMALL.replace('kind = "tir"', 'kind = "sweep"'),
             "key.toml": SMALL.replace("[tir]", "[tir]\nloads = [1.0]"),
             "slip.toml": SMALL.replace("slip = [-0.04,", "slip = [-4.0,"),
             "camber.toml": SMALL.replace("camber_deg = [0.0, 4.0]", "camber_deg = [0.0, 40.0]")}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        assert main(["tir", str(tmp_path / name), "--out", str(tmp_path / "x.tir")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: "), err
        if name == "camber.toml":
            assert "tir.camber_deg" in err[0], err
    assert not (tmp_path / "x.tir").exists()


def test_plot_draws_a_tir_over_sweep_curves(tmp_path, capsys):
    d = tmp_path / "sweep"
    d.mkdir()
    mf = MagicFormula.from_tir(PUBLISHED)
    lines = ["slip,slip_angle_deg,mu_x,mu_y,Fx_N,Fy_N,Mz_Nm,Fz_N,speed_mps,load_N,settled"]
    for s in (0.0, 0.02, 0.05, 0.1, 0.2):
        r = mf.evaluate(5000.0, -s, 0.0)
        lines.append(f"{s},0,{-r.fx_N / 5000},{-r.fy_N / 5000},{r.fx_N},{r.fy_N},{r.mz_Nm},5000,16.6,5000,1")
    (d / "curve.csv").write_text("\n".join(lines) + "\n")
    assert main(["plot", str(d), "--tir", str(PUBLISHED)]) == 0
    assert (d / "tir_published_mf61.png").stat().st_size > 10000
    (tmp_path / "bad.tir").write_text("[MODEL]\nFITTYP = 61\nnot a line\n")
    assert main(["plot", str(d), "--tir", str(tmp_path / "bad.tir")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.tir:3" in err[0]
