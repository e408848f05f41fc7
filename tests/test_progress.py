"""Progress bars: quiet off a terminal, drawing on one."""

from __future__ import annotations

import io
import subprocess
import sys

import pytest

from mjtire.progress import ProgressBar, progress_bar, progress_enabled


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(autouse=True)
def _no_env(monkeypatch):
    monkeypatch.delenv("MJTIRE_PROGRESS", raising=False)


def test_quiet_when_not_a_terminal():
    s = io.StringIO()
    with progress_bar(10, "sweep", stream=s) as bar:
        assert not bar.enabled
        for _ in range(10):
            bar.update()
    assert s.getvalue() == ""
    assert bar.n == 10


def test_draws_on_a_terminal():
    s = FakeTTY()
    with progress_bar(4, "sweep", stream=s) as bar:
        assert bar.enabled
        bar.update(2)
        bar.update(2)
    out = s.getvalue()
    assert "sweep" in out and "4/4" in out and "100%" in out


def test_fraction_mode_and_never_backwards():
    s = FakeTTY()
    with progress_bar(None, "ABS run", stream=s) as bar:
        bar.set(0.5)
        bar.set(0.25)
        assert bar.n == pytest.approx(0.5)
        bar.set(2.0)
        assert bar.n == pytest.approx(1.0)
    assert "100%" in s.getvalue()
    with progress_bar(200, stream=io.StringIO()) as b:
        b.set(0.5)
        assert b.n == pytest.approx(100)


def test_environment_override(monkeypatch):
    monkeypatch.setenv("MJTIRE_PROGRESS", "0")
    assert not progress_enabled(FakeTTY())
    monkeypatch.setenv("MJTIRE_PROGRESS", "1")
    assert progress_enabled(io.StringIO())
    assert not ProgressBar(3, enabled=False, stream=FakeTTY()).enabled


def test_subprocess_with_piped_stderr_is_silent():
    code = ("from mjtire.progress import progress_bar\n"
            "with progress_bar(50, 'x') as b:\n    [b.update() for _ in range(50)]\n")
    env = {k: v for k, v in __import__("os").environ.items() if k != "MJTIRE_PROGRESS"}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert p.returncode == 0 and p.stderr == "" and p.stdout == ""
