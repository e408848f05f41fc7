"""`mjtire fit-body`: the eight body parameters fitted to stiffness and mode targets (Nelder-Mead)."""

import dataclasses as dc
import json
from pathlib import Path

import pytest

from mjtire.cli import main
from mjtire.fit_body import (
    BODY_FIELDS,
    MODE_TARGETS,
    body_of,
    fit_body,
    model_values,
    targets_from_dict,
    with_body,
)
from mjtire.params import TireParams, fast_tire
from mjtire.scenario import ScenarioError

HERE = Path(".")


def _targets_of(params, **extra):
    """Mode targets as the model gives them for `params`."""
    probe = targets_from_dict({"targets": {k: 1.0 for k in MODE_TARGETS}}, HERE)
    return {k: float(v) for k, v in model_values(params, probe).items()}


def test_recovers_mode_targets_of_a_known_body_within_1_percent():
    p = TireParams()
    known = {**body_of(p.lattice), "sidewall_elongation_N_per_m": 2.4e4, "sidewall_bending_N_per_m": 6.5e3,
             "sidewall_bending_damping_s": 8e-4, "sidewall_elongation_damping_s": 2.5e-4}
    goal = _targets_of(with_body(p, known))
    start = _targets_of(p)
    assert all(abs(start[k] / goal[k] - 1) > 0.05 for k in goal)  # the default tire is well off these targets
    fit = fit_body(targets_from_dict({"targets": goal, "fit": {"max_evaluations": 800}}, HERE), progress=False)
    assert fit.converged
    for k, e in fit.errors.items():
        assert abs(e) < 0.01, (k, e)
    assert set(fit.body) == set(BODY_FIELDS)


def test_started_at_the_answer_nothing_changes():
    p = TireParams()
    fit = fit_body(targets_from_dict({"targets": _targets_of(p)}, HERE), progress=False)
    assert fit.converged and fit.objective == 0.0
    assert fit.body == body_of(p.lattice)


def test_journal_resumes_an_interrupted_fit(tmp_path):
    p = TireParams()
    goal = _targets_of(with_body(p, {**body_of(p.lattice), "sidewall_bending_N_per_m": 6.0e3}))
    data = {"targets": goal, "fit": {"max_evaluations": 25}}
    journal = tmp_path / "j.jsonl"
    first = fit_body(targets_from_dict(data, HERE), journal_path=journal, progress=False)
    assert not first.converged and first.n_replayed == 0
    assert len(journal.read_text().splitlines()) == 25
    longer = fit_body(targets_from_dict({**data, "fit": {"max_evaluations": 400}}, HERE), journal_path=journal,
                      progress=False)
    assert longer.n_replayed == 25 and longer.converged and longer.objective < first.objective
    again = fit_body(targets_from_dict({**data, "fit": {"max_evaluations": 400}}, HERE), journal_path=journal,
                     progress=False)
    assert again.n_replayed == again.n_evaluations and again.body == longer.body


@pytest.mark.slow
def test_recovers_a_cornering_stiffness_target():
    """Rig runs: C_alpha at 4 kN (set by the belt's lateral bending) and the lateral mode (by the sidewalls)."""
    p = fast_tire()
    known = {**body_of(p.lattice), "tread_bending_N_per_m": 2.4e5, "sidewall_elongation_N_per_m": 2.5e4}
    probe = targets_from_dict({"targets": {"loads_N": [4000.0], "cornering_stiffness_N_per_rad": [1.0],
                                           "lateral_mode_Hz": 1.0}}, HERE)
    probe = dc.replace(probe, params=p)
    goal = model_values(with_body(p, known), probe)
    now = model_values(p, probe)
    assert goal["cornering_stiffness_N_per_rad"][0] < 0.9 * now["cornering_stiffness_N_per_rad"][0]
    assert goal["lateral_mode_Hz"] > 1.1 * now["lateral_mode_Hz"]
    t = targets_from_dict({"tire": {"fidelity": "fast"}, "targets": {
        "loads_N": [4000.0], "cornering_stiffness_N_per_rad": list(goal["cornering_stiffness_N_per_rad"]),
        "lateral_mode_Hz": goal["lateral_mode_Hz"]},
        "fit": {"parameters": ["tread_bending_N_per_m", "sidewall_elongation_N_per_m"], "max_evaluations": 60,
                "xatol": 1e-2, "fatol": 1e-5}}, HERE)
    fit = fit_body(t, progress=False)
    assert abs(fit.errors["cornering_stiffness_N_per_rad"][0]) < 0.01
    assert abs(fit.errors["lateral_mode_Hz"]) < 0.01
    assert fit.n_evaluations <= 60


def test_bad_targets_exit_2_with_one_line(tmp_path, capsys):
    bad = {
        "none.toml": "[targets]\nspeed_mps = 10.0\n",
        "noloads.toml": "[targets]\nslip_stiffness_N = [1e5]\n",
        "count.toml": "[targets]\nloads_N = [3000.0, 5000.0]\ncornering_stiffness_N_per_rad = [1e5]\n",
        "param.toml": "[targets]\nlateral_mode_Hz = 40.0\n[fit]\nparameters = ['radius_m']\n",
    }
    for name, text in bad.items():
        (tmp_path / name).write_text(text)
        assert main(["fit-body", str(tmp_path / name), "--out", str(tmp_path / "o.toml")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: targets") or err[0].startswith("error: fit.parameters")
    with pytest.raises(ScenarioError, match="targets.loads_N"):
        targets_from_dict({"targets": {"slip_stiffness_N": [1e5]}}, HERE)


def test_cli_writes_a_tire_table_that_a_scenario_accepts(tmp_path, capsys):
    from mjtire.scenario import tire_params

    p = TireParams()
    goal = _targets_of(with_body(p, {**body_of(p.lattice), "sidewall_elongation_N_per_m": 2.0e4}))
    lines = ["[tire]", 'preset = "passenger"', "[targets]"] + [f"{k} = {v!r}" for k, v in goal.items()]
    (tmp_path / "t.toml").write_text("\n".join(lines) + "\n[fit]\nmax_evaluations = 600\n")
    assert main(["fit-body", str(tmp_path / "t.toml"), "--out", str(tmp_path / "fit.toml")]) == 0
    import tomllib

    data = tomllib.loads((tmp_path / "fit.toml").read_text())
    params = tire_params(data, tmp_path)
    assert params.lattice == with_body(p, {k: data["tire"]["lattice"][k] for k in BODY_FIELDS}).lattice
    report = json.loads((tmp_path / "fit_fit.json").read_text())
    assert report["converged"] and all(abs(e) < 0.01 for e in report["relative_errors"].values())
    # rerun: everything replayed from the journal
    assert main(["fit-body", str(tmp_path / "t.toml"), "--out", str(tmp_path / "fit.toml")]) == 0
    assert json.loads((tmp_path / "fit_fit.json").read_text())["n_replayed"] == report["n_evaluations"]


def test_shipped_body_fit_is_a_tire_table_that_meets_its_mode_targets():
    import tomllib

    from mjtire.fit_body import load_targets
    from mjtire.scenario import tire_params

    root = Path(__file__).resolve().parent.parent / "fits"
    data = tomllib.loads((root / "suv_body_fit.toml").read_text())
    params = tire_params(data, root)
    targets = load_targets(root / "suv_body_targets.toml")
    assert params.lattice.radius_m == targets.params.lattice.radius_m  # the same 255/55 R20 tire
    modes = model_values(params, dc.replace(targets, values={k: targets.values[k] for k in MODE_TARGETS}))
    for k in MODE_TARGETS:
        assert modes[k] == pytest.approx(targets.values[k], rel=0.02), k
