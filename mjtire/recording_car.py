"""Rerun recordings of car runs (`mjtire run scenarios/car_*.toml --rrd FILE`).

`CarRecorder` is a `RerunRecorder` for a `mjtire.maneuvers.Car`: the runner
calls `bind(car)` once, before the loop, then `log_step(t, row, data)` at
every output step and `close()` at the end (the loop does).  What it logs
(time line ``sim_time``):

- ``timeseries/<column>``: every column of the car's timeseries.csv
  (`maneuvers.car_columns()`), values exactly those of the row.
- ``world/car``: the chassis pose (``data.xpos``/``xquat`` of the free
  body), its boxes (the model's box geoms plus a cabin, darker, towards the
  rear: the car's front is the longer bonnet) under ``world/car/body``;
  ``world/wheels/<w>``: each wheel body's pose (steer and spin: the orange
  spoke turns with the wheel), tire, rim and spokes;
  ``world/forces``: the four tires' forces on the wheels as arrows at their
  contact points (`force_scale_m_per_N`, colour per wheel);
  ``world/path``: the CG's path over the run (static, at close);
  ``world/road`` with a 5 m grid; ``world/gates``: the ISO 3888-1 lane
  sections of a double lane change.
- ``footprint/<w>/pressure``, ``footprint/<w>/shear`` (kPa) as images per
  wheel, as in `mjtire.recording`, every `snapshot_dt` (default 50 ms).
- with the heat on: ``thermal/ring_<w>``, each wheel's tread ring surface
  temperature (C) unrolled around its circumference, footprint at x = 0, the
  four strips fl, fr, rl, rr from the top on one colour scale per snapshot
  (`mjtire.recording_heat`); ``thermal/<w>_surface_C`` (the ring's mean).

The blueprint (built at close from the contents): the 3D view following
the car, the four footprints, and the plots (speeds, yaw rate,
accelerations, steer and sideslip, then per-wheel slip, slip angle, Fx,
Fy, Fz, brake and drive torque, Mz; a plot whose series are all zero to
round-off is left out).

Wheel colours: fl blue, fr orange, rl green, rr red.  Signs are those of
timeseries.csv (ISO 8855, `mjtire.maneuvers`).
"""

from __future__ import annotations

import math
import os
from typing import Any

import mujoco
import numpy as np

from .recording import RerunRecorder, roundoff_scale
from .recording_images import is_roundoff

__all__ = ["CarRecorder", "CAR_VIEWS", "WHEEL_COLORS"]

WHEELS = ("fl", "fr", "rl", "rr")
CAR_HEAT_VIEW = "tread surface temperature (C) around each ring: fl, fr, rl, rr from the top; footprints at 0"
WHEEL_COLORS = {"fl": [31, 119, 180], "fr": [255, 127, 14], "rl": [44, 160, 44], "rr": [214, 39, 40]}

#: Plots of a car run: (name, columns; "w_" stands for each wheel), in rows of two.
CAR_VIEWS = (
    ("speed (m/s): v black, v_x blue, v_y red", ("v_mps", "vx_mps", "vy_mps")),
    ("yaw rate (rad/s)", ("yaw_rate_radps",)),
    ("acceleration (m/s^2): a_x blue, a_y red", ("ax_mps2", "ay_mps2")),
    ("steer (road wheel) purple, sideslip brown (deg)", ("steer_deg", "sideslip_deg")),
    ("slip ratio, per wheel", ("w_slip",)),
    ("slip angle (deg), per wheel", ("w_slip_angle_deg",)),
    ("Fx (N), per wheel", ("w_Fx_N",)),
    ("Fy (N), per wheel", ("w_Fy_N",)),
    ("Fz, wheel load (N), per wheel", ("w_Fz_N",)),
    ("brake torque (N m), per wheel", ("w_brake_torque_Nm",)),
    ("drive torque (N m), per wheel", ("w_drive_torque_Nm",)),
    ("aligning moment Mz (N m), per wheel", ("w_Mz_Nm",)),
)
CAR_3D_VIEW = "car; wheels fl blue, fr orange, rl green, rr red (arrows: tire forces; yellow: path)"
_BODY_COLORS = {"v_mps": [40, 40, 40], "vx_mps": [31, 119, 180], "vy_mps": [214, 39, 40], "ax_mps2": [31, 119, 180],
                "ay_mps2": [214, 39, 40], "steer_deg": [148, 103, 189], "sideslip_deg": [140, 86, 75],
                "yaw_rate_radps": [23, 190, 207]}


def _columns(cols) -> list[str]:
    return [c.replace("w_", f"{w}_", 1) for c in cols for w in WHEELS] if any(c.startswith("w_") for c in cols) \
        else list(cols)


class CarRecorder(RerunRecorder):
    """A Rerun recording of a car run (module docstring); `path` and options as `RerunRecorder`."""

    kinds = ("car",)

    def __init__(self, path: str | os.PathLike, application_id: str = "mjtire", kind: str = "car", *,
                 snapshot_dt: float | None = 0.05, checkpoint_s: float = 1.0, **options):
        super().__init__(path, application_id, kind, snapshot_dt=snapshot_dt, checkpoint_s=checkpoint_s, **options)
        self.car = None
        self._bodies: dict[str, int] = {}
        self._body_poses: dict[str, tuple[list, list]] = {}
        self._pose_t: list[float] = []
        self._force: tuple[list, list] = ([], [])
        self._path: list[tuple[float, float]] = []
        self._lim = [math.inf, -math.inf, math.inf, -math.inf]

    def _log_static(self):
        rr, rec = self._rr, self.rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for _, cols in CAR_VIEWS:
            for c in _columns(cols):
                w = c.split("_", 1)[0]
                color = WHEEL_COLORS.get(w, _BODY_COLORS.get(c, [80, 80, 80]))
                rec.log(f"timeseries/{c}", rr.SeriesLines(names=[c], colors=[color]), static=True)

    # -- setup ---------------------------------------------------------------
    def bind(self, car) -> None:
        """The car whose bodies and tires are logged (a `mjtire.maneuvers.Car`)."""
        self.car = car
        m = car.model
        self._bodies = {"car": int(car.body), **{w: int(car.tires[w].body_id) for w in WHEELS}}
        self._body_poses = {k: ([], []) for k in self._bodies}
        self._log_car_body(m, car.body)
        for w in WHEELS:
            el = car.tires[w]
            ax = np.asarray(m.jnt_axis[el.joint_id], float)
            self.wheel_axis = ax / np.linalg.norm(ax) if np.linalg.norm(ax) > 0 else np.array([0.0, 1.0, 0.0])
            self._log_wheel_shape(f"world/wheels/{w}", el.tire.rolling_radius_m, el.tire.params.lattice.tread_width_m)
        self._radius = float(car.radius_m)
        self._wheel_logged = True

    def _log_car_body(self, m, body: int) -> None:
        """The chassis's box geoms in its frame, and a cabin box over its rear part."""
        rr = self._rr
        centers, halves, quats, colors = [], [], [], []
        for g in range(m.ngeom):
            if m.geom_bodyid[g] == body and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
                centers.append(m.geom_pos[g].tolist())
                halves.append(m.geom_size[g].tolist())
                w, x, y, z = m.geom_quat[g]
                quats.append([x, y, z, w])
                colors.append((255 * m.geom_rgba[g, :3]).round().astype(int).tolist())
        if not centers:  # no box: one from the wheel positions
            pos = np.array([m.body_pos[self._bodies[w]] for w in WHEELS])
            centers.append([float(pos[:, 0].mean()), 0.0, 0.45])
            halves.append([0.5 * float(np.ptp(pos[:, 0])) + 0.8, 0.5 * float(np.ptp(pos[:, 1])) + 0.1, 0.25])
            quats.append([0.0, 0.0, 0.0, 1.0])
            colors.append([150, 150, 175])
        c, h = np.array(centers[0]), np.array(halves[0])
        centers.append([c[0] - 0.25 * h[0], c[1], c[2] + h[2] + 0.22])
        halves.append([0.45 * h[0], 0.9 * h[1], 0.22])
        quats.append([0.0, 0.0, 0.0, 1.0])
        colors.append([70, 80, 100])
        self.rec.log("world/car/body", rr.Boxes3D(centers=centers, half_sizes=halves, quaternions=quats, colors=colors,
                                                  fill_mode="solid"), static=True)
        self.rec.log("world/car", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)

    # -- steps -----------------------------------------------------------------
    def log_step(self, t: float, row: dict, data: Any = None, element: Any = None) -> None:
        """One output step: every column as a scalar; poses, forces, path and footprints
        when bound to a car."""
        t = float(t)
        self._add_series(t, row)
        car = self.car
        if car is not None:
            d = car.data if data is None else data
            self._pose_t.append(t)
            for k, b in self._bodies.items():
                pp, pq = self._body_poses[k]
                pp.append(np.array(d.xpos[b], float))
                w, x, y, z = d.xquat[b]
                pq.append((x, y, z, w))
            o, v = self._force
            for w in WHEELS:
                last = car.tires[w].last
                if last is None:
                    o.append(np.zeros(3))
                    v.append(np.zeros(3))
                else:
                    o.append(np.asarray(last.kinematics.contact_m, float))
                    v.append(self.force_scale * np.asarray(last.force_world_N, float))
            x, y = float(row.get("x_m", d.xpos[car.body][0])), float(row.get("y_m", d.xpos[car.body][1]))
            self._path.append((x, y))
            self._lim = [min(self._lim[0], x), max(self._lim[1], x), min(self._lim[2], y), max(self._lim[3], y)]
            if self.snapshot_dt is not None:
                if self._next_snapshot_t is None:
                    self._next_snapshot_t = t
                if t >= self._next_snapshot_t - 1e-12:
                    self._log_footprints(t)
                    self._next_snapshot_t += self.snapshot_dt * max(1, math.floor((t - self._next_snapshot_t)
                                                                                  / self.snapshot_dt) + 1)
        self._step_done(t)

    def _log_footprints(self, t: float) -> None:
        self._set_times({"sim_time": t})
        for w in WHEELS:
            tire = self.car.tires[w].tire
            snap = tire.tread_snapshot()
            if len(snap["x_m"]):
                self._log_footprint(f"footprint/{w}", snap, float(tire.tread.pitch_m), tire.footprint.row_y_m)
        heat = {w: h for w, h in (getattr(self.car, "heat", None) or {}).items() if h is not None}
        if heat:
            self._log_rings(heat)
        self.rec.reset_time()

    def _log_rings(self, heat: dict) -> None:
        """The four rings' surface strips, stacked, on one colour scale (at the snapshot's time)."""
        import dataclasses

        from .recording_heat import ring_picture, temperature_scale

        lo, hi = temperature_scale(*[h.ring.surface_C for h in heat.values()])
        y = 0.0
        for w in WHEELS:
            if w not in heat:
                continue
            pic = ring_picture(heat[w], self.car.tires[w].tire, lo, hi)
            pic = dataclasses.replace(pic, name=f"ring_{w}", origin_m=(pic.origin_m[0], pic.origin_m[1] + y))
            y += 3.0 * pic.size_m[1]  # room for each strip's colour-bar labels (the wheel's name)
            self._log_picture("thermal", pic)
            self._scalar(f"thermal/{w}_surface_C", float(heat[w].ring.surface_C.mean()))
        self._has.add("thermal")

    def _flush_more(self) -> None:
        rr, rec = self._rr, self.rec
        if not self._pose_t:
            return
        idx = [rr.TimeColumn("sim_time", duration=np.array(self._pose_t))]
        for k, (pp, pq) in self._body_poses.items():
            e = "world/car" if k == "car" else f"world/wheels/{k}"
            rec.send_columns(e, indexes=idx, columns=rr.Transform3D.columns(translation=np.array(pp),
                                                                           quaternion=np.array(pq)))
            pp.clear()
            pq.clear()
        o, v = self._force
        n = len(self._pose_t)
        cols = rr.Arrows3D.columns(origins=np.array(o), vectors=np.array(v)).partition([len(WHEELS)] * n)
        rec.send_columns("world/forces", indexes=idx, columns=cols)
        if "world/forces" not in self._has:
            rec.log("world/forces", rr.Arrows3D.from_fields(colors=[WHEEL_COLORS[w] for w in WHEELS], radii=0.03),
                    static=True)
            self._has.add("world/forces")
        o.clear()
        v.clear()
        self._pose_t.clear()

    def _finish(self) -> None:
        """The road under the run, its grid, the path and a double lane change's gates (static)."""
        rr, rec = self._rr, self.rec
        if not self._path:
            return
        x0, x1, y0, y1 = self._lim
        x0, x1, y0, y1 = x0 - 15.0, x1 + 15.0, y0 - 8.0, y1 + 8.0
        rec.log("world/road", rr.Boxes3D(centers=[[0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.01]],
                                         half_sizes=[[0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.01]],
                                         colors=[[105, 105, 110]], fill_mode="solid"), static=True)
        gx = np.arange(5.0 * math.floor(x0 / 5), x1, 5.0)
        gy = np.arange(5.0 * math.floor(y0 / 5), y1, 5.0)
        grid = [[[x, y0, 0.002], [x, y1, 0.002]] for x in gx] + [[[x0, y, 0.002], [x1, y, 0.002]] for y in gy]
        rec.log("world/road/grid", rr.LineStrips3D(grid, colors=[[150, 150, 155]], radii=0.02), static=True)
        path = np.array(self._path)
        rec.log("world/path", rr.LineStrips3D([np.c_[path, np.full(len(path), 0.01)]], colors=[[250, 220, 40]],
                                              radii=0.05), static=True)
        self._has.add("world/path")
        st = self.car.setup.steer if self.car is not None else {}
        if st.get("kind") == "path" and st.get("path") == "double_lane_change":
            from .maneuvers import dlc_gates

            lines = []
            for xa, xb, yl, yr in dlc_gates(self.car.car_width_m):
                lines += [[[xa, yl, 0.02], [xb, yl, 0.02]], [[xa, yr, 0.02], [xb, yr, 0.02]]]
            rec.log("world/gates", rr.LineStrips3D(lines, colors=[[255, 120, 0]], radii=0.08), static=True)

    # -- blueprint ---------------------------------------------------------------
    def views(self) -> list[tuple[str, str, list[str]]]:
        fz = max([self._max_abs.get(f"timeseries/{w}_Fz_N", 0.0) for w in WHEELS] + [1.0])
        out: list[tuple[str, str, list[str]]] = []
        if self._wheel_logged and self._pose_t is not None and "world/forces" in self._has:
            out.append((CAR_3D_VIEW, "3d",
                        ["world/car", "world/car/body", "world/forces"] + [f"world/wheels/{w}" for w in WHEELS]))
        for w in WHEELS:
            if f"footprint/{w}" in self._has:
                out.append((f"footprint {w}: p, |sigma|, sliding (orange)", "2d",
                            [f"footprint/{w}/pressure/image", f"footprint/{w}/shear/image",
                             f"footprint/{w}/sliding/image"]))
        if "thermal" in self._has:
            out.append((CAR_HEAT_VIEW, "2d", [f"thermal/ring_{w}/image" for w in WHEELS
                                             if f"thermal/ring_{w}_labels" in self._has]))
            out.append(("tread surface temperature (C), ring mean, per wheel", "series",
                        [f"thermal/{w}_surface_C" for w in WHEELS if f"thermal/ring_{w}_labels" in self._has]))
        for name, cols in CAR_VIEWS:
            ents = []
            for c in _columns(cols):
                e = f"timeseries/{c}"
                if e in self._max_abs and not is_roundoff([self._max_abs[e]], roundoff_scale(c, fz)):
                    ents.append(e)
            if ents:
                out.append((name, "series", ents))
        return out

    def _blueprint(self):
        import rerun.blueprint as rrb

        views = self.views()
        # No legends: they cover four-wheel curves; the view names say the colours.
        plots = [self._series_view(n, e, None, legend=False) for n, k, e in views if k == "series"]
        rows = [rrb.Horizontal(*plots[i:i + 2]) for i in range(0, len(plots), 2)]
        left = []
        threed = [v for v in views if v[1] == "3d"]
        if threed:
            eye = rrb.EyeControls3D(kind="Orbital", position=[-6.0, -4.8, 2.6], look_target=[0.4, 0.0, 0.2],
                                    eye_up=[0.0, 0.0, 1.0])
            left.append(rrb.Spatial3DView(origin="/world/car", contents="/world/**", name=threed[0][0],
                                          eye_controls=eye, line_grid=rrb.LineGrid3D(visible=False)))
        feet = []
        for n, k, e in views:
            if k == "2d":
                root = e[0].rsplit("/", 2)[0]
                b = self._bounds.get(root)
                vb = rrb.VisualBounds2D(x_range=b[:2], y_range=b[2:]) if b is not None else None
                feet.append(rrb.Spatial2DView(origin="/" + root, name=n, visual_bounds=vb))
        if feet:
            left.append(rrb.Grid(*feet, grid_columns=2))
        parts = []
        if left:
            parts.append(rrb.Vertical(*left, row_shares=[1, 1][:len(left)]))
        if rows:
            parts.append(rrb.Vertical(*rows))
        return rrb.Blueprint(rrb.Horizontal(*parts, column_shares=[1, 1][:len(parts)]) if parts else
                             rrb.TextDocumentView(origin="/"), *self._panels("sim_time"))
