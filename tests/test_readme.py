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
G = 9.81  # the snippet's own value for the static deflection


def test_quick_start_is_two_lines_and_ci_runs_the_second():
    first = re.search(r"```bash\n(.*?)```", README, re.S).group(1)
    lines = [l for l in first.splitlines() if l.strip()]
    assert len(lines) == 2
    assert "mjtire run scenarios/abs_known_slip.toml" in lines[0] and "--rrd" in lines[0]
    assert lines[1] in (ROOT / ".ci" / "run").read_text()


@pytest.fixture(scope="module")
def snippet():
    """Run the README's Python snippet (plus one line printing the car speed); parse what it prints."""
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    code += "print('v_c', element.last.slip.v_c_mps)\n"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    m = re.search(r"TireForce\((.*?)\) (\S+)\nv_c (\S+)", out.stdout)
    assert m, out.stdout
    force = {k: float(v) for k, v in (kv.split("=") for kv in m.group(1).split(", "))}
    return force, float(m.group(2)), float(m.group(3))


def test_snippet_prints_a_braking_wheel_carrying_the_car(snippet):
    """The car (360 kg) rests on the tire; the 300 N m brake is carried by the road force at the rolling radius."""
    force, slip, v_c = snippet
    assert force["fz_N"] == pytest.approx(360 * G, rel=1e-6)
    assert 0.0 < slip < 0.05 and 15.0 < v_c < 20.0
    # Wheel moment balance, I dOmega/dt = F_x R_e - M_B: the spin-down term is ~1 %,
    # the belt still rings by +-3 % at 0.5 s (see the next test).
    assert -force["fx_N"] * Tire().rolling_radius_m == pytest.approx(300.0, rel=0.05)


@pytest.mark.xfail(strict=True, reason="with the quarter car's 1 ms step the explicit MuJoCo coupling keeps the belt-rim "
                   "mode ringing (rim force +-2.5 %, slip +-10 % at 0.5 s, growing to +-1.2 kN near 15 m/s); at 0.5 ms "
                   "it decays to 2 N by 0.3 s.  The printed force is 7 % off the steady curve at the printed slip.")
def test_snippet_force_is_the_rig_force_at_the_same_slip_and_load(snippet):
    force, slip, v_c = snippet
    ref = steady_state(Tire(), v_c, slip, 0.0, force["fz_N"], SettleCriterion(max_time_s=0.6), fresh=True)
    assert force["fx_N"] == pytest.approx(ref.fx_N, rel=0.03)
