"""The slip of a tire's braking peak, from a quick rig sweep (ABS `target_slip = "auto"`).

Algorithm (a) of MODEL.md section 8 assumes the optimum slip s* is known.
`optimum_slip(params, load_N, speed_mps)` finds it the way a test engineer
would: a mu-slip curve of this tire on the rig (`mjtire.rig.steady_state`
with continuation, slip 0 upwards in steps of `step`, at most `max_slip`),
at the wheel's static load and the run's initial speed, and its maximum.

The sweep stops once STOP_POINTS consecutive points lie more than
STOP_MARGIN below the largest mu so far: past its peak a tire's mu-slip
curve falls (velocity weakening), and the scatter of the unsettled points
there (the belt-rim oscillation) is about 3 % of mu, so a later point
cannot take the maximum.  The points it does run are those of the full
sweep (same continuation), so s* is the same as sweeping to max_slip; it
saves the slow, unsettled points past the peak (about half the sweep).

Results are kept twice, keyed by the tire parameters (with the contents of
any CSV file they name), the load to the nearest 50 N, the speed to the
nearest 0.5 m/s, step, max_slip, the settling criterion, mjtire's source
and the numba and numpy versions: in memory for the process (the four
wheels of a car share two sweeps), and on disk as one small JSON file per
key under `cache_dir()` (written atomically: several processes may fill it
at once), so that a second run of a scenario skips the sweeps.  A cache
hit returns exactly what the sweep returned.  `optimum_slips` runs several
distinct sweeps concurrently on threads (the tire kernels release the GIL).
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .params import TireParams
from .rig import SettleCriterion, steady_state

# A quick sweep: the default settling windows, but at most 0.5 s a point.
QUICK = SettleCriterion(max_time_s=0.5)
LOAD_QUANTUM_N = 50.0
SPEED_QUANTUM_MPS = 0.5
STOP_MARGIN = 0.05
STOP_POINTS = 3
CACHE_ENV = "MJTIRE_CACHE_DIR"
"""Environment variable: the cache directory; empty or "off" switches the disk cache off."""
_VERSION = 1  # of the cache files' layout and of the sweep's rules


def optimum_slip(params: TireParams, load_N: float, speed_mps: float, step: float = 0.005,
                 max_slip: float = 0.12) -> float:
    """s* (the slip of the largest mu_x) of this tire at the load and speed (see the module docstring)."""
    slips, mu = mu_slip_quick(params, load_N, speed_mps, step, max_slip)
    return float(slips[int(np.argmax(mu))])


def optimum_slips(requests, speed_mps: float, threads: int = 1, step: float = 0.005,
                  max_slip: float = 0.12) -> list[float]:
    """s* for each (params, load_N) of `requests` at one speed; the distinct sweeps
    run concurrently on up to `threads` threads (same answers as `optimum_slip`)."""
    requests = list(requests)
    keys = [_key(p, load, speed_mps, step, max_slip) for p, load in requests]
    todo = list(dict.fromkeys(keys))
    if threads > 1 and len(todo) > 1:
        with ThreadPoolExecutor(min(threads, len(todo)), thread_name_prefix="mjtire-sweep") as pool:
            list(pool.map(lambda k: _sweep_cached(*k), todo))
    out = []
    for k in keys:
        slips, mu = _sweep_cached(*k)
        out.append(float(slips[int(np.argmax(mu))]))
    return out


def mu_slip_quick(params: TireParams, load_N: float, speed_mps: float, step: float = 0.005,
                  max_slip: float = 0.12) -> tuple[np.ndarray, np.ndarray]:
    """(slips, mu_x) of the quick sweep, up to where it stopped (see the module docstring)."""
    slips, mu = _sweep_cached(*_key(params, load_N, speed_mps, step, max_slip))
    return np.array(slips), np.array(mu)


def _key(params: TireParams, load_N: float, speed_mps: float, step: float, max_slip: float):
    if not (load_N > 0 and speed_mps > 0 and 0 < step < max_slip < 1):
        raise ValueError(f"need load > 0, speed > 0 and 0 < step < max_slip < 1, got {load_N}, {speed_mps}, "
                         f"{step}, {max_slip}")
    load = max(round(load_N / LOAD_QUANTUM_N), 1) * LOAD_QUANTUM_N
    speed = max(round(speed_mps / SPEED_QUANTUM_MPS), 1) * SPEED_QUANTUM_MPS
    return params, float(load), float(speed), float(step), float(max_slip)


def cache_dir() -> Path | None:
    """Where the sweeps are kept on disk: $MJTIRE_CACHE_DIR, else $XDG_CACHE_HOME/mjtire
    or ~/.cache/mjtire, each + /slip_target; None when $MJTIRE_CACHE_DIR is empty or "off"."""
    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return None if env.strip() in ("", "off") else Path(env) / "slip_target"
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "mjtire" / "slip_target"


@functools.lru_cache(maxsize=32)
def _sweep_cached(params: TireParams, load_N: float, speed_mps: float, step: float, max_slip: float):
    """The sweep's (slips, mu) from the disk cache, or swept (and stored)."""
    folder = cache_dir()
    path = None
    if folder is not None:
        digest = hashlib.sha256(json.dumps(_identity(params, load_N, speed_mps, step, max_slip),
                                           sort_keys=True).encode()).hexdigest()
        path = folder / f"{digest[:32]}.json"
        hit = _read(path)
        if hit is not None:
            return hit
    slips, mu = _sweep(params, load_N, speed_mps, step, max_slip)
    if path is not None:
        from .io import write_json_atomic

        try:
            write_json_atomic(path, {"version": _VERSION, "load_N": load_N, "speed_mps": speed_mps,
                                     "slips": list(slips), "mu_x": list(mu)})
        except OSError:  # a read-only or full disk: the answer stands without its copy
            pass
    return slips, mu


def _read(path: Path):
    try:
        rec = json.loads(path.read_text())
        if rec.get("version") != _VERSION or len(rec["slips"]) != len(rec["mu_x"]) or not rec["slips"]:
            return None
        return tuple(float(s) for s in rec["slips"]), tuple(float(m) for m in rec["mu_x"])
    except (OSError, ValueError, KeyError, TypeError):
        return None  # missing, torn or foreign: sweep again


def _sweep(params: TireParams, load_N: float, speed_mps: float, step: float, max_slip: float):
    from .tire import Tire

    tire = Tire(params)
    slips, mu = [], []
    best, below = -np.inf, 0
    for s in np.round(np.arange(0.0, max_slip + 0.5 * step, step), 10):
        m = steady_state(tire, speed_mps, float(s), 0.0, load_N, QUICK).mu_x
        slips.append(float(s))
        mu.append(float(m))
        if m > best:
            best, below = m, 0
        else:
            below = below + 1 if m < (1.0 - STOP_MARGIN) * best else 0
        if below >= STOP_POINTS:
            break
    return tuple(slips), tuple(mu)


def _identity(params: TireParams, load_N, speed_mps, step, max_slip) -> dict:
    """Everything the sweep's answer depends on, as JSON-able values."""
    d = params.to_dict()
    files = {}
    for k, v in _walk(d):
        if k.endswith("_csv") and isinstance(v, str) and v:
            try:
                files[v] = hashlib.sha256(Path(v).read_bytes()).hexdigest()
            except OSError:
                files[v] = None
    import numba

    return {"version": _VERSION, "params": json.loads(json.dumps(d, sort_keys=True, default=repr)), "files": files,
            "load_N": load_N, "speed_mps": speed_mps, "step": step, "max_slip": max_slip,
            "criterion": repr(QUICK), "stop": [STOP_MARGIN, STOP_POINTS], "source": _source_digest(),
            "numba": numba.__version__, "numpy": np.__version__}


def _walk(d: dict, prefix: str = ""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _walk(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


# What a rig sweep runs: the tire and its parts, the rig, the friction theory and data behind
# the compounds (a change in any of them sweeps afresh; the car, MuJoCo glue and CLI do not count).
_SOURCES = ("_jit.py", "io.py", "params.py", "tire.py", "rig.py", "friction.py", "footprint.py", "slip_target.py", "lattice",
            "theory", "data")


@functools.lru_cache(maxsize=1)
def _source_digest() -> str:
    """A digest of the source files and data that a sweep's answer depends on (_SOURCES)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in _SOURCES:
        top = root / name
        for p in sorted(top.rglob("*")) if top.is_dir() else [top]:
            if p.is_file() and p.suffix in (".py", ".csv", ".toml", ".json", ".npz") and "__pycache__" not in p.parts:
                h.update(str(p.relative_to(root)).encode())
                h.update(p.read_bytes())
    return h.hexdigest()
