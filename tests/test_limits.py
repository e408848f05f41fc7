"""mjtire.limits: the table of ranges, its documentation, and its matching rules."""
from pathlib import Path

import pytest

from mjtire.limits import LIMITS, ScenarioError, check_scenario, limit_for, markdown_table

ROOT = Path(__file__).resolve().parent.parent


def test_docs_table_is_current():
    assert markdown_table() in (ROOT / "docs" / "input_ranges.md").read_text()


def test_every_limit_has_a_reason_and_an_ordered_range():
    for lim in LIMITS:
        assert lim.reason and lim.lo < lim.hi, lim


def test_tire_keys_apply_to_every_wheel_of_a_car():
    for path in ("tire.temperature_C", "tires.temperature_C", "tires.rl.temperature_C",
                 "tires.fl.footprint.pressure_Pa", "surfaces.wet_patch.D_m", "abs.fl.period_s"):
        assert limit_for(tuple(path.split("."))) is not None, path
    assert limit_for(("tires", "fl", "unknown_key")) is None


def test_a_key_gets_the_first_limit_whose_pattern_matches_it():
    """limit_for looks its key up among the exact patterns and scans only the wildcard
    ones: its answer must be the table's own first match for every key the patterns
    spell (each `*` filled with a wheel's name, or with any name a pattern has)."""
    patterns = [tuple(lim.key.split(".")) for lim in LIMITS]
    names = {n for p in patterns for n in p} - {"*"}
    paths = set(patterns) | {tuple("fl" if n == "*" else n for n in p) for p in patterns}
    for p in patterns:  # each wildcard filled with every name: where exact and wildcard patterns meet
        for i, n in enumerate(p):
            if n == "*":
                paths |= {p[:i] + (name,) + p[i + 1:] for name in names}
    for path in paths:
        first = next((lim for pat, lim in zip(patterns, LIMITS)
                      if len(pat) == len(path) and all(a in ("*", b) for a, b in zip(pat, path))), None)
        assert limit_for(path) is first, path


@pytest.mark.parametrize("data, field", [
    ({"sweep": {"slip": {"start": 0.0, "stop": 2.0, "num": 3}}}, "sweep.slip.stop"),
    ({"sweep": {"speed_mps": [10.0, 1e6]}}, "sweep.speed_mps[1]"),
    ({"tires": {"fr": {"footprint": {"pressure_Pa": 10.0}}}}, "tires.fr.footprint.pressure_Pa"),
    ({"steer": {"times_s": [0.0, float("nan")]}}, "steer.times_s[1]"),  # a key without a limit: finite still
    ({"tire": {"lattice": {"nx": 100.5}}}, "tire.lattice.nx"),
])
def test_errors_name_the_key_value_and_range(data, field):
    with pytest.raises(ScenarioError) as exc:
        check_scenario(data)
    assert exc.value.field == field


def test_in_range_values_pass():
    check_scenario({"sweep": {"speed_mps": 27.0, "load_N": [2000, 4000], "slip": {"start": 0, "stop": 0.3, "num": 31}},
                    "tire": {"temperature_C": 80, "lattice": {"nx": 100}}, "name": "ok"})
