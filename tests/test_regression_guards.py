"""Regression guards: the default tire's headline figures, pinned to their current values.

These are NOT physics references (the other test files hold those): they are
the values the model gives today, kept in tests/regression_values.toml with
the date and the command that measured them, so that a change that moves one
is seen.  When a change is meant to move them, rerun the command, paste its
output into the TOML file and say why in the commit message.

    PYTHONPATH=. python tests/test_regression_guards.py     # prints the current table
"""

import dataclasses as dc
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mjtire import Tire, TireParams
from mjtire.rig import SettleCriterion, cornering_stiffness, slip_stiffness, steady_state

TABLE = Path(__file__).with_name("regression_values.toml")
QUICK = SettleCriterion(max_time_s=0.6)


def mu_slip_peak() -> tuple[float, float]:
    """(mu_max, s*): 27 m/s, 2000 N, 0.1 MPa rectangle, 80 C.  Steady points with
    continuation at s = 0.036..0.056 by 0.002; the vertex of the parabola
    through the highest point and its two neighbours."""
    t = Tire()
    slips = np.round(np.arange(0.036, 0.0561, 0.002), 4)
    mu = np.array([steady_state(t, 27.0, float(s), 0.0, 2000.0, QUICK).mu_x for s in slips])
    i = int(np.clip(np.argmax(mu), 1, len(mu) - 2))
    c = np.polyfit(slips[i - 1:i + 2], mu[i - 1:i + 2], 2)
    s_star = -c[1] / (2 * c[0])
    return float(np.polyval(c, s_star)), float(s_star)


def stiffnesses() -> tuple[float, float]:
    """(C_x / F_N, C_alpha in N/rad) at 27 m/s, 4 kN, 0.15 MPa (the targets of TireParams)."""
    p = TireParams()
    t = Tire(p.replace(footprint=dc.replace(p.footprint, pressure_Pa=1.5e5)))
    return (slip_stiffness(t, 27.0, 4000.0, criterion=QUICK) / 4000.0,
            cornering_stiffness(t, 27.0, 4000.0, criterion=QUICK))


def mz_at_2deg() -> float:
    """Mz (N m) at 2 deg slip angle, free rolling, 27 m/s, 2000 N, 0.1 MPa rectangle."""
    return steady_state(Tire(), 27.0, 0.0, math.radians(2.0), 2000.0, QUICK, fresh=True).mz_Nm


def measure() -> dict[str, float]:
    mu_max, s_star = mu_slip_peak()
    cx, ca = stiffnesses()
    return {"mu_max": mu_max, "slip_at_mu_max": s_star, "Cx_per_FN": cx, "C_alpha_N_per_rad": ca,
            "Mz_2deg_Nm": mz_at_2deg()}


def pinned() -> dict:
    return tomllib.loads(TABLE.read_text())


@pytest.fixture(scope="module")
def measured():
    return measure()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mu_max", "slip_at_mu_max", "Cx_per_FN", "C_alpha_N_per_rad", "Mz_2deg_Nm"])
def test_default_tire_figure_is_where_it_was_pinned(measured, name):
    """Regression guard (not a physics reference): see tests/regression_values.toml."""
    entry = pinned()["values"][name]
    assert measured[name] == pytest.approx(entry["value"], rel=entry["rel"]), (
        f"{name} moved from {entry['value']} to {measured[name]:.6g}: if that is intended, rerun "
        f"`{pinned()['command']}`, update {TABLE.name} and say why in the commit")


def test_the_table_says_where_it_came_from():
    table = pinned()
    assert table["date"] and table["command"] and set(table["values"]) == {
        "mu_max", "slip_at_mu_max", "Cx_per_FN", "C_alpha_N_per_rad", "Mz_2deg_Nm"}
    assert all(0 < e["rel"] <= 0.05 for e in table["values"].values())


if __name__ == "__main__":
    values = measure()
    old = pinned()["values"]
    print("[values]")
    for k, v in values.items():
        print(f'{k} = {{ value = {v:.5g}, rel = {old.get(k, {}).get("rel", 0.02)} }}')
