"""Rerun recordings of vehicle runs and sweeps.

A recorder receives what a run produces and writes it somewhere.  The
protocol (`Recorder`) has `log_step(t, row, data=None, element=None)` for
each output step of a time run, `log_snapshot(t, tire)` for the lattice,
`log_curve(rows)` for a sweep's steady points, `flush()` and `close()`; a
recorder is a context manager that closes on exit.  `NullRecorder` does
nothing; `RerunRecorder` writes a Rerun .rrd file (`mjtire.recording_car`
has the car's).

`RerunRecorder` logs through its own `rerun.RecordingStream` (own
recording id, one file per recorder, so parallel workers never share one)
and never touches the user's global recording; rerun is imported only when
a `RerunRecorder` is made, so `mjtire` imports without it.  Setting
``RERUN=off`` in the environment makes rerun skip the file; the recorder
then says so once on stderr.

The blueprint (the viewer's layout) is built at `close()` from what the
recording holds: a view only for data the run produced, no view for a
quantity that is zero to round-off (`recording_images.is_roundoff`: Mz
under pure braking), one quantity family per plot.  `views()` returns it
as (name, kind, entities) for checks; a file cut off before `close()` has
no blueprint and opens in the viewer's automatic layout.

Entities of a vehicle recording (time line ``sim_time``, a duration):

- ``timeseries/<column>``: one scalar series per column of timeseries.csv
  (v_c_mps, v_R_mps, slip, brake_torque_Nm, Fx_N, Fy_N, Fz_N, Mz_Nm,
  mu_eff, ...), values exactly those of the row; buffered and sent in bulk
  with ``send_columns`` at checkpoints.
- ``world/wheel``: the wheel body's pose from MuJoCo (``data.xpos``,
  ``data.xquat`` of ``element.body_id``) as a Transform3D, with a static
  tire (``world/wheel/shape``), rim (``world/wheel/rim``) and spokes with
  one orange marker spoke (``world/wheel/spokes``) in the wheel body's
  frame (spin axis: the element's hinge axis when it has one, else
  ``wheel_axis``); ``world/force``: the tire's force on the wheel as an
  arrow at the contact point (``force_scale_m_per_N``, default 1e-4 m/N);
  ``world/road`` with lane marks along the run.
- ``lattice/u_x``, ``lattice/u_y``: the body displacement (mm) unrolled
  around the circumference as images (blue-white-red, symmetric scale in
  ``lattice/<name>_scale`` with its end values as labels), x along the
  heading with the footprint at 0 (outlined in ``lattice/footprint``), the
  tire's left at the top; every `snapshot_dt` of sim time (default 20 ms);
  ``lattice/max_body_displacement_m``.  In a sweep recording, snapshots are
  also on ``point`` (the sweep point's index) and the slip time lines;
  `log_snapshot_file` logs a saved DIR/snapshot_<i>.npz.
- ``footprint/pressure``, ``footprint/shear``: the normal pressure and the
  friction stress magnitude |sigma| (kPa) of the tread columns in contact,
  as images at the footprint's real aspect (viridis, scales as for the
  lattice); ``footprint/shear/sliding``: white dots on the sliding columns;
  ``footprint/pressure_Pa``, ``footprint/stress_Pa``: their largest values.
- ``thermal/ring``, ``thermal/footprint`` (with the heat on): the tread ring's
  surface temperature (C) unrolled around the circumference, footprint at 0,
  and below it the T0 each tread row's friction law takes at each surface
  probe, on one colour scale per snapshot (`mjtire.recording_heat`);
  ``thermal/<surface_max_C|surface_C|bulk_C|carcass_C>`` at the snapshots.
- ``tread_block/<key>``: one tread column's ``Tire.column_state`` at every
  step (x_m, stress_x_Pa, stress_y_Pa, slid_m, in_contact), the column
  chosen at the first step (`Tire.column_ahead`: middle tread row, the next
  column to enter the footprint; ``tread_block/about`` says which).

A sweep recording has the curves as scalar series against the slip: each
point is logged on ``point`` (its index) and on the sequence time lines of
its slip and slip angle (`slip_timeline`: e.g. ``slip_percent`` = 100 s
when the grid is in steps of 0.01, ``slip_angle_deg``), so that a time
series view draws mu against slip with the slip increasing to the right
and friction up.  ``curves/<quantity>[/<group>]`` (quantity mu_x, mu_y,
Fx_N, Fy_N, Fz_N, Mz_Nm; one group per value of the other inputs); the
time panel opens on the swept variable.  `set_points` tells the recorder
the sweep's grid first (so that snapshots get the slip time lines too).

Checkpoints: buffered rows are sent and the file sink flushed every
`checkpoint_s` of sim time (default 0.5 s; a car 1 s) or `chunk_rows` rows (default
500), at each `log_curve`, and on `flush()`/`close()`.  A run killed
between checkpoints keeps everything up to the last one; the file then has
no footer but rerun reads it (``rerun rrd optimize`` rewrites it).

Recording your own loop (a MuJoCo loop with a `TireElement`)::

    from mjtire.recording import record_loop

    with record_loop("run.rrd") as rec:
        while data.time < 2.0:
            mujoco.mj_step(model, data)
            rec.log_tire(data.time, element.tire, data, element, brake_torque_Nm=tb)

`log_tire` builds the row from the tire (v_c, v_R, slip, forces, mu_eff =
-Fx / Fz) and calls `log_step`.
"""

from __future__ import annotations

import math
import os
import sys
import uuid
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .recording_images import colorbar, colormap, footprint_pictures, is_roundoff, lattice_pictures, nice_ceil

__all__ = ["Recorder", "NullRecorder", "RerunRecorder", "record_loop", "make_recorder", "stress_colors",
           "TIMESERIES_COLUMNS", "slip_timeline"]

#: Columns of a vehicle timeseries.csv (the keys `log_step` expects; others are logged too).
TIMESERIES_COLUMNS = ("t_s", "v_c_mps", "v_R_mps", "slip", "brake_torque_Nm", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm",
                      "mu_eff")

# Plots of a vehicle run, in rows of two: (name, entities under timeseries/, legend corner or None).
_SERIES_VIEWS = (
    (("speeds (m/s)", ("v_c_mps", "v_R_mps"), "RightTop"), ("slip", ("slip",), None)),
    (("brake torque (N m)", ("brake_torque_Nm",), None), ("mu_eff = -Fx/Fz", ("mu_eff",), None)),
    (("forces (N)", ("Fx_N", "Fy_N", "Fz_N"), "RightTop"), ("aligning moment Mz (N m)", ("Mz_Nm",), None)),
)

# Quantities of a sweep: (view name, quantities).
_CURVE_VIEWS = (("friction coefficient", ("mu_x", "mu_y")), ("forces (N)", ("Fx_N", "Fy_N", "Fz_N")),
                ("aligning moment Mz (N m)", ("Mz_Nm",)))
LATTICE_VIEW = "lattice unrolled around the tire: body displacement u_x (top), u_y (mm); footprint boxed"
FOOTPRINT_VIEW = "footprint: pressure p, friction stress |sigma| (kPa), columns sliding (orange) or gripping"
WHEEL_VIEW = "wheel (red: tire force at the contact point)"
HEAT_VIEW = "tread surface temperature (C): the ring around the tire (top), the friction's T0 in the footprint"
HEAT_SERIES_VIEW = "tread temperatures (C)"
_HEAT_SERIES = ("surface_max_C", "surface_C", "bulk_C", "carcass_C")
_INPUTS = ("slip", "slip_angle_deg", "speed_mps", "load_N")
_LABEL = [60, 60, 60]  # label boxes: dark, so that the light text reads on the white view


def stress_colors(values: np.ndarray, scale: float) -> np.ndarray:
    """RGB uint8 (N, 3): viridis of values / scale clipped to [0, 1]."""
    v = np.asarray(values, float) if scale > 0 else np.zeros(np.shape(values))
    return colormap(v, 0.0, scale if scale > 0 else 1.0)[..., :3]


def roundoff_scale(name: str, force_scale_N: float) -> float:
    """The magnitude a quantity named `name` would have if it were real (for `is_roundoff`):
    the largest load for forces (_N), that times 1 m for moments (_Nm), 1 otherwise."""
    if name.endswith("_Nm"):
        return force_scale_N
    if name.endswith("_N"):
        return force_scale_N
    return 1.0


def slip_timeline(name: str, values) -> tuple[str, float]:
    """(time line name, factor) for a sequence time line of slip or slip angle values:
    the coarsest of percent / permille / 1e-4 (slip) or deg / 0.1 deg / 0.01 deg (slip
    angle) in which every value is an integer."""
    v = np.asarray(list(values), float)
    if name == "slip":
        options = (("slip_percent", 100.0), ("slip_permille", 1e3), ("slip_1e-4", 1e4), ("slip_1e-6", 1e6))
    else:
        options = (("slip_angle_deg", 1.0), ("slip_angle_0.1deg", 10.0), ("slip_angle_0.01deg", 100.0),
                   ("slip_angle_1e-4deg", 1e4))
    for tl, f in options:
        if np.all(np.abs(v * f - np.round(v * f)) < 1e-6):
            return tl, f
    return options[-1]


@runtime_checkable
class Recorder(Protocol):
    """What runs and sweeps call; see the module docstring."""

    def log_step(self, t: float, row: dict, data: Any = None, element: Any = None) -> None: ...

    def log_snapshot(self, t: float, tire: Any, point: int | None = None) -> None: ...

    def log_curve(self, rows: list[dict]) -> None: ...

    def flush(self) -> None: ...

    def close(self) -> None: ...


class NullRecorder:
    """A recorder that records nothing."""

    def log_snapshot_file(self, path, point=None, t=None):
        pass

    def log_snapshot_arrays(self, t, x0, y0, ux, uy, tread=None, point=None, dx_m=None, pitch_m=None, **kw):
        pass

    def set_points(self, points):
        pass

    def log_step(self, t, row, data=None, element=None):
        pass

    def log_tire(self, t, tire, data=None, element=None, **extra):
        pass

    def log_snapshot(self, t, tire, point=None):
        pass

    def log_curve(self, rows):
        pass

    def flush(self):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class RerunRecorder:
    """Write a run or sweep to a Rerun .rrd file through its own recording stream.

    path: the .rrd file (its folder is made); kind: "vehicle" or "sweep"
    (chooses the blueprint); snapshot_dt: sim time between lattice snapshots
    logged by `log_step` (s; None: none); checkpoint_s, chunk_rows: see the
    module docstring; wheel_axis: the wheel's spin axis in its body frame;
    force_scale_m_per_N: arrow length per newton in the 3D view;
    recording_name: shown by the viewer (default: the file's stem).
    `magnification` is accepted for older callers and ignored (the lattice
    is drawn as images of the displacement now).
    """

    kinds = ("vehicle", "sweep")

    def __init__(self, path: str | os.PathLike, application_id: str = "mjtire", kind: str = "vehicle", *,
                 snapshot_dt: float | None = 0.02, magnification: float = 10.0, checkpoint_s: float = 0.5,
                 chunk_rows: int = 500, wheel_axis=(0.0, 1.0, 0.0), recording_name: str | None = None,
                 force_scale_m_per_N: float = 1e-4):
        if kind not in self.kinds:
            raise ValueError(f"kind must be one of {', '.join(map(repr, self.kinds))}, got {kind!r}")
        import rerun as rr

        self._rr = rr
        self.path = Path(path)
        self.kind = kind
        self.snapshot_dt = snapshot_dt
        self.magnification = float(magnification)
        self.checkpoint_s = float(checkpoint_s)
        self.chunk_rows = int(chunk_rows)
        self.force_scale = float(force_scale_m_per_N)
        self.wheel_axis = np.asarray(wheel_axis, float) / np.linalg.norm(wheel_axis)
        self.recording_id = str(uuid.uuid4())
        self.closed = False
        if os.environ.get("RERUN", "").strip().lower() in ("off", "0", "false", "no"):
            print(f"warning: RERUN={os.environ['RERUN']} in the environment: rerun will not write {self.path}",
                  file=sys.stderr)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # Chunks are cut only at checkpoints (flush): a slow run would otherwise write one chunk per
        # entity and log call (rerun's 200 ms tick), which made a car recording ten times larger.
        batching = rr.ChunkBatcherConfig(flush_tick=3600.0, flush_num_bytes=32 * 2**20, flush_num_rows=2**20)
        self.rec = rr.RecordingStream(application_id, recording_id=self.recording_id, batcher_config=batching)
        self.rec.set_log_time_enabled(False)
        self.rec.save(str(self.path))  # the blueprint follows at close(), built from the contents
        self.rec.send_recording_name(recording_name or self.path.stem)
        self._series: dict[str, tuple[list[float], list[float]]] = {}
        self._max_abs: dict[str, float] = {}  # entity -> largest |value| logged (for the blueprint)
        self._has: set[str] = set()  # entities (or groups) that hold data
        self._poses: tuple[list[float], list, list] = ([], [], [])
        self._arrows: tuple[list[float], list, list] = ([], [], [])
        self._block: dict[str, tuple[list[float], list[float]]] = {}
        self._buffered = 0
        self._last_checkpoint_t: float | None = None
        self._next_snapshot_t: float | None = None
        self._column: tuple[int, int] | None = None
        self._window: dict[str, float] = {}
        self._bounds: dict[str, list[float]] = {}
        self._frames: dict[str, tuple] = {}
        self._fp_scale: dict[str, float] = {}
        self._scalars: dict[str, tuple[list[float], list[float]]] = {}  # entity -> (t, value), sent at checkpoints
        self._timed_buf: dict[str, tuple[str, list, list]] = {}  # entity -> (kind, times, values), likewise
        self._points: dict[int, tuple[float, float]] = {}
        self._timelines: dict[str, tuple[str, float]] = {}
        self._primary: str | None = None
        self._curve_groups: dict[str, list[str]] = {}
        self._snapshots = 0
        self._wheel_logged = False
        self._first_pose: np.ndarray | None = None
        self._radius = 0.3
        self._x_range = [math.inf, -math.inf]
        self._log_static()

    # -- setup -------------------------------------------------------------
    def _log_static(self):
        rr, rec = self._rr, self.rec
        if self.kind == "vehicle":
            for row in _SERIES_VIEWS:
                for _, cols, _ in row:
                    for c in cols:
                        rec.log(f"timeseries/{c}", rr.SeriesLines(names=[c]), static=True)
            for c in ("stress_x_Pa", "stress_y_Pa"):
                rec.log(f"tread_block/{c}", rr.SeriesLines(names=[c]), static=True)
            rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    def _log_wheel_shape(self, entity: str, radius: float, width: float):
        """A tire (dark cylinder), a rim (grey, 0.6 R) and five spokes, one orange (the marker
        that shows rotation), in the wheel body's frame (spin axis `self.wheel_axis`)."""
        rr = self._rr
        a = self.wheel_axis
        e1 = np.cross(a, [0.0, 0.0, 1.0] if abs(a[2]) < 0.9 else [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        z = np.array([0.0, 0.0, 1.0])
        axis = np.cross(z, a)
        angle = math.degrees(math.acos(np.clip(a @ z, -1, 1)))
        rot = rr.RotationAxisAngle(axis=axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-9 else [1, 0, 0],
                                   degrees=angle)
        # Translucent, so that the force arrow from the contact point shows through it.
        self.rec.log(f"{entity}/shape", rr.Cylinders3D(lengths=[width], radii=[radius], rotation_axis_angles=[rot],
                                                       colors=[[35, 35, 35, 150]], fill_mode="solid"), static=True)
        self.rec.log(f"{entity}/rim", rr.Cylinders3D(lengths=[1.04 * width], radii=[0.6 * radius],
                                                     rotation_axis_angles=[rot], colors=[[170, 170, 175]],
                                                     fill_mode="solid"), static=True)
        side = 0.53 * width * a
        spokes, colors = [], []
        for k in range(5):
            d = math.cos(2 * math.pi * k / 5) * e1 + math.sin(2 * math.pi * k / 5) * e2
            for s in (1.0, -1.0):
                spokes.append(np.stack([s * side, s * side + 0.95 * radius * d]))
                colors.append([240, 120, 20] if k == 0 else [90, 90, 95])
        self.rec.log(f"{entity}/spokes", rr.LineStrips3D(spokes, colors=colors, radii=0.02 * radius), static=True)

    def _log_road(self, y_half_m: float = 2.0):
        """The road under the run (static, at close): a grey strip with dashed lane marks."""
        rr = self._rr
        x0, x1 = self._x_range
        if not math.isfinite(x0):
            return
        x0, x1 = x0 - 5.0, x1 + 5.0
        self.rec.log("world/road", rr.Boxes3D(centers=[[0.5 * (x0 + x1), 0.0, -0.01]],
                                              half_sizes=[[0.5 * (x1 - x0), y_half_m, 0.01]],
                                              colors=[[105, 105, 110]], fill_mode="solid"), static=True)
        dashes = [[[x, y, 0.002], [x + 1.0, y, 0.002]] for x in np.arange(math.floor(x0), x1, 3.0)
                  for y in (-0.8 * y_half_m, 0.8 * y_half_m)]
        self.rec.log("world/road/marks", rr.LineStrips3D(dashes, colors=[[235, 235, 235]], radii=0.03), static=True)

    # -- time runs ---------------------------------------------------------
    def _add_series(self, t: float, row: dict, prefix: str = "") -> None:
        for k, v in row.items():
            if k == "t_s":
                continue
            try:
                v = float(v)
            except (TypeError, ValueError):
                continue
            ts, vs = self._series.setdefault(prefix + k, ([], []))
            ts.append(t)
            vs.append(v)

    def log_step(self, t: float, row: dict, data: Any = None, element: Any = None) -> None:
        """One output step: the row's columns as scalars; wheel pose, force arrow, tread
        block and snapshots when `data` and `element` (with `.tire`, `.body_id`) are given."""
        t = float(t)
        self._add_series(t, row)
        tire = getattr(element, "tire", None)
        body_id = getattr(element, "body_id", None)
        if data is not None and body_id is not None:
            if not self._wheel_logged:
                model, jid = getattr(element, "model", None), getattr(element, "joint_id", None)
                if model is not None and jid is not None:  # the hinge's axis, in the wheel body's frame
                    ax = np.asarray(model.jnt_axis[jid], float)
                    if np.linalg.norm(ax) > 0:
                        self.wheel_axis = ax / np.linalg.norm(ax)
                self._radius = tire.rolling_radius_m if tire is not None else 0.3
                width = tire.params.lattice.tread_width_m if tire is not None else 0.2
                self._log_wheel_shape("world/wheel/spin", self._radius, width)
                self.rec.log("world/wheel", self._rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
                self._wheel_logged = True
            pt, pp, pq = self._poses
            pos = np.array(data.xpos[body_id], float)
            if self._first_pose is None:
                self._first_pose = pos.copy()
            self._x_range = [min(self._x_range[0], pos[0]), max(self._x_range[1], pos[0])]
            pt.append(t)
            pp.append(pos)
            w, x, y, z = np.asarray(data.xquat[body_id], float)
            pq.append((x, y, z, w))
            last = getattr(element, "last", None)
            if last is not None and hasattr(last, "force_world_N"):
                at, ao, av = self._arrows
                at.append(t)
                ao.append(np.asarray(last.kinematics.contact_m, float))
                av.append(self.force_scale * np.asarray(last.force_world_N, float))
        if tire is not None:
            self._log_block(t, tire)
            if self.snapshot_dt is not None:
                if self._next_snapshot_t is None:
                    self._next_snapshot_t = t
                if t >= self._next_snapshot_t - 1e-12:
                    self.log_snapshot(t, tire)
                    heat = getattr(element, "heat", None)
                    if heat is not None and getattr(tire, "temperature_grid_C", None) is not None:
                        self._log_heat(heat, tire)
                    self._next_snapshot_t += self.snapshot_dt * max(1, math.floor((t - self._next_snapshot_t)
                                                                                  / self.snapshot_dt) + 1)
        self._step_done(t)

    def _step_done(self, t: float) -> None:
        self._buffered += 1
        if self._last_checkpoint_t is None:
            self._last_checkpoint_t = t
        if self._buffered >= self.chunk_rows or t - self._last_checkpoint_t >= self.checkpoint_s - 1e-12:
            self.flush()
            self._last_checkpoint_t = t

    def log_tire(self, t: float, tire: Any, data: Any = None, element: Any = None, **extra: float) -> None:
        """`log_step` with the row built from a Tire's slip and force (plus `extra` columns)."""
        s, f = tire.slip, tire.force
        row = {"t_s": t, "v_c_mps": s.v_c_mps, "v_R_mps": s.v_R_mps, "slip": s.slip_ratio, "Fx_N": f.fx_N,
               "Fy_N": f.fy_N, "Fz_N": f.fz_N, "Mz_Nm": f.mz_Nm, "mu_eff": f.mu_x}
        row.update(extra)
        if element is None:
            element = _TireOnly(tire)
        self.log_step(t, row, data, element)

    def _choose_column(self, tire) -> tuple[int, int]:
        row, k = tire.column_ahead()
        x = float(tire.column_x_m(k))
        self.rec.log("tread_block/about", self._rr.TextDocument(
            f"Tread column: row {row}, column {k}, the next to enter the footprint; at the first step "
            f"x = {x:.4f} m."), static=True)
        return row, k

    def _log_block(self, t: float, tire) -> None:
        if self._column is None:
            self._column = self._choose_column(tire)
        st = tire.column_state(*self._column)
        for k, v in st.items():
            ts, vs = self._block.setdefault(k, ([], []))
            ts.append(t)
            vs.append(float(v))

    # -- snapshots ---------------------------------------------------------
    def _timed(self, entity: str, kind: str, value) -> None:
        """An image ("image": RGBA array) or labelled points ("labels": (positions, texts)) at the
        current snapshot's times, sent with send_columns at the next checkpoint (one rec.log per
        picture cost 2 ms on a loaded machine: most of what recording a run cost)."""
        _, ts, vs = self._timed_buf.setdefault(entity, (kind, [], []))
        ts.append(self._snap_times)
        vs.append(value)

    def _time_columns(self, ts: list[dict]) -> list:
        rr = self._rr
        return [rr.TimeColumn(k, duration=[x[k] for x in ts]) if k == "sim_time" else
                rr.TimeColumn(k, sequence=[x[k] for x in ts]) for k in ts[0]]

    def _scalar(self, entity: str, value: float) -> None:
        """A scalar at the current snapshot's times (sent at the next checkpoint)."""
        ts, vs = self._scalars.setdefault(entity, ([], []))
        ts.append(self._snap_times)
        vs.append(value)

    def _set_snapshot_time(self, t: float, point: int | None) -> None:
        times = {"sim_time": float(t)}
        if self.kind == "sweep":
            i = int(point if point is not None else self._snapshots)
            times["point"] = i
            if i in self._points:
                for name, v in zip(("slip", "slip_angle_deg"), self._points[i]):
                    tl, f = self._timelines[name]
                    times[tl] = int(round(v * f))
        self._set_times(times)

    def _set_times(self, times: dict) -> None:
        """Set the stream's times ({"sim_time": seconds, other time line: sequence number})."""
        self._snap_times = dict(times)
        for k, v in times.items():
            if k == "sim_time":
                self.rec.set_time(k, duration=v)
            else:
                self.rec.set_time(k, sequence=v)

    def log_snapshot(self, t: float, tire: Any, point: int | None = None) -> None:
        """The lattice and the footprint stresses at time t (and, in a sweep, at sweep
        point `point`; default: the count of snapshots so far)."""
        pos, u = tire.block_positions(), tire.body_displacement()
        pitch = float(getattr(getattr(tire, "tread", None), "pitch_m", 0.0)) or None
        dy = getattr(getattr(tire, "body", None), "dy_row_m", None)
        row_y = getattr(getattr(tire, "footprint", None), "row_y_m", None)
        self.log_snapshot_arrays(t, pos[0], pos[1], u[0], u[1], tire.tread_snapshot(), point=point, pitch_m=pitch,
                                 dy_row_m=dy, row_y_m=row_y)

    def _log_heat(self, heat, tire) -> None:
        """The ring's surface strip, the footprint's T0 and the mean temperatures at the current
        snapshot's times (`mjtire.recording_heat`)."""
        from .recording_heat import footprint_temperature_picture, footprint_temperatures_C, ring_picture, temperature_scale

        lo, hi = temperature_scale(heat.ring.surface_C, footprint_temperatures_C(tire))
        ring = ring_picture(heat, tire, lo, hi)
        for pic in (ring, footprint_temperature_picture(tire, ring, lo, hi)):
            self._log_picture("thermal", pic)
        for k, v in heat.temperatures_C().items():
            if k in _HEAT_SERIES:
                self._scalar(f"thermal/{k}", float(v))
        self._has.add("thermal")

    def log_snapshot_file(self, path: str | os.PathLike, point: int | None = None, t: float | None = None) -> None:
        """A snapshot saved as an npz (x0, y0, ux, uy; optionally the tread columns x_m, y_m, row,
        stress_x_Pa, stress_y_Pa, pressure_Pa, sliding_speed_mps and t_s), e.g. a sweep's
        DIR/snapshot_<i>.npz."""
        with np.load(path) as z:
            a = {k: z[k] for k in z.files}
        keys = ("x_m", "y_m", "row", "stress_x_Pa", "stress_y_Pa", "pressure_Pa", "sliding_speed_mps")
        tread = {k: a[k] for k in keys if k in a}
        if point is None:
            digits = "".join(c for c in Path(path).stem if c.isdigit())
            point = int(digits) if digits else None
        t = float(a.get("t_s", 0.0)) if t is None else t
        self.log_snapshot_arrays(t, a["x0"], a["y0"], a["ux"], a["uy"], tread if "x_m" in tread else None, point)

    def log_snapshot_arrays(self, t: float, x0, y0, ux, uy, tread: dict | None = None, point: int | None = None,
                            dx_m: float | None = None, pitch_m: float | None = None, dy_row_m=None,
                            row_y_m=None) -> None:
        """`log_snapshot` from arrays: block positions x0, y0 and displacement ux, uy (m,
        (nx, ny) arrays) and the `Tire.tread_snapshot()` dict (or None)."""
        rec = self.rec
        self._set_snapshot_time(t, point)
        self._snapshots += 1
        x0, y0, ux, uy = (np.asarray(a, float) for a in (x0, y0, ux, uy))
        if x0.ndim == 1:  # flattened arrays: one row of blocks
            x0, y0, ux, uy = (a[:, None] for a in (x0, y0, ux, uy))
        pics = lattice_pictures(x0, y0, ux, uy, dy_row_m)
        for pic in pics:
            self._log_picture("lattice", pic)
            self._has.add(f"lattice/{pic.name}")
        self._scalar("lattice/max_body_displacement_m", float(np.max(np.hypot(ux, uy))))
        self._has.add("lattice")
        if tread is not None and len(tread.get("x_m", ())):
            self._log_footprint("footprint", tread, pitch_m, row_y_m, lattice=pics)
        rec.reset_time()

    def _log_picture(self, prefix: str, pic, fixed_scale: bool = False) -> None:
        rr, rec = self._rr, self.rec
        e = f"{prefix}/{pic.name}"
        frame = (tuple(np.round(pic.origin_m, 6)), tuple(np.round(pic.pixel_m, 9)))
        if e not in self._frames:
            rec.log(f"{e}/image", rr.Image.from_fields(magnification_filter="Nearest"), static=True)
        if pic.kind == "state":  # no colour scale: two colours, named in the view
            if self._frames.get(e) != frame:
                rec.log(e, rr.Transform3D(translation=[*pic.origin_m, 0.0], scale=[*pic.pixel_m, 1.0]))
                self._frames[e] = frame
            self._timed(f"{e}/image", "image", pic.rgba)
            self._grow_bounds(prefix, pic.origin_m, pic.size_m, pic.origin_m[0] + 1.05 * pic.size_m[0])
            return
        bar, pos, texts = colorbar(pic)
        if self._frames.get(e) != frame:  # placement and colour bar only when they change (chunks are costly)
            rec.log(e, rr.Transform3D(translation=[*pic.origin_m, 0.0], scale=[*pic.pixel_m, 1.0]))
            rec.log(f"{e}_scale", rr.Transform3D(translation=[*bar.origin_m, 0.0], scale=[*bar.pixel_m, 1.0]))
            if e not in self._frames:
                rec.log(f"{e}_scale/image", rr.Image(bar.rgba, color_model="RGBA"), static=True)
            self._frames[e] = frame
        self._timed(f"{e}/image", "image", pic.rgba)
        names = {"u_x": "u_x", "u_y": "u_y", "pressure": "p", "shear": "|sigma|"}
        texts = [f"{names.get(pic.name, pic.name)} {texts[0]}", texts[1]]
        if fixed_scale:  # a fixed scale's labels once
            if f"{e}_labels" not in self._has:
                rec.log(f"{e}_labels", rr.Points2D(pos, labels=texts, radii=1e-4, colors=[_LABEL] * 2,
                                                    show_labels=True), static=True)
        else:
            if f"{e}_labels" not in self._has:
                rec.log(f"{e}_labels", rr.Points2D.from_fields(radii=1e-4, colors=[_LABEL], show_labels=True),
                        static=True)
            self._timed(f"{e}_labels", "labels", (np.asarray(pos, float), texts))
        self._has.add(f"{e}_labels")
        self._grow_bounds(prefix, pic.origin_m, pic.size_m, bar.origin_m[0] + 0.25 * pic.size_m[0])

    def _grow_bounds(self, prefix: str, origin, size, x_right: float) -> None:
        """The 2D view's visible range: every picture of the prefix, with its colour bar labels."""
        (x0, y0), (w, h) = origin, size
        b = self._bounds.setdefault(prefix, [math.inf, -math.inf, math.inf, -math.inf])
        self._bounds[prefix] = [min(b[0], x0 - 0.02 * w), max(b[1], x_right), min(b[2], y0 - 0.25 * h),
                                max(b[3], y0 + 1.25 * h)]

    def _log_footprint(self, prefix: str, tread: dict, pitch_m, row_y_m, lattice=None) -> None:
        rr, rec = self._rr, self.rec
        xs = np.asarray(tread["x_m"], float)
        if pitch_m is None:
            u = np.unique(np.round(xs, 9))
            pitch_m = float(np.median(np.diff(u))) if len(u) > 1 else 0.005
        if "row" not in tread:  # older npz files: rows from the lateral positions
            ys = np.asarray(tread["y_m"], float)
            uy = np.unique(np.round(ys, 9))
            tread = {**tread, "row": np.searchsorted(uy, np.round(ys, 9))}
            row_y_m = uy if row_y_m is None else row_y_m
        if row_y_m is None:
            row_y_m = np.unique(np.round(np.asarray(tread["y_m"], float), 9))
        half = float(np.max(np.abs(xs)))
        if prefix not in self._window:  # window and colour scale fixed over the run, so that frames compare
            self._window[prefix] = max(1.6 * half, 4 * pitch_m)  # room for the load transfer of braking
            p0 = np.asarray(tread.get("pressure_Pa", [1e5]), float)
            self._fp_scale[prefix] = nice_ceil(1.25e-3 * float(p0.max()) if len(p0) else 100.0)
        pics, _ = footprint_pictures(tread, pitch_m, row_y_m, self._window[prefix],
                                     hi_kPa=self._fp_scale[prefix])
        for pic in pics:
            self._log_picture(prefix, pic, fixed_scale=True)
        p = np.asarray(tread.get("pressure_Pa", []), float)
        mag = np.hypot(np.asarray(tread["stress_x_Pa"], float), np.asarray(tread["stress_y_Pa"], float))
        self._scalar(f"{prefix}/pressure_Pa", float(p.max()) if len(p) else 0.0)
        self._scalar(f"{prefix}/stress_Pa", float(mag.max()) if len(mag) else 0.0)
        self._has.add(prefix)
        if lattice:  # the footprint's extent boxed on the lattice images
            ry = np.asarray(row_y_m, float)
            wrow = float(np.median(np.diff(ry))) if len(ry) > 1 else 0.03
            y0, y1 = -(ry.max() + 0.5 * wrow), -(ry.min() - 0.5 * wrow)
            lo, hi = float(xs.min()) - 0.5 * pitch_m, float(xs.max()) + 0.5 * pitch_m
            boxes = []
            for pic in lattice:
                dy = pic.origin_m[1] - lattice[0].origin_m[1]
                boxes.append([[lo, y0 + dy], [hi, y0 + dy], [hi, y1 + dy], [lo, y1 + dy], [lo, y0 + dy]])
            if "lattice/footprint" not in self._has:  # once: the footprint's extent hardly changes
                rec.log("lattice/footprint", rr.LineStrips2D(boxes, colors=[[0, 0, 0]], radii=0.003))
                self._has.add("lattice/footprint")

    # -- sweeps ------------------------------------------------------------
    def set_points(self, points) -> None:
        """The sweep's grid: {point index: (slip, slip angle in deg)} (before any snapshot)."""
        self._points = {int(i): (float(s), float(a)) for i, (s, a) in dict(points).items()}
        self._choose_timelines([p[0] for p in self._points.values()], [p[1] for p in self._points.values()])

    def _choose_timelines(self, slips, angles) -> None:
        self._timelines = {"slip": slip_timeline("slip", slips), "slip_angle_deg": slip_timeline("alpha", angles)}
        varies = {k: len(set(np.round(v, 12))) > 1 for k, v in (("slip", slips), ("slip_angle_deg", angles))}
        self._primary = "slip" if varies["slip"] or not varies["slip_angle_deg"] else "slip_angle_deg"

    def log_curve(self, rows: list[dict]) -> None:
        """A sweep's points so far (curve.csv rows, in order); call it again with the
        grown list: the curves are re-sent whole (a sweep has at most a few hundred points)."""
        rr, rec = self._rr, self.rec
        rows = [r for r in rows if _is_number(r.get("slip")) and _is_number(r.get("slip_angle_deg"))]
        if not rows:
            return
        slips = [float(r["slip"]) for r in rows]
        angles = [float(r["slip_angle_deg"]) for r in rows]
        if not self._timelines or any(not _on_timeline(v, self._timelines[k][1])
                                      for k, vs in (("slip", slips), ("slip_angle_deg", angles)) for v in vs):
            self._choose_timelines(slips, angles)
        others = [k for k in _INPUTS if k != self._primary and k in rows[0]]
        varying = [k for k in others if len({float(r[k]) for r in rows}) > 1]
        groups: dict[tuple, list[int]] = {}
        for i, r in enumerate(rows):
            groups.setdefault(tuple(float(r[k]) for k in varying), []).append(i)
        f_scale = max([abs(float(r.get("Fz_N", 0.0))) for r in rows] + [1.0])
        idx = np.array([int(r.get("index", i)) for i, r in enumerate(rows)])
        tl_s, f_s = self._timelines["slip"]
        tl_a, f_a = self._timelines["slip_angle_deg"]
        self._curve_groups = {}
        for q in [q for _, qs in _CURVE_VIEWS for q in qs]:
            if q not in rows[0]:
                continue
            vals = np.array([float(r[q]) if _is_number(r.get(q)) else math.nan for r in rows])
            self._max_abs[f"curves/{q}"] = float(np.nanmax(np.abs(vals))) if np.any(np.isfinite(vals)) else 0.0
            if is_roundoff(vals, roundoff_scale(q, f_scale)):
                continue
            for key, members in groups.items():
                m = np.array(members)
                label = ", ".join(_group_label(k, v) for k, v in zip(varying, key))
                e = f"curves/{q}" + (f"/{_entity_safe(label)}" if label else "")
                if e not in self._has:
                    rec.log(e, rr.SeriesLines(names=[f"{q} ({label})" if label else q]), static=True)
                    rec.log(e, rr.SeriesPoints(names=[f"{q} ({label})" if label else q], marker_sizes=2.5),
                            static=True)
                rec.send_columns(e, indexes=[rr.TimeColumn("point", sequence=idx[m]),
                                             rr.TimeColumn(tl_s, sequence=np.round(np.array(slips)[m] * f_s)
                                                           .astype(np.int64)),
                                             rr.TimeColumn(tl_a, sequence=np.round(np.array(angles)[m] * f_a)
                                                           .astype(np.int64))],
                                 columns=rr.Scalars.columns(scalars=vals[m]))
                self._has.add(e)
                self._curve_groups.setdefault(q, []).append(e)
        self.flush()

    # -- blueprint -----------------------------------------------------------
    def views(self) -> list[tuple[str, str, list[str]]]:
        """The blueprint's views as (name, kind, entities): kind "series", "3d" or "2d";
        entities are those the view shows (each holds data)."""
        out: list[tuple[str, str, list[str]]] = []
        if self.kind == "sweep":
            x = {"slip": "slip", "slip_angle_deg": "slip angle"}.get(self._primary or "slip")
            tl = self._timelines.get(self._primary or "slip", ("", 1.0))[0]
            for name, qs in _CURVE_VIEWS:
                ents = [e for q in qs for e in self._curve_groups.get(q, [])]
                if ents:
                    out.append((f"{name} vs {x} (x: {tl})", "series", ents))
        else:
            fz = max([self._max_abs.get(f"timeseries/{c}", 0.0) for c in ("Fz_N",)] + [1.0])
            for row in _SERIES_VIEWS:
                for name, cols, _ in row:
                    ents = [f"timeseries/{c}" for c in cols if f"timeseries/{c}" in self._max_abs
                            and not is_roundoff([self._max_abs[f"timeseries/{c}"]], roundoff_scale(c, fz))]
                    if ents:
                        out.append((name, "series", ents))
            sx, sy = (self._max_abs.get(f"tread_block/stress_{d}_Pa", 0.0) for d in "xy")
            ents = [f"tread_block/stress_{d}_Pa" for d, m in (("x", sx), ("y", sy)) if not is_roundoff([m], max(sx, sy))]
            if ents:
                out.append(("one tread block: shear stress (Pa)", "series", ents))
            if self._wheel_logged:
                out.append((WHEEL_VIEW, "3d", ["world/wheel", "world/wheel/spin/shape"]
                            + (["world/force"] if "world/force" in self._has else [])))
        if "lattice" in self._has:
            out.append((LATTICE_VIEW, "2d", [f"lattice/{n}/image" for n in ("u_x", "u_y") if f"lattice/{n}" in self._has]))
        if "footprint" in self._has:
            out.append((FOOTPRINT_VIEW, "2d", ["footprint/pressure/image", "footprint/shear/image",
                                               "footprint/sliding/image"]))
        if "thermal" in self._has:
            out.append((HEAT_SERIES_VIEW, "series", [f"thermal/{k}" for k in _HEAT_SERIES]))
            out.append((HEAT_VIEW, "2d", ["thermal/ring/image", "thermal/footprint/image"]))
        return out

    def _series_view(self, name: str, ents: list[str], corner: str | None = None, legend: bool = True):
        import rerun.blueprint as rrb

        show = legend and len(ents) > 1
        legend = rrb.PlotLegend(corner=corner, visible=True) if show and corner else rrb.PlotLegend(visible=show)
        return rrb.TimeSeriesView(origin="/", contents=[f"/{e}" for e in ents], name=name, plot_legend=legend)

    def _blueprint(self):
        import rerun.blueprint as rrb

        views = {name: (kind, ents) for name, kind, ents in self.views()}

        def spatial(name):
            kind, ents = views[name]
            root = ents[0].rsplit("/", 2)[0]
            b = self._bounds.get(root)
            vb = rrb.VisualBounds2D(x_range=b[:2], y_range=b[2:]) if b is not None else None
            return rrb.Spatial2DView(origin="/" + root, name=name, visual_bounds=vb)

        pics = [spatial(n) for n, (k, _) in views.items() if k == "2d"]
        if self.kind == "sweep":
            plots = [self._series_view(n, e, "RightBottom") for n, (k, e) in views.items() if k == "series"]
            rows = [rrb.Horizontal(*plots)] if plots else []
            if pics:
                rows.append(rrb.Horizontal(*pics))
            tl = self._timelines.get(self._primary or "slip", ("point",))[0] if plots else "point"
            return rrb.Blueprint(rrb.Vertical(*rows) if rows else rrb.TextDocumentView(origin="/"),
                                 *self._panels(tl))
        rows = []
        for row in _SERIES_VIEWS:
            cells = [self._series_view(name, views[name][1], corner) for name, _, corner in row if name in views]
            if cells:
                rows.append(rrb.Horizontal(*cells))
        tb = "one tread block: shear stress (Pa)"
        if tb in views:
            rows.append(self._series_view(tb, views[tb][1], "RightBottom"))
        if HEAT_SERIES_VIEW in views:
            rows.append(self._series_view(HEAT_SERIES_VIEW, views[HEAT_SERIES_VIEW][1], "RightBottom"))
        right = []
        if WHEEL_VIEW in views:
            right.append(self._wheel_view())
        right += pics
        left = rrb.Vertical(*rows) if rows else None
        parts = [p for p in (left, rrb.Vertical(*right) if right else None) if p is not None]
        return rrb.Blueprint(rrb.Horizontal(*parts, column_shares=[3, 2][:len(parts)]) if parts else
                             rrb.TextDocumentView(origin="/"), *self._panels("sim_time"))

    @staticmethod
    def _panels(timeline: str):
        """The viewer's side panels folded away (the views get the room), the time panel as a bar
        on `timeline` (scrub it to move through the run or the sweep's points)."""
        import rerun.blueprint as rrb

        return (rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"),
                rrb.TimePanel(timeline=timeline, state="collapsed"))

    def _wheel_view(self):
        import rerun.blueprint as rrb

        # The view's frame moves with the wheel centre (not its spin), so the camera stays on the wheel.
        r = self._radius
        eye = rrb.EyeControls3D(kind="Orbital", position=[-2.0 * r, -4.2 * r, 1.0 * r], look_target=[0.0, 0.0, -0.3 * r],
                                eye_up=[0.0, 0.0, 1.0])
        return rrb.Spatial3DView(origin="/world/wheel", contents="/world/**", name=WHEEL_VIEW,
                                 eye_controls=eye, line_grid=rrb.LineGrid3D(visible=False))

    # -- checkpoints -------------------------------------------------------
    def flush(self) -> None:
        """Send what is buffered and flush the file: a checkpoint."""
        if self.closed:
            return
        rr, rec = self._rr, self.rec
        for prefix, buf in (("timeseries/", self._series), ("tread_block/", self._block)):
            for k, (ts, vs) in buf.items():
                if ts:
                    e = prefix + k
                    v = np.array(vs)
                    rec.send_columns(e, indexes=[rr.TimeColumn("sim_time", duration=np.array(ts))],
                                     columns=rr.Scalars.columns(scalars=v))
                    m = float(np.nanmax(np.abs(v))) if np.any(np.isfinite(v)) else 0.0
                    self._max_abs[e] = max(self._max_abs.get(e, 0.0), m)
                    ts.clear()
                    vs.clear()
        pt, pp, pq = self._poses
        if pt:
            idx = [rr.TimeColumn("sim_time", duration=np.array(pt))]
            rec.send_columns("world/wheel", indexes=idx, columns=rr.Transform3D.columns(translation=np.array(pp)))
            rec.send_columns("world/wheel/spin", indexes=idx, columns=rr.Transform3D.columns(quaternion=np.array(pq)))
            for a in self._poses:
                a.clear()
        at, ao, av = self._arrows
        if at:
            rec.send_columns("world/force", indexes=[rr.TimeColumn("sim_time", duration=np.array(at))],
                             columns=rr.Arrows3D.columns(origins=np.array(ao), vectors=np.array(av)))
            if "world/force" not in self._has:
                rec.log("world/force", rr.Arrows3D.from_fields(colors=[[220, 40, 40]], radii=0.012), static=True)
            self._has.add("world/force")
            for a in self._arrows:
                a.clear()
        for e, (ts, vs) in self._scalars.items():
            if ts:
                rec.send_columns(e, indexes=self._time_columns(ts), columns=rr.Scalars.columns(scalars=np.array(vs)))
                ts.clear()
                vs.clear()
        for e, (kind, ts, vs) in self._timed_buf.items():
            if not ts:
                continue
            if kind == "image":
                fmt = [rr.components.ImageFormat(v.shape[1], v.shape[0], color_model="RGBA", channel_datatype="U8")
                       for v in vs]
                cols = rr.Image.columns(buffer=[np.ascontiguousarray(v).tobytes() for v in vs], format=fmt)
            else:
                cols = rr.Points2D.columns(positions=np.concatenate([p for p, _ in vs]),
                                           labels=[t for _, ls in vs for t in ls]).partition([len(p) for p, _ in vs])
            rec.send_columns(e, indexes=self._time_columns(ts), columns=cols)
            ts.clear()
            vs.clear()
        self._flush_more()
        self._buffered = 0
        rec.flush()

    def _flush_more(self) -> None:
        """Subclasses send their own buffers here."""

    def close(self) -> None:
        """Final checkpoint, the blueprint built from the contents, then the footer."""
        if self.closed:
            return
        self.flush()
        self._finish()
        self.rec.send_blueprint(self._blueprint(), make_active=True, make_default=True)
        self.rec.disconnect()
        self.closed = True

    def _finish(self) -> None:
        if self.kind == "vehicle" and self._wheel_logged:
            self._log_road()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


class _TireOnly:
    """An element stand-in that has a tire but no MuJoCo body."""

    def __init__(self, tire):
        self.tire = tire
        self.body_id = None


def record_loop(path: str | os.PathLike, kind: str = "vehicle", **options) -> RerunRecorder:
    """A `RerunRecorder` for a loop of your own (use it as a context manager; see the module doc)."""
    return RerunRecorder(path, kind=kind, **options)


def _is_number(v) -> bool:
    if isinstance(v, bool):
        return False
    try:
        float(v)
        return True
    except (TypeError, ValueError):
        return False


def _on_timeline(v: float, factor: float) -> bool:
    return abs(v * factor - round(v * factor)) < 1e-6


def _group_label(key: str, v: float) -> str:
    unit = {"slip": "", "slip_angle_deg": " deg", "speed_mps": " m/s", "load_N": " N"}[key]
    name = {"slip": "slip", "slip_angle_deg": "alpha", "speed_mps": "v", "load_N": "Fz"}[key]
    return f"{name} {v:g}{unit}"


def _entity_safe(label: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in label.replace(".", "p").replace("-", "m")).strip("_")


def make_recorder(path: str | os.PathLike | None, kind: str = "vehicle", **options) -> Recorder:
    """A recorder for ``--rrd``: `RerunRecorder(path)` (kind "car": `recording_car.CarRecorder`)
    when a path is given, else a `NullRecorder`."""
    if path is None:
        return NullRecorder()
    if kind == "car":
        from .recording_car import CarRecorder

        return CarRecorder(path, **options)
    return RerunRecorder(path, kind=kind, **options)
