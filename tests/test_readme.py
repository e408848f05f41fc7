"""The README's promises: two quick-start lines, CI runs the test line, the snippet runs."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_quick_start_is_two_lines_and_ci_runs_the_second():
    first = re.search(r"```bash\n(.*?)```", README, re.S).group(1)
    lines = [l for l in first.splitlines() if l.strip()]
    assert len(lines) == 2
    assert "mjtire run scenarios/abs_known_slip.toml" in lines[0] and "--rrd" in lines[0]
    assert lines[1] in (ROOT / ".ci" / "run").read_text()


def test_python_snippet_runs():
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "TireForce" in out.stdout
