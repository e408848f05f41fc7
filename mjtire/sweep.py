"""Steady-state sweeps: `mjtire sweep SCENARIO.toml --out DIR`.

    mjtire sweep SCENARIO.toml --out DIR [--set key=value ...] [--jobs N] [--restart] [--rrd FILE]

`--set a.b=v` overrides any key by its dotted path (the value read as TOML,
else as a string); `--jobs N` worker processes (default: the cores, at most
2); `--restart` ignores the points already in DIR; `--rrd FILE` also writes
a Rerun recording (`mjtire.recording`).  Library use:
`run_sweep(load_sweep(path, overrides), out_dir, jobs=...)`.

A sweep scenario (top-level `kind = "sweep"`, optional `name`,
`description`) has the shared tables `[tire]`, `[footprint]` and
`[friction]` (see `mjtire.scenario`), and

    [sweep]
    speed_mps = 27.0                 # number, list, or {start, stop, num}
    load_N = 2000.0                  # likewise
    slip = {start = 0, stop = 0.3, num = 31}
    slip_angle_deg = 0.0
    camber_deg = 0.0                 # likewise, within -30..30; > 0 leaning left (rig.wheel_state)
    turn_slip_per_m = 0.0            # likewise, within -10..10: yaw rate / speed (1/m), > 0 turning left
    settle = {window_s = 0.083, min_time_s = 0.1, max_time_s = 1.0, tol = 2e-3}
    ramp = {slip_per_s = 2.0, slip_angle_deg_per_s = 50.0}
    stiffness = true                 # C_x by rig.slip_stiffness (only if the slip varies)
    scheduler = "processes"          # or "dask" (needs dask.distributed)
    dask_address = "tcp://host:8786" # optional, with scheduler = "dask"

    [output]
    snapshots = false                # DIR/snapshot_<i>.npz at the end of each point
    block_history = false            # DIR/block_history.csv at the last point

`settle` overrides fields of `rig.SettleCriterion` (any subset), `ramp`
those of `rig.Ramp`.  Every value is checked against `mjtire.limits`.

The points are the outer product slip x slip angle, for each speed,
load, camber and turn slip (curve.csv then gains the columns camber_deg
and turn_slip_per_m).  Each chain (one curve: fixed speed, load and the value on the
shorter axis) runs along its longer axis (ties: along the slip).  Point
indices follow that order, so curve.csv lists the chains one after the
other.

The start state (why the same bits whatever the jobs or kills): past the
mu-slip peak the steady state depends on the tire's history, so every
point has one defined history: the tire settles in straight free rolling
at the point's speed and load (`rig.free_rolling`, computed once per chunk
and copied), the slip and slip angle ramp linearly from 0 at `ramp`'s
rates (`rig.ramp_to`; camber and turn slip with them), and the point is
held until it settles.  A point's
result depends on the scenario and the point only: 1, 2 or N jobs, Dask,
or a run resumed after any kill give bit-identical curves.

Parallel runs: with `jobs` workers each chain is split into
ceil(jobs / number of chains) interleaved chunks (a single curve into
`jobs` chunks, chunk r taking every jobs-th point from the r-th), so that
the points near a curve's peak, which take longest to settle or do not,
spread over the workers.  Chunks run in a `ProcessPoolExecutor` (or on a Dask
cluster); with one worker they run in this process.  The pool's workers
die with the sweep's process (a parent-death signal and a watchdog on the
parent's pid); SIGINT and SIGTERM stop them at once.

Outputs (all written atomically):

- `points.jsonl`: one line per finished point (and per C_x), appended and
  fsync'ed as it finishes, tagged with a hash of the resolved scenario.  A
  rerun with the same scenario skips the finished points and computes the
  missing ones (each from its defined start state).
  `restart=True` (`--restart`) empties the journal first.
- `curve.csv`: columns `CURVE_COLUMNS` (settled is 1 or 0), rewritten after
  each chunk and at the end.
- `summary.json`: the figures (`SUMMARY_KEYS`, null where they do not
  apply), per-curve figures under `curves`, counts, wall time, and the
  resolved scenario (after overrides, paths made absolute) with the full
  tire parameters.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import rig
from .io import write_csv_atomic, write_json_atomic
from .limits import check_footprint, check_points, check_scenario
from .params import TireParams
from .scenario import ScenarioError, check_keys, number_list, read_scenario, scenario_kind, tire_params

CURVE_COLUMNS = ["slip", "slip_angle_deg", "mu_x", "mu_y", "Fx_N", "Fy_N", "Mz_Nm", "Fz_N", "speed_mps", "load_N",
                 "settled"]
SUMMARY_KEYS = ["mu_max", "slip_at_mu_max", "Cx", "Cx_per_FN", "mu_y_max", "slip_angle_at_mu_y_max_deg",
                "max_body_displacement_m", "n_points", "wall_time_s"]
BLOCK_HISTORY_COLUMNS = ["t_s", "x_m", "stress_x_Pa", "stress_y_Pa", "slid_m", "in_contact"]
JOURNAL = "points.jsonl"
START_STATE = "free rolling, then a linear ramp"  # in the hash: a journal of the continuation era is not reused
MAX_JOBS = 256

_TOP_KEYS = {"kind", "name", "description", "tire", "footprint", "friction", "sweep", "output"}
_SWEEP_KEYS = {"speed_mps", "load_N", "slip", "slip_angle_deg", "camber_deg", "turn_slip_per_m", "settle", "ramp",
               "stiffness", "scheduler", "dask_address"}
SPIN_COLUMNS = ["camber_deg", "turn_slip_per_m"]
MAX_CAMBER_DEG = 30.0
MAX_TURN_SLIP_PER_M = 10.0
_OUTPUT_KEYS = {"snapshots", "block_history"}
# Keys that do not change any point (left out of the scenario hash).
_UNHASHED = {("name",), ("description",), ("sweep", "scheduler"), ("sweep", "dask_address")}


# -- the scenario -----------------------------------------------------------
@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep scenario (see the module docstring)."""

    params: TireParams
    speeds_mps: tuple[float, ...]
    loads_N: tuple[float, ...]
    slips: tuple[float, ...]
    slip_angles_deg: tuple[float, ...]
    criterion: rig.SettleCriterion = rig.SettleCriterion()
    ramp: rig.Ramp = rig.Ramp()
    stiffness: bool = True
    snapshots: bool = False
    block_history: bool = False
    scheduler: str = "processes"
    dask_address: str | None = None
    name: str = ""
    description: str = ""
    scenario: dict = field(default_factory=dict)
    """The scenario after overrides, with paths made absolute."""
    cambers_deg: tuple[float, ...] = (0.0,)
    turn_slips_per_m: tuple[float, ...] = (0.0,)

    @property
    def curve_columns(self) -> list[str]:
        """curve.csv's columns: CURVE_COLUMNS, and SPIN_COLUMNS with camber or turn slip."""
        spun = self.cambers_deg != (0.0,) or self.turn_slips_per_m != (0.0,)
        return CURVE_COLUMNS + SPIN_COLUMNS if spun else CURVE_COLUMNS

    @property
    def scenario_hash(self) -> str:
        data = {k: v for k, v in self.scenario.items() if (k,) not in _UNHASHED}
        data = {k: ({kk: vv for kk, vv in v.items() if (k, kk) not in _UNHASHED} if isinstance(v, dict) else v)
                for k, v in data.items()}
        data["_resolved"] = {"params": self.params.to_dict(), "criterion": asdict(self.criterion),
                             "ramp": asdict(self.ramp), "start": START_STATE}
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _flag(table: dict, key: str, where: str, default: bool) -> bool:
    value = table.get(key, default)
    if not isinstance(value, bool):
        raise ScenarioError(f"{where}.{key}", f"must be true or false, got {value!r}")
    return value


def _positive(value: Any, field_name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ScenarioError(field_name, f"must be a positive number, got {value!r}")
    return float(value)


def _criterion(table: Any) -> rig.SettleCriterion:
    table = check_keys(table, set(rig.SettleCriterion.__dataclass_fields__), "sweep.settle")
    values = {}
    for key, value in table.items():
        if key == "min_time_s":
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise ScenarioError("sweep.settle.min_time_s", f"must be a non-negative number, got {value!r}")
            values[key] = float(value)
        else:
            values[key] = _positive(value, f"sweep.settle.{key}")
    return replace(rig.SettleCriterion(), **values)


def _ramp(table: Any) -> rig.Ramp:
    table = check_keys(table, set(rig.Ramp.__dataclass_fields__), "sweep.ramp")
    return rig.Ramp(**{k: _positive(v, f"sweep.ramp.{k}") for k, v in table.items()})


def spec_from_dict(data: dict[str, Any], base_dir: str | Path = ".") -> SweepSpec:
    """Validate a sweep scenario (already overridden); errors are ScenarioError(field, problem)."""
    base_dir = Path(base_dir)
    if not isinstance(data, dict):
        raise ScenarioError("scenario", "must be a table")
    kind = scenario_kind(data)
    if kind != "sweep":
        raise ScenarioError("kind", f"this is a {kind!r} scenario; run it with `mjtire run`")
    for key in data:
        if key not in _TOP_KEYS:
            raise ScenarioError(key, f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    check_scenario(data)
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ScenarioError(key, f"must be a string, got {data[key]!r}")
    params = tire_params(data, base_dir)
    sw = check_keys(data.get("sweep"), _SWEEP_KEYS, "sweep")
    speeds = number_list(sw.get("speed_mps", 27.0), "sweep.speed_mps")
    for i, v in enumerate(speeds):
        if v <= 0:
            raise ScenarioError("sweep.speed_mps" + (f"[{i}]" if len(speeds) > 1 else ""), f"must be > 0, got {v}")
    loads = number_list(sw.get("load_N", 2000.0), "sweep.load_N")
    for i, v in enumerate(loads):
        if v <= 0:
            raise ScenarioError("sweep.load_N" + (f"[{i}]" if len(loads) > 1 else ""), f"must be > 0, got {v}")
    slips = number_list(sw.get("slip", {"start": 0.0, "stop": 0.3, "num": 31}), "sweep.slip", -1.0, 1.0)
    angles = number_list(sw.get("slip_angle_deg", 0.0), "sweep.slip_angle_deg", -80.0, 80.0)
    cambers = number_list(sw.get("camber_deg", 0.0), "sweep.camber_deg", -MAX_CAMBER_DEG, MAX_CAMBER_DEG)
    turns = number_list(sw.get("turn_slip_per_m", 0.0), "sweep.turn_slip_per_m", -MAX_TURN_SLIP_PER_M,
                        MAX_TURN_SLIP_PER_M)
    check_points(len(speeds) * len(loads) * len(slips) * len(angles) * len(cambers) * len(turns))
    for i, load in enumerate(loads):
        check_footprint(params, load, "sweep.load_N" + (f"[{i}]" if len(loads) > 1 else ""))
    scheduler = sw.get("scheduler", "processes")
    if scheduler not in ("processes", "dask"):
        raise ScenarioError("sweep.scheduler", f"must be 'processes' or 'dask', got {scheduler!r}")
    address = sw.get("dask_address")
    if address is not None and not isinstance(address, str):
        raise ScenarioError("sweep.dask_address", f"must be a string, got {address!r}")
    out = check_keys(data.get("output"), _OUTPUT_KEYS, "output")
    # The resolved scenario: overrides applied, paths absolute.
    resolved = json.loads(json.dumps(data, default=str))
    if params.friction.branches_csv:
        resolved["friction"]["branches_csv"] = params.friction.branches_csv
    if params.footprint.pressure_map_csv:
        resolved["footprint"]["pressure_map_csv"] = params.footprint.pressure_map_csv
    return SweepSpec(params, tuple(speeds), tuple(loads), tuple(slips), tuple(angles), _criterion(sw.get("settle")),
                     _ramp(sw.get("ramp")), _flag(sw, "stiffness", "sweep", True), _flag(out, "snapshots", "output", False),
                     _flag(out, "block_history", "output", False), scheduler, address,
                     data.get("name", ""), data.get("description", ""), resolved, tuple(cambers), tuple(turns))


def load_sweep(path: str | Path, overrides: list[str] = ()) -> SweepSpec:
    """Read, override (`--set` texts) and validate a sweep scenario file."""
    path = Path(path)
    return spec_from_dict(read_scenario(path, overrides), path.resolve().parent)


# -- the plan ---------------------------------------------------------------
@dataclass(frozen=True)
class PointSpec:
    index: int
    speed_mps: float
    load_N: float
    slip: float
    slip_angle_deg: float
    group: int
    """Index of the (speed, load, camber, turn slip) group."""
    chain: int
    camber_deg: float = 0.0
    turn_slip_per_m: float = 0.0


def plan_points(spec: SweepSpec) -> list[list[PointSpec]]:
    """The chains, each a list of points in continuation order (indices increase along them)."""
    along_slip = len(spec.slips) >= len(spec.slip_angles_deg)
    chains: list[list[PointSpec]] = []
    index = group = 0
    spins = [(c, t) for c in spec.cambers_deg for t in spec.turn_slips_per_m]
    for v in spec.speeds_mps:
        for load in spec.loads_N:
            for camber, turn in spins:
                outer, inner = (spec.slip_angles_deg, spec.slips) if along_slip else (spec.slips, spec.slip_angles_deg)
                for o in outer:
                    chain = []
                    for x in inner:
                        s, a = (x, o) if along_slip else (o, x)
                        chain.append(PointSpec(index, v, load, s, a, group, len(chains), camber, turn))
                        index += 1
                    chains.append(chain)
                group += 1
    return chains


def split_chains(chains: list[list[PointSpec]], jobs: int) -> list[list[PointSpec]]:
    """Interleaved chunks: each chain into n = ceil(jobs / len(chains)) pieces (at most one per
    point), piece r holding points r, r + n, r + 2n, ...  (The 31-point curve of
    scenarios/shape_rectangle.toml on two workers: 1.85 s against 1.94-2.01 s in contiguous
    halves, whose first held the three unsettled points at the peak.)"""
    per = max(1, math.ceil(jobs / max(len(chains), 1)))
    chunks = []
    for chain in chains:
        n = min(per, len(chain))
        chunks += [chain[r::n] for r in range(n)]
    return chunks


def _missing_runs(chunk: list[PointSpec], done: set[int]) -> list[list[PointSpec]]:
    """The runs of consecutive unfinished points of a chunk; each starts fresh."""
    runs, cur = [], []
    for p in chunk:
        if p.index in done:
            if cur:
                runs.append(cur)
            cur = []
        else:
            cur.append(p)
    if cur:
        runs.append(cur)
    return runs


# -- the journal ------------------------------------------------------------
class Journal:
    """`points.jsonl`: one JSON object per line, appended and fsync'ed."""

    def __init__(self, path: str | Path, scenario_hash: str):
        self.path = Path(path)
        self.hash = scenario_hash
        self._offset = 0
        self._partial = b""

    def clear(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.path.write_text("")
        self._offset, self._partial = 0, b""

    def end_torn_line(self) -> None:
        """After a kill mid-write: end the torn last line so that appends start clean."""
        if self.path.exists() and self.path.stat().st_size:
            with open(self.path, "rb+") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    f.write(b"\n")
                    f.flush()
                    os.fsync(f.fileno())

    def append(self, record: dict) -> None:
        line = (json.dumps({"hash": self.hash, **record}, default=_plain) + "\n").encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, line)
            os.fsync(fd)
        finally:
            os.close(fd)

    def read_new(self) -> list[dict]:
        """Records of this scenario appended since the last call (a torn last line waits)."""
        if not self.path.exists():
            return []
        with open(self.path, "rb") as f:
            f.seek(self._offset)
            data = f.read()
        self._offset += len(data)
        data = self._partial + data
        lines = data.split(b"\n")
        self._partial = lines.pop()
        out = []
        for line in lines:
            try:
                rec = json.loads(line)
            except ValueError:
                continue  # a line torn by a kill
            if isinstance(rec, dict) and rec.get("hash") == self.hash:
                out.append(rec)
        return out


def _plain(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


# -- the workers ------------------------------------------------------------
@dataclass(frozen=True)
class ChunkTask:
    """One run of points with continuation, from a fresh tire (picklable)."""

    params: TireParams
    criterion: rig.SettleCriterion
    points: tuple[PointSpec, ...]
    out_dir: str
    scenario_hash: str
    journal: bool = True
    ramp: rig.Ramp = rig.Ramp()
    """Append each point to the journal here (False: the caller does)."""
    snapshots: bool = False
    block_history_index: int = -1
    """Record the block history after this point (-1: none)."""


@dataclass(frozen=True)
class StiffnessTask:
    params: TireParams
    criterion: rig.SettleCriterion
    group: int
    speed_mps: float
    load_N: float
    out_dir: str
    scenario_hash: str
    journal: bool = True


def point_record(p: PointSpec, pt: rig.SteadyPoint, wall_s: float) -> dict:
    return {"kind": "point", "index": p.index, "group": p.group, "chain": p.chain,
            "slip": p.slip, "slip_angle_deg": p.slip_angle_deg, "mu_x": pt.mu_x + 0.0, "mu_y": pt.mu_y + 0.0,
            "Fx_N": pt.fx_N + 0.0, "Fy_N": pt.fy_N + 0.0, "Mz_Nm": pt.mz_Nm + 0.0, "Fz_N": pt.fz_N,
            "speed_mps": p.speed_mps, "load_N": p.load_N, "settled": int(pt.settled),
            "time_s": pt.time_s, "max_body_displacement_m": pt.max_body_displacement_m, "wall_s": wall_s,
            "camber_deg": p.camber_deg, "turn_slip_per_m": p.turn_slip_per_m}


def run_chunk(task: ChunkTask, on_point: Callable[[dict], None] | None = None,
              on_snapshot: Callable[[float, Any, int], None] | None = None) -> list[dict]:
    """Run a chunk's points; returns their records.

    Every point starts from the same state, free rolling at its speed and
    load (computed once per chunk and copied), and ramps to its slip and
    slip angle (`rig.ramped_point`): its result depends on the scenario and
    the point only, not on the chunk, the worker or an earlier kill.
    """
    from .tire import Tire

    journal = Journal(Path(task.out_dir) / JOURNAL, task.scenario_hash) if task.journal else None
    records = []
    start: dict[tuple[float, float], Tire] = {}
    for p in task.points:
        t0 = time.perf_counter()
        key = (p.speed_mps, p.load_N)
        if key not in start:
            start[key] = rig.free_rolling(Tire(task.params), p.speed_mps, p.load_N, task.criterion)
        pt, tire = rig.ramped_point(start[key], p.speed_mps, p.slip, math.radians(p.slip_angle_deg), p.load_N,
                                    task.criterion, task.ramp, camber_rad=math.radians(p.camber_deg),
                                    turn_slip_per_m=p.turn_slip_per_m)
        if task.snapshots:
            save_snapshot(Path(task.out_dir) / f"snapshot_{p.index}.npz", tire, p)
            if on_snapshot is not None:
                on_snapshot(tire.t, tire, p.index)
        if p.index == task.block_history_index:
            rows = record_block_history(tire, p.load_N)
            write_csv_atomic(Path(task.out_dir) / "block_history.csv", BLOCK_HISTORY_COLUMNS, rows)
        rec = point_record(p, pt, time.perf_counter() - t0)
        if journal is not None:
            journal.append(rec)
        records.append(rec)
        if on_point is not None:
            on_point(rec)
    return records


def run_stiffness(task: StiffnessTask) -> list[dict]:
    from .tire import Tire

    cx = rig.slip_stiffness(Tire(task.params), task.speed_mps, task.load_N, criterion=task.criterion)
    rec = {"kind": "Cx", "group": task.group, "speed_mps": task.speed_mps, "load_N": task.load_N, "Cx": float(cx)}
    if task.journal:
        Journal(Path(task.out_dir) / JOURNAL, task.scenario_hash).append(rec)
    return [rec]


def _run_task(task) -> list[dict]:
    return run_stiffness(task) if isinstance(task, StiffnessTask) else run_chunk(task)


def save_snapshot(path: Path, tire, p: PointSpec) -> None:
    """Lattice snapshot: x0, y0 (undeformed, footprint frame), ux, uy (body
    displacement) as (Nx, Ny) arrays, and the tread columns in contact."""
    pos = tire.block_positions()
    disp = tire.body_displacement()
    tread = tire.tread_snapshot()
    arrays = {"x0": pos[0], "y0": pos[1], "ux": disp[0], "uy": disp[1], **{k: np.asarray(v) for k, v in tread.items()},
              "t_s": np.float64(tire.t), "slip": np.float64(p.slip), "slip_angle_deg": np.float64(p.slip_angle_deg),
              "speed_mps": np.float64(p.speed_mps), "load_N": np.float64(p.load_N)}
    tmp = path.with_name(f".{path.name}.tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def record_block_history(tire, load_N: float, dt_s: float | None = None) -> list[tuple]:
    """One tread column's stress history on one pass through the footprint.

    The column is in the middle tread row, the first one wholly ahead of the
    leading edge (smallest x above the largest half length plus one tread
    pitch, so that the history starts before the column touches).  The tire keeps
    its current kinematics; samples every `dt_s` (default: every tread step,
    on a copy of the tire whose body steps with the tread) from there until
    it is 5 pitches behind the trailing edge (or one revolution, or 50 ms at
    a standstill).  The stress is the shear in the block's bottom layer
    (`Tire.column_state`): the friction stress while it grips, its ringing
    after it leaves.
    """
    # Sample every tread step: continue on a copy whose body steps with the tread.
    from .tire import Tire

    fine = Tire(dataclasses.replace(tire.params, body_substeps=1))
    fine.set_state(tire.get_state())
    tire = fine
    a = float(np.max(tire.footprint.half_lengths_m(load_N)))
    row, col = tire.column_ahead()
    dt = dt_s if dt_s is not None else tire.params.dt_s
    v_R = abs(tire.slip.v_R_mps)
    t_max = min(tire.params.lattice.circumference_m / v_R, 0.25) if v_R > 1e-3 else 0.05
    t0 = tire.t
    rows = []
    while True:
        c = tire.column_state(row, col)
        rows.append((tire.t - t0, c["x_m"], c["stress_x_Pa"], c["stress_y_Pa"], c["slid_m"], int(c["in_contact"])))
        if c["x_m"] < -a - 5.0 * tire.tread.pitch_m or tire.t - t0 >= t_max or (len(rows) > 1 and c["x_m"] > rows[-2][1] + a):
            break
        tire.advance(dt)
    return rows


# -- the sweep --------------------------------------------------------------
@dataclass
class SweepResult:
    rows: list[dict]
    summary: dict


def default_jobs() -> int:
    return max(1, min(os.cpu_count() or 1, 2))


def curve_rows(records: dict[int, dict], columns: list[str] = CURVE_COLUMNS) -> list[dict]:
    return [{k: records[i].get(k, 0.0) for k in columns} for i in sorted(records)]


def _steady(rec: dict) -> rig.SteadyPoint:
    return rig.SteadyPoint(rec["speed_mps"], rec["slip"], math.radians(rec["slip_angle_deg"]), rec["load_N"],
                           rec["Fx_N"], rec["Fy_N"], rec["Mz_Nm"], rec["Fz_N"], bool(rec["settled"]), rec["time_s"],
                           rec["max_body_displacement_m"])


def _figures(recs: list[dict], cx: float | None, load_N: float | None) -> dict:
    f = rig.curve_figures([_steady(r) for r in recs])
    out = {"mu_max": f.mu_max, "slip_at_mu_max": f.slip_at_mu_max, "Cx": cx,
           "Cx_per_FN": (cx / load_N) if (cx is not None and load_N) else None,
           "mu_y_max": f.mu_y_max, "slip_angle_at_mu_y_max_deg": f.slip_angle_at_mu_y_max_deg,
           "max_body_displacement_m": f.max_body_displacement_m}
    return out


def summarize(spec: SweepSpec, chains: list[list[PointSpec]], records: dict[int, dict], cx: dict[int, float],
              wall_s: float, n_computed: int) -> dict:
    groups = sorted({p.group for c in chains for p in c})
    group_info = {p.group: (p.speed_mps, p.load_N) for c in chains for p in c}
    all_recs = [records[i] for i in sorted(records)]
    top_cx = cx.get(0) if len(groups) == 1 else None
    top = _figures(all_recs, top_cx, spec.loads_N[0] if len(groups) == 1 else None)
    curves = []
    for chain in chains:
        recs = [records[p.index] for p in chain]
        g = chain[0].group
        along_slip = len(spec.slips) >= len(spec.slip_angles_deg)
        entry = {"speed_mps": chain[0].speed_mps, "load_N": chain[0].load_N,
                 **({"camber_deg": chain[0].camber_deg, "turn_slip_per_m": chain[0].turn_slip_per_m}
                    if spec.curve_columns != CURVE_COLUMNS else {}),
                 ("slip_angle_deg" if along_slip else "slip"): (chain[0].slip_angle_deg if along_slip else chain[0].slip),
                 "first_index": chain[0].index, "n_points": len(chain)}
        entry.update(_figures(recs, cx.get(g) if along_slip else None, chain[0].load_N))
        curves.append(entry)
    summary = {"name": spec.name, "description": spec.description, **top, "n_points": len(all_recs),
               "n_computed": n_computed, "n_reused": len(all_recs) - n_computed,
               "n_unsettled": sum(1 for r in all_recs if not r["settled"]), "wall_time_s": wall_s,
               "simulated_time_s": float(sum(r["time_s"] for r in all_recs)),
               "curves": curves,
               "Cx_by_group": [{"speed_mps": group_info[g][0], "load_N": group_info[g][1], "Cx": cx.get(g)}
                               for g in groups],
               "scenario_hash": spec.scenario_hash, "scenario": spec.scenario,
               "settle": asdict(spec.criterion), "tire_params": spec.params.to_dict()}
    return summary


def _progress(total: int, desc: str):
    from .progress import progress_bar

    return progress_bar(total, desc)


def _dask_client(spec: SweepSpec, address: str | None, jobs: int):
    try:
        from dask.distributed import Client
    except ImportError:
        raise ScenarioError("sweep.scheduler", "dask is not installed (pip install 'mjtire[dask]')") from None
    if address:
        return Client(address)
    return Client(n_workers=jobs, threads_per_worker=1, processes=True)


def run_sweep(spec: SweepSpec, out_dir: str | Path, jobs: int | None = None, restart: bool = False,
              recorder=None, progress: bool = True, dask_address: str | None = None) -> SweepResult:
    """Run (or resume) a sweep into out_dir; see the module docstring for the files."""
    check_jobs(jobs)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jobs = default_jobs() if jobs is None else jobs
    use_dask = spec.scheduler == "dask" or dask_address is not None
    address = dask_address or spec.dask_address
    if use_dask:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise ScenarioError("sweep.scheduler" if dask_address is None else "--dask",
                                "dask is not installed (pip install 'mjtire[dask]')") from None
    t_start = time.perf_counter()
    h = spec.scenario_hash
    journal = Journal(out / JOURNAL, h)
    if restart:
        journal.clear()
    records: dict[int, dict] = {}
    cx: dict[int, float] = {}

    def take(recs) -> int:
        """Keep the records; returns the work they account for (points, 2 per C_x)."""
        n = 0
        for r in recs:
            if r.get("kind") == "Cx":
                n += 2 * (int(r["group"]) not in cx)
                cx[int(r["group"])] = float(r["Cx"])
            elif r.get("kind") == "point":
                n += int(r["index"]) not in records
                records[int(r["index"])] = r
        return n

    take(journal.read_new())
    journal.end_torn_line()
    journal.read_new()
    chains = plan_points(spec)
    all_points = [p for c in chains for p in c]
    valid = {p.index: p for p in all_points}
    for i in [i for i in records if i not in valid or records[i]["slip"] != valid[i].slip
              or records[i]["slip_angle_deg"] != valid[i].slip_angle_deg
              or records[i].get("camber_deg", 0.0) != valid[i].camber_deg
              or records[i].get("turn_slip_per_m", 0.0) != valid[i].turn_slip_per_m]:
        del records[i]
    reused = set(records)
    last_index = all_points[-1].index if spec.block_history else -1
    tasks: list = []
    for chunk in split_chains(chains, 1 if (jobs == 1 and not use_dask) else jobs):
        for run in _missing_runs(chunk, set(records)):
            tasks.append(ChunkTask(spec.params, spec.criterion, tuple(run), str(out), h, not use_dask,
                                   spec.ramp, spec.snapshots, last_index))
    if spec.stiffness and len(set(spec.slips)) > 1:
        for g in sorted({p.group for p in all_points}):
            if g not in cx:
                p = next(p for p in all_points if p.group == g)
                tasks.append(StiffnessTask(spec.params, spec.criterion, g, p.speed_mps, p.load_N, str(out), h,
                                           not use_dask))
    n_todo = sum(len(t.points) if isinstance(t, ChunkTask) else 2 for t in tasks)
    bar = _progress(n_todo, spec.name or "sweep") if progress and n_todo else None

    def write_curve():
        cols = spec.curve_columns
        write_csv_atomic(out / "curve.csv", cols, [[r[k] for k in cols] for r in curve_rows(records, cols)])

    def tick(n=1):
        if bar is not None:
            bar.update(n)

    try:
        if not tasks:
            pass
        elif use_dask:
            client = _dask_client(spec, address, jobs)
            futures = []
            try:
                from dask.distributed import as_completed

                futures = client.map(_run_task, tasks, pure=False)
                for fut in as_completed(futures):
                    recs = fut.result()
                    for r in recs:
                        journal.append({k: v for k, v in r.items() if k != "hash"})
                    tick(take(recs))
                    write_curve()
            except BaseException:
                client.cancel(futures)  # interrupted or failed: the cluster stops our points too
                raise
            finally:
                client.close()
        elif jobs == 1:
            snap = None
            if recorder is not None and spec.snapshots:
                def snap(t, tire, i):
                    recorder.log_snapshot(t, tire, point=i)
            for task in tasks:
                if isinstance(task, StiffnessTask):
                    tick(take(run_stiffness(task)))
                else:
                    run_chunk(task, on_point=lambda r: tick(take([r])), on_snapshot=snap)
                    write_curve()
        else:
            _run_pool(tasks, jobs, journal, take, tick, write_curve)
    except BaseException:
        write_curve()
        raise
    finally:
        if bar is not None:
            bar.close()
    if recorder is not None and spec.snapshots and (use_dask or jobs > 1):
        for i in sorted(set(records) - reused):  # saved by the workers
            if (out / f"snapshot_{i}.npz").exists():
                recorder.log_snapshot_file(out / f"snapshot_{i}.npz", point=i)
    rows = curve_rows(records, spec.curve_columns)
    write_curve()
    summary = summarize(spec, chains, records, cx, time.perf_counter() - t_start, len(records) - len(reused))
    summary["jobs"] = jobs
    write_json_atomic(out / "summary.json", summary)
    return SweepResult(rows, summary)


def _mp_context():
    """'fork' on Linux while this process runs no other thread: the workers start with the
    parent's imports (numpy, numba, scipy, mujoco: about a second of every worker's start).
    Otherwise 'spawn', since a fork copies the locks other threads hold (a Rerun recorder's,
    a caller's), except where spawn cannot re-import the main script (python - < script,
    python -c)."""
    import multiprocessing
    import threading

    if "fork" in multiprocessing.get_all_start_methods():
        main = sys.modules.get("__main__")
        path = getattr(main, "__file__", None)
        alone = sys.platform.startswith("linux") and threading.active_count() == 1
        if alone or (path and not os.path.exists(path)):
            return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: the worker exits when the sweep's process dies, however it dies.

    On Linux the kernel sends SIGKILL at the parent's death (PR_SET_PDEATHSIG);
    everywhere a daemon thread checks the parent's pid twice a second.  SIGINT
    is ignored: a Ctrl-C reaches the whole process group, and the parent stops
    the workers itself (they would otherwise print tracebacks, or finish).
    """
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a forked worker would inherit the CLI's handler
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the line above
        os._exit(1)

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="mjtire-parent-watch", daemon=True).start()


def _stop_workers(ex: ProcessPoolExecutor) -> None:
    """Stop the pool now: running points are abandoned (the journal holds the finished ones)."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5.0)
        if p.is_alive():
            p.kill()


def _run_pool(tasks, jobs, journal, take, tick, write_curve):
    ex = ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=_mp_context(),
                             initializer=_die_with_parent, initargs=(os.getpid(),))
    try:
        pending = {ex.submit(_run_task, t) for t in tasks}
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            tick(take(journal.read_new()))
            for fut in done:
                tick(take(fut.result()))  # re-raises a worker's error (TireError -> exit 3)
                write_curve()
    except BaseException:
        _stop_workers(ex)
        raise
    ex.shutdown(wait=True)
    tick(take(journal.read_new()))


def check_jobs(jobs) -> None:
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS):
        raise ScenarioError("--jobs", f"must be an integer 1..{MAX_JOBS}, got {jobs!r}")


def sweep_main(args) -> int:
    """The `mjtire sweep` verb (args: scenario, out, overrides, rrd, jobs, restart[, dask])."""
    from .io import check_output_dir, check_output_file

    check_jobs(args.jobs)
    spec = load_sweep(args.scenario, args.overrides or [])
    check_output_dir(args.out, "--out")
    if getattr(args, "rrd", None):
        check_output_file(args.rrd, "--rrd")
    recorder = None
    if getattr(args, "rrd", None):
        from .recording import RerunRecorder

        recorder = RerunRecorder(args.rrd, kind="sweep")
        if hasattr(recorder, "set_points"):  # the grid first, so that snapshots get the slip time lines
            recorder.set_points({p.index: (p.slip, p.slip_angle_deg) for c in plan_points(spec) for p in c})
    try:
        result = run_sweep(spec, args.out, jobs=args.jobs, restart=bool(getattr(args, "restart", False)),
                           recorder=recorder, dask_address=getattr(args, "dask", None))
        if recorder is not None:
            recorder.log_curve(result.rows)
    finally:
        if recorder is not None:
            recorder.close()
    s = result.summary
    parts = [f"{s['n_points']} points ({s['n_computed']} computed) in {s['wall_time_s']:.1f} s"]
    for key, fmt in (("mu_max", "{:.3f}"), ("slip_at_mu_max", "{:.3f}"), ("Cx_per_FN", "{:.1f}"),
                     ("mu_y_max", "{:.3f}"), ("slip_angle_at_mu_y_max_deg", "{:.1f}")):
        if s.get(key) is not None:
            parts.append(f"{key} {fmt.format(s[key])}")
    if s["n_unsettled"]:
        parts.append(f"{s['n_unsettled']} not settled")
    print(f"{args.out}: " + ", ".join(parts))
    return 0
