"""`mjtire plot` from synthetic result directories."""

from __future__ import annotations

import argparse
import os
import struct
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from mjtire.cli import main  # noqa: E402
from mjtire.io import write_csv_atomic, write_json_atomic  # noqa: E402
from mjtire.plot import figure_pixels, plot_main  # noqa: E402

CURVE = ["slip", "slip_angle_deg", "mu_x", "mu_y", "Fx_N", "Fy_N", "Mz_Nm", "Fz_N", "speed_mps", "load_N"]
TS = ["t_s", "v_c_mps", "v_R_mps", "slip", "brake_torque_Nm", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm", "mu_eff"]


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", data[16:24])


def braking_sweep(d, name, peak=1.0):
    rows = []
    for s in np.linspace(0.0, 0.5, 11):
        mu = peak * np.sin(1.9 * np.arctan(12 * s))
        rows.append([s, 0.0, mu, 0.0, -mu * 3500, 0.0, -4 * s * np.exp(-5 * s), 3500.0, 27.0, 3500.0])
    write_csv_atomic(d / "curve.csv", CURVE, rows)
    write_json_atomic(d / "summary.json", {"name": name, "mu_max": peak, "scenario": {"name": name}})


def cornering_sweep(d):
    rows = []
    for th in np.linspace(0, 12, 13):
        mu = np.sin(1.5 * np.arctan(0.4 * th))
        rows.append([0.0, th, 0.0, mu, 0.0, -mu * 3500, 20 * np.sin(th / 4), 3500.0, 27.0, 3500.0])
    write_csv_atomic(d / "curve.csv", CURVE, rows)


def abs_run(d):
    t = np.arange(0.0, 1.3, 0.002)
    s = 0.05 + 0.03 * np.sin(30 * t)
    v = 27 - 13 * t
    tb = (200 * np.floor(t / 0.03)) % 1400
    write_csv_atomic(d / "timeseries.csv", TS, np.c_[t, v, (1 - s) * v, s, tb, -3000 + 0 * t, 0 * t, 3531.6 + 0 * t,
                                                     0 * t, np.sin(1.9 * np.arctan(12 * s))].tolist())
    write_json_atomic(d / "summary.json", {"scenario": "abs_known_slip", "stop_time_s": 1.3})


def snapshot(d):
    nx, ny = 100, 10
    x = (np.arange(nx) * 0.02 - 1.0)[:, None] * np.ones(ny)
    y = np.ones(nx)[:, None] * (np.arange(ny) * 0.035 - 0.1575)
    bump = np.exp(-(x / 0.1) ** 2)
    tx = np.linspace(-0.09, 0.09, 40)
    np.savez(d / "snapshot_2.npz", x0=x, y0=y, ux=-0.004 * bump, uy=0.001 * bump * y / 0.15,
             x_m=np.tile(tx, 3), y_m=np.repeat([-0.05, 0.0, 0.05], 40), stress_x_Pa=np.tile(3e5 * (tx + 0.09), 3) * 5,
             stress_y_Pa=np.zeros(120), t_s=np.float64(0.5), slip=np.float64(0.1))


def block_history(d):
    t = np.arange(0, 0.02, 1e-4)
    x = 0.1 - 20 * t
    inside = np.abs(x) < 0.09
    write_csv_atomic(d / "block_history.csv", ["t_s", "x_m", "stress_x_Pa", "stress_y_Pa", "slid_m", "in_contact"],
                     np.c_[t, x, np.where(inside, 2e5 * (0.09 - x), 0), 0 * t, 0 * t, inside.astype(int)].tolist())


@pytest.fixture()
def dirs(tmp_path):
    out = {}
    for name in ("brake_a", "brake_b", "corner", "abs", "snap"):
        out[name] = tmp_path / name
        out[name].mkdir()
    braking_sweep(out["brake_a"], "dry asphalt")
    braking_sweep(out["brake_b"], "wet", 0.6)
    cornering_sweep(out["corner"])
    abs_run(out["abs"])
    snapshot(out["snap"])
    block_history(out["snap"])
    braking_sweep(out["snap"], "snapshots")
    return out


def run_plot(dirs, out):
    return main(["plot", *map(str, dirs), "--out", str(out)])


def test_all_figures(dirs, tmp_path, capsys):
    out = tmp_path / "figs"
    umask = os.umask(0o022)
    os.umask(umask)
    assert run_plot([dirs["brake_a"], dirs["brake_b"], dirs["corner"], dirs["abs"], dirs["snap"]], out) == 0
    expected = {"mu_slip.png", "mu_theta.png", "mz.png", "abs_abs_known_slip.png", "mu_path_abs_known_slip.png",
                "lattice_snapshots_2.png", "block_snapshots.png"}
    names = {p.name for p in out.iterdir()}
    assert names == expected  # nothing else, in particular no temporary files left
    for name in expected:
        p = out / name
        assert p.stat().st_size > 10_000, name
        assert png_size(p) == figure_pixels(name), name
        assert p.stat().st_mode & 0o044 == 0o044 & ~umask, name  # readable like any new file, not 0600
    assert figure_pixels("abs_x.png") == (960, 1080) and figure_pixels("mu_slip.png") == (960, 720)
    printed = capsys.readouterr().out.split()
    assert sorted(printed) == sorted(str(out / n) for n in expected)


def test_default_out_is_first_dir(dirs):
    assert main(["plot", str(dirs["abs"])]) == 0
    assert (dirs["abs"] / "abs_abs_known_slip.png").is_file()
    # No steady curve given: the dynamic path is still drawn, alone.
    assert (dirs["abs"] / "mu_path_abs_known_slip.png").is_file()
    assert not (dirs["abs"] / "mu_slip.png").exists()


def test_overlay_differs_from_single(dirs, tmp_path):
    # The overlay really draws both sweeps: the image differs from the one with one sweep.
    a, b = tmp_path / "a", tmp_path / "b"
    assert run_plot([dirs["brake_a"]], a) == 0
    assert run_plot([dirs["brake_a"], dirs["brake_b"]], b) == 0
    assert (a / "mu_slip.png").read_bytes() != (b / "mu_slip.png").read_bytes()
    assert not (a / "mu_theta.png").exists()  # slip angle does not vary


def test_nothing_to_plot(tmp_path, capsys):
    d = tmp_path / "only_summary"
    d.mkdir()
    write_json_atomic(d / "summary.json", {"mu_max": 1.0})
    assert main(["plot", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nothing to plot" in err[0] and str(d) in err[0]
    assert list(d.iterdir()) == [d / "summary.json"]
    assert main(["plot", str(tmp_path / "missing")]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_header_only_csv_is_nothing(tmp_path, capsys):
    d = tmp_path / "empty_sweep"
    d.mkdir()
    write_csv_atomic(d / "curve.csv", CURVE, [])
    assert main(["plot", str(d)]) == 2


def test_without_matplotlib(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    args = argparse.Namespace(dirs=[str(tmp_path)], out=None)
    assert plot_main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "matplotlib" in err[0]


def test_car_run_figure(tmp_path):
    """A car run's timeseries (the maneuvers' columns) gives car_<label>.png and no ABS figure."""
    from mjtire.io import write_csv_atomic
    from mjtire.maneuvers import car_columns

    cols = car_columns()
    t = np.linspace(0.0, 2.0, 201)
    data = {c: np.zeros_like(t) for c in cols}
    data.update(t_s=t, x_m=20.0 * t, y_m=0.5 * t ** 2, v_mps=20.0 - 5.0 * t, ay_mps2=3.0 * np.sin(t),
                ax_mps2=-5.0 + 0 * t, yaw_rate_radps=0.1 * np.sin(t), steer_deg=2.0 * np.sin(t))
    for w in ("fl", "fr", "rl", "rr"):
        data[f"{w}_slip"], data[f"{w}_Fz_N"] = 0.05 + 0 * t, 3500.0 + 100.0 * np.sin(t)
    run = tmp_path / "car_demo"
    write_csv_atomic(run / "timeseries.csv", cols, np.column_stack([data[c] for c in cols]).tolist())
    out = tmp_path / "figs"
    assert run_plot([run], out) == 0
    assert {p.name for p in out.iterdir()} == {"car_car_demo.png"}
    assert png_size(out / "car_car_demo.png") == figure_pixels("car_car_demo.png")


def test_camber_turn_slip_load_and_parking_figures(tmp_path):
    """A camber sweep (three slip angles), a turn-slip sweep, a sweep over load and a parking run
    each give their figure; the camber and turn-slip sweeps stay off the mu-theta figure."""
    cols = CURVE + ["settled", "camber_deg", "turn_slip_per_m"]
    cam, turn, loads, park = (tmp_path / n for n in ("camber", "turn", "loads", "park"))
    for d in (cam, turn, loads, park):
        d.mkdir()
    rows = [[0.0, a, 0.0, -0.03 * g - 0.1 * a, 0.0, 90 * g + 300 * a, 20 * g, 3000.0, 27.0, 3000.0, 1, g, 0.0]
            for a in (-2.0, 0.0, 2.0) for g in np.linspace(-6, 6, 7)]
    write_csv_atomic(cam / "curve.csv", cols, rows)
    rows = [[0.0, 0.0, 0.0, -0.4 * k, 0.0, 1200 * k, 30 * k, 3000.0, 10.0, 3000.0, 1, 0.0, k]
            for k in np.linspace(-0.4, 0.4, 9)]
    write_csv_atomic(turn / "curve.csv", cols, rows)
    rows = [[s, 0.0, (1.3 - 0.02 * L / 1e3) * np.sin(1.9 * np.arctan(12 * s)), 0.0, 0.0, 0.0, 0.0, L, 27.0, L, 1, 0, 0]
            for L in (1e3, 3e3, 5e3, 7e3) for s in np.linspace(0, 0.15, 16)]
    write_csv_atomic(loads / "curve.csv", cols, rows)
    steer = np.linspace(0.02, 15, 200)
    write_csv_atomic(park / "parking.csv", ["t_s", "steer_deg", "Mz_Nm", "bore_Nm", "sliding_fraction"],
                     np.c_[steer / 20, steer, -300 * np.tanh(steer), 300 * np.tanh(steer), np.tanh(steer)].tolist())
    write_json_atomic(park / "summary.json", {"name": "parking", "rigid_bore_torque_Nm": 300.0})
    out = tmp_path / "figs"
    args = argparse.Namespace(dirs=[str(cam), str(turn), str(loads), str(park)], out=str(out))
    assert plot_main(args) == 0
    names = {p.name for p in out.glob("*.png")}
    assert {"camber.png", "turn_slip.png", "mu_max_load.png", "parking_parking.png"} <= names
    # The camber and turn-slip sweeps stay off mu_theta and mz; the load sweep's M_z is zero (pure braking).
    assert "mu_theta.png" not in names and "mz.png" not in names
    for n in ("camber.png", "parking_parking.png"):
        assert png_size(out / n) == figure_pixels(n)


def test_unsteered_car_says_so_instead_of_a_line_at_zero(tmp_path, capsys):
    from mjtire.maneuvers import car_columns

    cols = car_columns()
    t = np.linspace(0.0, 2.0, 201)
    data = {c: np.zeros_like(t) for c in cols}
    data.update(t_s=t, x_m=20.0 * t, v_mps=20.0 - 8.0 * t, ax_mps2=-8.0 + 0 * t)
    for w in ("fl", "fr", "rl", "rr"):
        data[f"{w}_slip"], data[f"{w}_Fz_N"] = 0.05 + 0 * t, 3500.0 + 0 * t
    run = tmp_path / "straight"
    write_csv_atomic(run / "timeseries.csv", cols, np.column_stack([data[c] for c in cols]).tolist())
    assert run_plot([run], tmp_path / "figs") == 0
    said = capsys.readouterr().out
    assert "skipped car_straight.png: steer against a_y (the steer is 0 throughout)" in said
    assert "skipped car_straight.png: yaw rate and a_y (zero to round-off)" in said
    assert (tmp_path / "figs" / "car_straight.png").is_file()


def test_mz_noise_is_not_plotted(tmp_path, capsys):
    """Pure braking: M_z is 1e-14 N m noise; no mz.png, and the plot says why."""
    d = tmp_path / "pure"
    d.mkdir()
    rng = np.random.default_rng(1)
    rows = [[s, 0.0, np.sin(1.9 * np.arctan(12 * s)), 0.0, -3500.0 * s, 0.0, 1e-14 * rng.standard_normal(), 3500.0,
             27.0, 3500.0] for s in np.linspace(0.0, 0.3, 7)]
    write_csv_atomic(d / "curve.csv", CURVE, rows)
    write_json_atomic(d / "summary.json", {"name": "pure", "tire_params": {"footprint": {"pressure_Pa": 1.0e5}}})
    out = tmp_path / "figs"
    assert run_plot([d], out) == 0
    assert (out / "mu_slip.png").is_file() and not (out / "mz.png").exists()
    assert "skipped mz.png: M_z is zero to round-off in pure" in capsys.readouterr().out
    # With a real M_z (a cornering sweep beside it) the figure is drawn.
    c = tmp_path / "corner"
    c.mkdir()
    cornering_sweep(c)
    assert run_plot([d, c], tmp_path / "figs2") == 0
    assert (tmp_path / "figs2" / "mz.png").is_file()


def test_legend_names_speed_load_and_pressure(tmp_path):
    from mjtire.plot import conditions, load_dir

    d = tmp_path / "s"
    d.mkdir()
    braking_sweep(d, "dry")
    assert conditions(load_dir(d)) == "27 m/s, 3.5 kN"
    write_json_atomic(d / "summary.json", {"name": "dry", "scenario": {"footprint": {"pressure_Pa": 2.5e5}}})
    assert conditions(load_dir(d)) == "27 m/s, 3.5 kN, 0.25 MPa"
