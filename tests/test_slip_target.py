"""mjtire.slip_target: the quick sweep's early stop and its caches (ABS target_slip = "auto")."""

import numpy as np
import pytest

import mjtire.slip_target as ST
from mjtire.params import fast_tire

STEP, MAX_SLIP, LOAD, SPEED = 0.01, 0.08, 3000.0, 20.0


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """An empty disk cache in tmp_path and an empty memory."""
    monkeypatch.setenv(ST.CACHE_ENV, str(tmp_path))
    ST._sweep_cached.cache_clear()
    yield tmp_path / "slip_target"
    ST._sweep_cached.cache_clear()


def test_the_early_stop_runs_a_prefix_of_the_full_sweep_and_finds_its_peak(fresh, monkeypatch):
    p = fast_tire()
    slips, mu = ST.mu_slip_quick(p, LOAD, SPEED, STEP, MAX_SLIP)
    stop = ST.STOP_POINTS
    monkeypatch.setattr(ST, "STOP_POINTS", 10**6)  # no early stop
    monkeypatch.setenv(ST.CACHE_ENV, "off")
    ST._sweep_cached.cache_clear()
    full_s, full_mu = ST.mu_slip_quick(p, LOAD, SPEED, STEP, MAX_SLIP)
    assert len(full_s) == int(round(MAX_SLIP / STEP)) + 1
    assert len(slips) < len(full_s)  # it stopped
    assert np.array_equal(full_s[:len(slips)], slips) and np.array_equal(full_mu[:len(mu)], mu)  # same points, same bits
    assert slips[np.argmax(mu)] == full_s[np.argmax(full_mu)]
    assert np.all(mu[-stop:] < (1 - ST.STOP_MARGIN) * np.max(mu))


def test_the_disk_cache_returns_the_sweep_and_survives_a_new_process_memory(fresh, monkeypatch):
    p = fast_tire()
    s1 = ST.optimum_slip(p, LOAD, SPEED, STEP, MAX_SLIP)
    files = list(fresh.glob("*.json"))
    assert len(files) == 1
    curve = ST.mu_slip_quick(p, LOAD, SPEED, STEP, MAX_SLIP)
    ST._sweep_cached.cache_clear()  # as in a new process

    def no_sweep(*a):
        raise AssertionError("swept although the disk holds the answer")

    monkeypatch.setattr(ST, "_sweep", no_sweep)
    assert ST.optimum_slip(p, LOAD + 10.0, SPEED, STEP, MAX_SLIP) == s1  # the same 50 N bin
    again = ST.mu_slip_quick(p, LOAD, SPEED, STEP, MAX_SLIP)
    assert all(np.array_equal(a, b) for a, b in zip(curve, again))
    with pytest.raises(AssertionError, match="swept although"):
        ST.optimum_slip(p, LOAD + 500.0, SPEED, STEP, MAX_SLIP)  # another load: another key


def test_a_torn_cache_file_is_swept_again_and_off_writes_nothing(fresh, monkeypatch):
    p = fast_tire()
    s1 = ST.optimum_slip(p, LOAD, SPEED, STEP, MAX_SLIP)
    (f,) = fresh.glob("*.json")
    f.write_text('{"version": 1, "slips": [0.0, 0.0')
    ST._sweep_cached.cache_clear()
    assert ST.optimum_slip(p, LOAD, SPEED, STEP, MAX_SLIP) == s1
    assert f.read_text().endswith("}\n")  # rewritten whole
    monkeypatch.setenv(ST.CACHE_ENV, "off")
    assert ST.cache_dir() is None


def test_concurrent_sweeps_give_the_answers_of_one_by_one(fresh, monkeypatch):
    p = fast_tire()
    monkeypatch.setenv(ST.CACHE_ENV, "off")
    reqs = [(p, LOAD), (p, LOAD + 1000.0), (p, LOAD)]
    together = ST.optimum_slips(reqs, SPEED, threads=2, step=STEP, max_slip=MAX_SLIP)
    ST._sweep_cached.cache_clear()
    alone = [ST.optimum_slip(q, load, SPEED, STEP, MAX_SLIP) for q, load in reqs]
    assert together == alone and together[0] == together[2]
