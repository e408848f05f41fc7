"""The README's promises: two quick-start lines, CI runs the test line, the snippet runs and prints the right force."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from mjtire import Tire
from mjtire.rig import SettleCriterion, steady_state

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_quick_start_is_two_lines_and_ci_runs_the_second():
    first = re.search(r"```bash\n(.*?)```", README, re.S).group(1)
    lines = [l for l in first.splitlines() if l.strip()]
    assert len(lines) == 2
    assert "mjtire run scenarios/abs_known_slip.toml" in lines[0] and "--rrd" in lines[0]
    assert lines[1] in (ROOT / ".ci" / "run").read_text()


@pytest.fixture(scope="module")
def snippet():
    """Run the README's Python snippet (plus lines printing the loads and the front left wheel); parse it."""
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    code += ("fl = tires['front_left_wheel']\n"
             "print('loads', sum(tires.reading(n).normal_load_N for n in tires.names), "
             "float(model.body_subtreemass[1]) * 9.81)\n"
             "print('fl', fl.last.force.fx_N, fl.last.force.fz_N, fl.last.slip.slip_ratio, fl.last.slip.v_c_mps, "
             "fl.tire.rolling_radius_m)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    m = re.search(r"TireForce\((.*?)\) (\S+)\nloads (\S+) (\S+)\nfl (\S+) (\S+) (\S+) (\S+) (\S+)", out.stdout)
    assert m, out.stdout
    printed = {k: float(v) for k, v in (kv.split("=") for kv in m.group(1).split(", "))}
    rear_slip, loads, weight, fx, fz, slip, v_c, radius = (float(x) for x in m.groups()[1:])
    return dict(printed=printed, rear_slip=rear_slip, loads=loads, weight=weight, fx=fx, fz=fz, slip=slip, v_c=v_c,
                radius=radius)


def test_snippet_brakes_a_car_carried_by_its_four_tires(snippet):
    """The sedan rests on its four tires while braking (pitch moves load, not the sum); each wheel's
    500 N m brake is carried by its road force at the rolling radius (I dOmega/dt ~ 1 %); nothing locks."""
    s = snippet
    assert s["loads"] == pytest.approx(s["weight"], rel=0.02)
    assert s["printed"]["fx_N"] == s["fx"] and 0.0 < s["slip"] < 0.05 and 0.0 < s["rear_slip"] < 0.1
    assert -s["fx"] * s["radius"] == pytest.approx(500.0, rel=0.03)
    assert 15.0 < s["v_c"] < 20.0


def test_snippet_force_is_the_rig_force_at_the_same_slip_and_load(snippet):
    """What the snippet prints is the tire's steady force on the rig at the same speed and load, at a slip
    within 0.001 of the printed one.  The curve is steep there (mu rises ~40 per unit slip), and in the
    decelerating car the tire lags the slip by its relaxation, so the comparison is made in slip."""
    s = snippet
    crit = SettleCriterion(max_time_s=0.6)
    lo, hi = (steady_state(Tire(), s["v_c"], s["slip"] + ds, 0.0, s["fz"], crit, fresh=True).fx_N for ds in (-1e-3, 1e-3))
    assert hi < s["fx"] < lo  # braking forces are negative, more so at more slip
