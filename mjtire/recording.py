"""Rerun recordings of vehicle runs and sweeps.

A recorder receives what a run produces and writes it somewhere.  The
protocol (`Recorder`) has `log_step(t, row, data=None, element=None)` for
each output step of a time run, `log_snapshot(t, tire)` for the lattice,
`log_curve(rows)` for a sweep's steady points, `flush()` and `close()`; a
recorder is a context manager that closes on exit.  `NullRecorder` does
nothing; `RerunRecorder` writes a Rerun .rrd file.

`RerunRecorder` logs through its own `rerun.RecordingStream` (own
recording id, one file per recorder, so parallel workers never share one)
and never touches the user's global recording; rerun is imported only when
a `RerunRecorder` is made, so `mjtire` imports without it.  Setting
``RERUN=off`` in the environment makes rerun skip the file; the recorder
then says so once on stderr.

Entities of a vehicle recording (time line ``sim_time``, a duration):

- ``timeseries/<column>``: one scalar series per column of timeseries.csv
  (v_c_mps, v_R_mps, slip, brake_torque_Nm, Fx_N, Fy_N, Fz_N, Mz_Nm,
  mu_eff, ...), values exactly those of the row; buffered and sent in bulk
  with ``send_columns`` at checkpoints.
- ``world/wheel``: the wheel body's pose from MuJoCo (``data.xpos``,
  ``data.xquat`` of ``element.body_id``) as a Transform3D, with a static
  cylinder, rim circle and spokes under ``world/wheel/shape`` in the wheel
  body's frame (spin axis: the element's hinge axis ``model.jnt_axis[element.joint_id]``
  when it has one, else ``wheel_axis``, default the body's y axis).
- ``lattice/undeformed`` and ``lattice/deformed``: the body blocks as 2D
  points in footprint coordinates (m; x along the heading, 0 at the
  footprint centre, y across), deformed = undeformed + magnification *
  displacement (`magnification`, default 10, in ``lattice/about``), every
  `snapshot_dt` of sim time (default 20 ms); ``lattice/max_body_displacement_m``.
  In a sweep recording, snapshots are also on ``point`` (the sweep point's
  index); `log_snapshot_file` logs a saved DIR/snapshot_<i>.npz.
- ``footprint/stress``: the tread columns in contact as points coloured by
  the friction stress magnitude |sigma| (viridis from 0 to the largest
  |sigma| seen so far in the run; ``footprint/stress_scale_Pa`` logs that
  scale), ``footprint/pressure_Pa`` and ``footprint/stress_Pa`` as scalars
  (largest pressure, largest |sigma|).
- ``tread_block/<key>``: one tread column's ``Tire.column_state`` at every
  step (x_m, stress_x_Pa, stress_y_Pa, slid_m, in_contact), the column
  chosen at the first step (`Tire.column_ahead`: middle tread row, the next
  column to enter the footprint; ``tread_block/about`` says which).

A sweep recording has the curve: static ``LineStrips2D`` of (slip, mu_x),
(slip angle in degrees, mu_y), (slip, Mz) and (slip angle, Mz) under
``curves/<name>/line`` (one strip per value of the other variable; the
parent ``curves/<name>`` only flips y so that mu grows upwards in a 2D
view), and every numeric column of curve.csv as ``curve/<column>`` on the
sequence time line ``point`` (the point's index).

Checkpoints: buffered rows are sent and the file sink flushed every
`checkpoint_s` of sim time (default 0.1 s) or `chunk_rows` rows (default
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

__all__ = ["Recorder", "NullRecorder", "RerunRecorder", "record_loop", "make_recorder", "stress_colors", "TIMESERIES_COLUMNS"]

#: Columns of a vehicle timeseries.csv (the keys `log_step` expects; others are logged too).
TIMESERIES_COLUMNS = ("t_s", "v_c_mps", "v_R_mps", "slip", "brake_torque_Nm", "Fx_N", "Fy_N", "Fz_N", "Mz_Nm",
                      "mu_eff")

# Views of the default blueprint: (name, entities) of the time series.
_SERIES_VIEWS = (
    ("speeds (m/s)", ("v_c_mps", "v_R_mps")),
    ("slip", ("slip",)),
    ("brake torque (N m)", ("brake_torque_Nm",)),
    ("forces (N)", ("Fx_N", "Fy_N", "Fz_N")),
    ("Mz (N m)", ("Mz_Nm",)),
    ("mu_eff", ("mu_eff",)),
)

# Curves of a sweep: name -> (x column, y column, grouping column).
_CURVES = {
    "mu_x_vs_slip": ("slip", "mu_x", "slip_angle_deg"),
    "mu_y_vs_slip_angle": ("slip_angle_deg", "mu_y", "slip"),
    "Mz_vs_slip": ("slip", "Mz_Nm", "slip_angle_deg"),
    "Mz_vs_slip_angle": ("slip_angle_deg", "Mz_Nm", "slip"),
}

# Viridis at 9 evenly spaced stops (matplotlib's table), for colouring without matplotlib.
_VIRIDIS = np.array([
    [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]], dtype=float)


def stress_colors(values: np.ndarray, scale: float) -> np.ndarray:
    """RGB uint8 (N, 3): viridis of values / scale clipped to [0, 1]."""
    f = np.clip(np.asarray(values, float) / scale if scale > 0 else np.zeros(np.shape(values)), 0.0, 1.0)
    stops = np.linspace(0.0, 1.0, len(_VIRIDIS))
    return np.stack([np.interp(f, stops, _VIRIDIS[:, c]) for c in range(3)], axis=-1).round().astype(np.uint8)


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

    def log_snapshot_arrays(self, t, x0, y0, ux, uy, tread=None, point=None, dx_m=None, pitch_m=None):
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
    (chooses the default blueprint); snapshot_dt: sim time between lattice
    snapshots logged by `log_step` (s; None: none); magnification: factor on
    the body displacement in ``lattice/deformed``; checkpoint_s, chunk_rows:
    see the module docstring; wheel_axis: the wheel's spin axis in its body
    frame; recording_name: shown by the viewer (default: the file's stem).
    """

    def __init__(self, path: str | os.PathLike, application_id: str = "mjtire", kind: str = "vehicle", *,
                 snapshot_dt: float | None = 0.02, magnification: float = 10.0, checkpoint_s: float = 0.1,
                 chunk_rows: int = 500, wheel_axis=(0.0, 1.0, 0.0), recording_name: str | None = None):
        if kind not in ("vehicle", "sweep"):
            raise ValueError(f"kind must be 'vehicle' or 'sweep', got {kind!r}")
        import rerun as rr

        self._rr = rr
        self.path = Path(path)
        self.kind = kind
        self.snapshot_dt = snapshot_dt
        self.magnification = float(magnification)
        self.checkpoint_s = float(checkpoint_s)
        self.chunk_rows = int(chunk_rows)
        self.wheel_axis = np.asarray(wheel_axis, float) / np.linalg.norm(wheel_axis)
        self.recording_id = str(uuid.uuid4())
        self.closed = False
        if os.environ.get("RERUN", "").strip().lower() in ("off", "0", "false", "no"):
            print(f"warning: RERUN={os.environ['RERUN']} in the environment: rerun will not write {self.path}",
                  file=sys.stderr)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(application_id, recording_id=self.recording_id)
        self.rec.set_log_time_enabled(False)
        self.rec.save(str(self.path), default_blueprint=self._blueprint())
        self.rec.send_recording_name(recording_name or self.path.stem)
        self._series: dict[str, tuple[list[float], list[float]]] = {}
        self._poses: tuple[list[float], list, list] = ([], [], [])
        self._block: dict[str, tuple[list[float], list[float]]] = {}
        self._buffered = 0
        self._last_checkpoint_t: float | None = None
        self._next_snapshot_t: float | None = None
        self._column: tuple[int, int] | None = None
        self._stress_scale = 0.0
        self._points_sent = 0
        self._snapshots = 0
        self._wheel_logged = False
        self._log_static()

    # -- setup -------------------------------------------------------------
    def _blueprint(self):
        import rerun.blueprint as rrb

        if self.kind == "sweep":
            curves = [rrb.Spatial2DView(origin=f"/curves/{name}", name=name) for name in _CURVES]
            return rrb.Blueprint(
                rrb.Vertical(
                    rrb.Horizontal(*curves[:2]),
                    rrb.Horizontal(curves[2], curves[3],
                                   rrb.TimeSeriesView(origin="/curve", name="curve by point")),
                    rrb.Horizontal(rrb.Spatial2DView(origin="/lattice", name="lattice snapshot"),
                                   rrb.Spatial2DView(origin="/footprint", name="footprint stress")),
                ),
                rrb.TimePanel(timeline="point"),
                collapse_panels=False,
            )
        series = [rrb.TimeSeriesView(origin="/timeseries", name=name, contents=[f"/timeseries/{c}" for c in cols])
                  for name, cols in _SERIES_VIEWS]
        return rrb.Blueprint(
            rrb.Horizontal(
                rrb.Vertical(rrb.Grid(*series), rrb.TimeSeriesView(origin="/tread_block", name="one tread block",
                                                                   contents=["/tread_block/stress_x_Pa",
                                                                             "/tread_block/stress_y_Pa"]),
                             row_shares=[3, 1]),
                rrb.Vertical(rrb.Spatial3DView(origin="/world", name="wheel"),
                             rrb.Spatial2DView(origin="/lattice", name="lattice snapshot"),
                             rrb.Spatial2DView(origin="/footprint", name="footprint stress (|sigma|)")),
                column_shares=[3, 2],
            ),
            rrb.TimePanel(timeline="sim_time"),
        )

    def _log_static(self):
        rr, rec = self._rr, self.rec
        rec.log("lattice/about", rr.TextDocument(
            f"Body blocks in footprint coordinates (m): x along the heading, 0 at the footprint centre; "
            f"y across.  Grey: undeformed; blue: undeformed + {self.magnification:g} x displacement."),
            static=True)
        rec.log("lattice/undeformed", rr.Points2D.from_fields(colors=[[160, 160, 160]]), static=True)
        rec.log("lattice/deformed", rr.Points2D.from_fields(colors=[[31, 119, 180]]), static=True)
        if self.kind == "vehicle":
            for _, cols in _SERIES_VIEWS:
                for c in cols:
                    rec.log(f"timeseries/{c}", rr.SeriesLines(names=[c]), static=True)
            for c in ("stress_x_Pa", "stress_y_Pa"):
                rec.log(f"tread_block/{c}", rr.SeriesLines(names=[c]), static=True)
            rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            rec.log("world/ground", rr.Boxes3D(centers=[[25.0, 0.0, -0.005]], half_sizes=[[30.0, 2.0, 0.005]],
                                               colors=[[120, 120, 120]], fill_mode="solid"), static=True)

    def _log_wheel_shape(self, radius: float, width: float):
        rr = self._rr
        a = self.wheel_axis
        # Two unit vectors spanning the wheel's plane.
        e1 = np.cross(a, [0.0, 0.0, 1.0] if abs(a[2]) < 0.9 else [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        phi = np.linspace(0.0, 2 * math.pi, 73)
        circle = radius * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)
        strips = [circle + 0.5 * width * a, circle - 0.5 * width * a]
        for k in range(4):
            d = math.cos(k * math.pi / 4) * e1 + math.sin(k * math.pi / 4) * e2
            strips.append(np.stack([-radius * d, radius * d]))
        z = np.array([0.0, 0.0, 1.0])
        axis = np.cross(z, a)
        angle = math.degrees(math.acos(np.clip(a @ z, -1, 1)))
        rot = rr.RotationAxisAngle(axis=axis / np.linalg.norm(axis) if np.linalg.norm(axis) > 1e-9 else [1, 0, 0],
                                   degrees=angle)
        self.rec.log("world/wheel/shape", rr.Cylinders3D(lengths=[width], radii=[radius], rotation_axis_angles=[rot],
                                                         colors=[[40, 40, 40]], fill_mode="solid"), static=True)
        self.rec.log("world/wheel/spokes", rr.LineStrips3D(strips, colors=[[230, 120, 30]], radii=0.005), static=True)

    # -- time runs ---------------------------------------------------------
    def log_step(self, t: float, row: dict, data: Any = None, element: Any = None) -> None:
        """One output step: the row's columns as scalars; wheel pose, tread block and
        snapshots when `data` and `element` (with `.tire`, `.body_id`) are given."""
        t = float(t)
        for k, v in row.items():
            if k == "t_s":
                continue
            try:
                v = float(v)
            except (TypeError, ValueError):
                continue
            ts, vs = self._series.setdefault(k, ([], []))
            ts.append(t)
            vs.append(v)
        tire = getattr(element, "tire", None)
        body_id = getattr(element, "body_id", None)
        if data is not None and body_id is not None:
            if not self._wheel_logged:
                model, jid = getattr(element, "model", None), getattr(element, "joint_id", None)
                if model is not None and jid is not None:  # the hinge's axis, in the wheel body's frame
                    ax = np.asarray(model.jnt_axis[jid], float)
                    if np.linalg.norm(ax) > 0:
                        self.wheel_axis = ax / np.linalg.norm(ax)
                radius = tire.rolling_radius_m if tire is not None else 0.3
                width = tire.params.lattice.tread_width_m if tire is not None else 0.2
                self._log_wheel_shape(radius, width)
                self._wheel_logged = True
            pt, pp, pq = self._poses
            pt.append(t)
            pp.append(np.array(data.xpos[body_id], float))
            w, x, y, z = np.asarray(data.xquat[body_id], float)
            pq.append((x, y, z, w))
        if tire is not None:
            self._log_block(t, tire)
            if self.snapshot_dt is not None:
                if self._next_snapshot_t is None:
                    self._next_snapshot_t = t
                if t >= self._next_snapshot_t - 1e-12:
                    self.log_snapshot(t, tire)
                    self._next_snapshot_t += self.snapshot_dt * max(1, math.floor((t - self._next_snapshot_t)
                                                                                  / self.snapshot_dt) + 1)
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

    def log_snapshot(self, t: float, tire: Any, point: int | None = None) -> None:
        """The lattice (undeformed, deformed) and the footprint stresses at time t
        (and, in a sweep, at sweep point `point`; default: the count of snapshots so far)."""
        pos, u = tire.block_positions(), tire.body_displacement()
        dx = float(getattr(getattr(tire, "body", None), "dx_m", 0.0)) or None
        pitch = float(getattr(getattr(tire, "tread", None), "pitch_m", 0.0)) or None
        self.log_snapshot_arrays(t, pos[0], pos[1], u[0], u[1], tire.tread_snapshot(), point=point, dx_m=dx,
                                 pitch_m=pitch)

    def log_snapshot_file(self, path: str | os.PathLike, point: int | None = None, t: float | None = None) -> None:
        """A snapshot saved as an npz (x0, y0, ux, uy; optionally the tread columns x_m, y_m,
        stress_x_Pa, stress_y_Pa, pressure_Pa and t_s), e.g. a sweep's DIR/snapshot_<i>.npz."""
        with np.load(path) as z:
            a = {k: z[k] for k in z.files}
        tread = {k: a[k] for k in ("x_m", "y_m", "stress_x_Pa", "stress_y_Pa", "pressure_Pa") if k in a}
        if point is None:
            digits = "".join(c for c in Path(path).stem if c.isdigit())
            point = int(digits) if digits else None
        t = float(a.get("t_s", 0.0)) if t is None else t
        self.log_snapshot_arrays(t, a["x0"], a["y0"], a["ux"], a["uy"], tread if "x_m" in tread else None, point)

    def log_snapshot_arrays(self, t: float, x0, y0, ux, uy, tread: dict | None = None, point: int | None = None,
                            dx_m: float | None = None, pitch_m: float | None = None) -> None:
        """`log_snapshot` from arrays: block positions x0, y0 and displacement ux, uy (m,
        any equal shapes) and the `Tire.tread_snapshot()` dict (or None)."""
        rr, rec = self._rr, self.rec
        rec.set_time("sim_time", duration=float(t))
        if self.kind == "sweep":
            rec.set_time("point", sequence=int(point if point is not None else self._snapshots))
        self._snapshots += 1
        x0 = np.c_[np.ravel(x0), np.ravel(y0)]
        u = np.c_[np.ravel(ux), np.ravel(uy)]
        if dx_m is None:
            xs = np.unique(np.round(x0[:, 0], 9))
            dx_m = float(np.median(np.diff(xs))) if len(xs) > 1 else 0.02
        rec.log("lattice/undeformed", rr.Points2D(x0, radii=0.25 * dx_m))
        rec.log("lattice/deformed", rr.Points2D(x0 + self.magnification * u, radii=0.25 * dx_m))
        rec.log("lattice/max_body_displacement_m", rr.Scalars(float(np.max(np.hypot(u[:, 0], u[:, 1])))))
        if tread is not None:
            mag = np.hypot(tread["stress_x_Pa"], tread["stress_y_Pa"])
            if len(mag):
                self._stress_scale = max(self._stress_scale, float(mag.max()))
            pts = np.c_[tread["x_m"], tread["y_m"]]
            if pitch_m is None:
                xs = np.unique(np.round(pts[:, 0], 9))
                pitch_m = float(np.median(np.diff(xs))) if len(xs) > 1 else 0.005
            rec.log("footprint/stress", rr.Points2D(pts, colors=stress_colors(mag, self._stress_scale),
                                                    radii=0.45 * pitch_m))
            rec.log("footprint/stress_scale_Pa", rr.Scalars(self._stress_scale))
            rec.log("footprint/stress_Pa", rr.Scalars(float(mag.max()) if len(mag) else 0.0))
            if "pressure_Pa" in tread:
                p = tread["pressure_Pa"]
                rec.log("footprint/pressure_Pa", rr.Scalars(float(np.max(p)) if len(p) else 0.0))
        rec.reset_time()

    # -- sweeps ------------------------------------------------------------
    def log_curve(self, rows: list[dict]) -> None:
        """A sweep's points so far (curve.csv rows, in order); call it again with the
        grown list: new points are appended on ``point``, the strips replaced."""
        rr, rec = self._rr, self.rec
        rows = list(rows)
        new = rows[self._points_sent:]
        if new:
            keys = [k for k in new[0] if _is_number(new[0][k])]
            idx = np.arange(self._points_sent, len(rows))
            for k in keys:
                vals = np.array([float(r.get(k, math.nan)) for r in new])
                rec.send_columns(f"curve/{k}", indexes=[rr.TimeColumn("point", sequence=idx)],
                                 columns=rr.Scalars.columns(scalars=vals))
            self._points_sent = len(rows)
        for name, (xk, yk, gk) in _CURVES.items():
            if not rows or xk not in rows[0] or yk not in rows[0]:
                continue
            x = np.array([float(r[xk]) for r in rows])
            if len(x) < 2 or np.ptp(x) == 0:
                continue
            y = np.array([float(r[yk]) for r in rows])
            g = np.array([float(r.get(gk, 0.0)) for r in rows])
            strips, labels = [], []
            for gv in dict.fromkeys(g.tolist()):
                m = g == gv
                if m.sum() >= 2:
                    strips.append(np.c_[x[m], y[m]])
                    labels.append(f"{gk} = {gv:g}")
            if not strips:
                continue
            rec.log(f"curves/{name}", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
            rec.log(f"curves/{name}/line", rr.LineStrips2D(strips, labels=labels), static=True)
            rec.log(f"curves/{name}/points", rr.Points2D(np.c_[x, y], radii=0.004), static=True)
        self.flush()

    # -- checkpoints -------------------------------------------------------
    def flush(self) -> None:
        """Send what is buffered and flush the file: a checkpoint."""
        if self.closed:
            return
        rr, rec = self._rr, self.rec
        for prefix, buf in (("timeseries", self._series), ("tread_block", self._block)):
            for k, (ts, vs) in buf.items():
                if ts:
                    rec.send_columns(f"{prefix}/{k}", indexes=[rr.TimeColumn("sim_time", duration=np.array(ts))],
                                     columns=rr.Scalars.columns(scalars=np.array(vs)))
                    ts.clear()
                    vs.clear()
        pt, pp, pq = self._poses
        if pt:
            rec.send_columns("world/wheel", indexes=[rr.TimeColumn("sim_time", duration=np.array(pt))],
                             columns=rr.Transform3D.columns(translation=np.array(pp), quaternion=np.array(pq)))
            for a in self._poses:
                a.clear()
        self._buffered = 0
        rec.flush()

    def close(self) -> None:
        """Final checkpoint, then write the footer and close the file."""
        if self.closed:
            return
        self.flush()
        self.rec.disconnect()
        self.closed = True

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


def make_recorder(path: str | os.PathLike | None, kind: str = "vehicle", **options) -> Recorder:
    """`RerunRecorder(path)` when a path is given (e.g. from ``--rrd``), else a `NullRecorder`."""
    if path is None:
        return NullRecorder()
    return RerunRecorder(path, kind=kind, **options)
