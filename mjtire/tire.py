"""The tire: Persson's lattice body, tread columns and cold-hot friction.

`Tire` follows the three phases of a force element (Project Chrono's
ChTire): `synchronize(t, wheel)` takes the wheel's kinematics and load,
`advance(dt)` integrates the internal state in steps of the tire's own,
and `force` reads the result.  It knows nothing of MuJoCo (see
`mjtire.mujoco_element`) and keeps no module state: tires are independent.

Frames and signs (MODEL.md section 1): the wheel frame has x along the
heading, y to the left, z up.  `WheelState` gives the wheel centre's
velocity over the road in that frame and the spin; the rolling velocity is
v_R = omega * R_e.  `TireForce` is the force and moment that the tire
exerts on the rim, in the wheel frame: Fx < 0 when braking, Fy < 0 for a
positive slip angle, Mz (about the footprint centre, +z) > 0 when it turns
the heading towards the velocity.  mu_x = -Fx / Fz and mu_y = -Fy / Fz.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from . import tire_call as TC
from ._jit import entry_point, shared_entry
from ._records import record
from .footprint import footprint_geometry, probe_positions
from .friction import FrictionLaw
from .lattice import kernels as K
from .lattice.layout import body_layout, body_operator, column_attachment, tread_layout
from .lattice.modes import lowest_mode
from .parallel import run_calls
from .params import TireParams


class TireError(RuntimeError):
    """The simulation went wrong (non-finite state); the message says where and when."""


@record
class WheelState:
    """Kinematics and load of a wheel, in the wheel frame.

    vx_mps, vy_mps: velocity of the wheel centre over the road along the
    heading and to the left; omega_radps: spin (> 0 rolling forward);
    normal_load_N: F_N >= 0 (0: airborne); spin_radps: the wheel's angular
    velocity about the road normal (> 0 turning left; the yaw rate plus the
    part of the spin a camber tilts onto the normal): each footprint point
    (x, y) slips by spin (-y, x) on top of the centre's slip (turn slip,
    camber spin, the bore torque of a wheel steered at standstill).
    camber_rad: the wheel plane's inclination from the road normal, > 0 with
    its top leaning to the left (+y), the side towards which it then shifts
    the footprint's load (`FootprintParams.camber_load_transfer`); its
    spin's share, -omega sin(camber), belongs in spin_radps (MODEL.md
    section 9: omega_n = yaw rate - Omega sin camber).
    """

    vx_mps: float
    vy_mps: float = 0.0
    omega_radps: float = 0.0
    normal_load_N: float = 0.0
    spin_radps: float = 0.0
    camber_rad: float = 0.0


@record
class TireForce:
    """Mean force on the rim over the last advance (wheel frame, N and N m).

    fx_N, fy_N: from the rim springs (includes the tire's inertia);
    road_fx_N, road_fy_N: summed friction in the footprint; mz_Nm about the
    footprint centre; fz_N the normal load carried.
    """

    fx_N: float = 0.0
    fy_N: float = 0.0
    fz_N: float = 0.0
    mz_Nm: float = 0.0
    road_fx_N: float = 0.0
    road_fy_N: float = 0.0

    @property
    def mu_x(self) -> float:
        return -self.fx_N / self.fz_N if self.fz_N > 0 else 0.0

    @property
    def mu_y(self) -> float:
        return -self.fy_N / self.fz_N if self.fz_N > 0 else 0.0


@record
class Slip:
    """Slip quantities derived for output and control (never used inside the model).

    s = (v_x - v_R) / v_x (0 below 1 mm/s of travel): braking is s > 0 and a
    locked wheel s = 1 rolling forwards and backwards alike (dividing by |v_x|
    would flip the sign in reverse).  theta = atan2(v_y, |v_x|), in
    (-pi/2, pi/2]: theta > 0 when the wheel slides to its left, which gives
    mu_y > 0 (F_y < 0) in both directions of travel.
    """

    v_c_mps: float
    v_R_mps: float
    slip_velocity_x_mps: float
    slip_velocity_y_mps: float
    slip_ratio: float
    slip_angle_rad: float


@record
class SpinCoupling:
    """The wheel's spin dynamics, for `Tire.advance` to integrate with the tire.

    inertia_kgm2: the spin's effective inertia (the rim's, the tire's own
    mass is in the lattice); torque_Nm: every other torque on the spin over
    the step (brake, drive, bearing), > 0 spinning it forward.
    """

    inertia_kgm2: float
    torque_Nm: float = 0.0


@dataclass
class EnergyLedger:
    """Cumulative energies since reset (J).  rim_work is the work the rim did on the tire."""

    rim_work_J: float = 0.0
    friction_J: float = 0.0
    body_damping_J: float = 0.0


class Tire:
    """A Persson lattice tire.  See the module docstring for conventions."""

    N_SURFACE_PROBES = 16
    """Road-surface probes per tread row (see `set_road_surface`)."""

    LATERAL_ON_MPS = 1e-6
    """Sideways slip (m/s: vy, its change over the advance, the spin times the footprint's
    reach) from which the tire integrates its lateral state; once on, it stays on until
    `reset`.  Below it the lateral force is left at zero: C_alpha vy / vx, about 2 mN
    at 27 m/s.  A car's straight run has vy and yaw rates of round-off, 1e-24 to 1e-14
    m/s, which would otherwise turn on the lateral state from its first step (and 2.4
    times the tire's cost: both directions, and every tread row, where straight
    running mirrors half of them)."""

    MIRROR_ROUND_OFF = 1e-9
    """With the lateral state off, a spin about the road normal whose slip at the
    footprint's reach (m/s), and a camber (rad), below this count as none, so that
    a car's straight run (yaw rates of 1e-14 rad/s, load shifts of 1e-15 per m)
    keeps the mirrored rows (`TireParams.mirror_rows`).  What that leaves out is a
    slip of 1e-9 m/s, a load shift of 1e-9 across the width."""

    # Arrays that evolve (state) and the kernel's scratch space.
    _STATE = ("_call", "_bu", "_bv", "_tu", "_tv", "_tu1", "_tv1", "_r", "_nu", "_nu1", "_last", "_contact", "_load",
              "_stress", "_mirror_due", "_surface", "_road_ids", "_T_bin")
    _SCRATCH = ("_f_tread", "_f_int", "_rhs", "_dv", "_work", "_s_ub", "_s_vb", "_s_u", "_s_g", "_s_f", "_s_sch", "_out")

    def __init__(self, params: TireParams | None = None):
        self.params = p = params or TireParams()
        p.validate()
        lat, tr = p.lattice, p.tread
        self.friction = FrictionLaw.from_params(p.friction, p.footprint.pressure_Pa)
        self._T_grid: np.ndarray | None = None  # the T0 field's grid (enable_temperature_field)
        # The kernel's friction stacks built for a list of laws and a T0 grid, kept with the laws
        # (their ids are the key) and shared with this tire's copies, which never write them: a
        # car's four tires build a T0 field's 4 MB once.
        self._stacks: dict = {}
        self.set_surfaces([self.friction])
        # The kernel's table index per probe: road surface id * n_T + temperature bin.
        self._surface = np.zeros((p.lattice.ny_tread, self.N_SURFACE_PROBES), np.int64)
        self._road_ids = np.zeros_like(self._surface)
        self._T_bin = np.zeros_like(self._surface)
        self.footprint = footprint_geometry(p.footprint, lat)
        self.body = body_layout(lat)
        self.body_dt = p.body_dt_s
        self._op = body_operator(self.body, lat.nx, self.body_dt)
        self.tread = tread_layout(tr, lat, p.dt_s)
        self._att_i0, self._att_w = column_attachment(lat, tr)
        self.rolling_radius_m = lat.radius_m
        self.rotational_mode = lowest_mode(self.body, 0)
        self.lateral_mode = lowest_mode(self.body, 1)
        nx, ny, nt = lat.nx, lat.ny, lat.ny_tread
        nc, ns = nx * tr.columns_per_block, tr.n_slices
        self._bu = np.zeros((2, nx, ny))
        self._bv = np.zeros((2, nx, ny))
        # Tread slices: slice l of column k in row jt at [d, l, kernels.column_index(k, jt, nt, nc)].
        self._tu = np.zeros((2, ns, nc * nt))
        self._tv = np.zeros((2, ns, nc * nt))
        self._tu1 = np.zeros((2, ns, nc * nt))  # the previous step's, for BDF2
        self._tv1 = np.zeros((2, ns, nc * nt))
        self._r = np.zeros((nt, nc))
        self._nu = np.zeros((nt, nc))
        self._nu1 = np.zeros((nt, nc))  # the step before's, for the solve's guess
        self._last = np.full((nt, nc), -10, np.int64)
        self._contact = np.zeros((nt, nc), np.int8)
        self._load = np.zeros((nt, nc))
        self._stress = np.zeros((2, nt, nc))
        self._mirror_due = np.zeros(K.MIRROR_DUE_SIZE, np.int64)  # see `_complete_mirrors`
        # Scratch arrays for the kernel.
        self._f_tread = np.zeros((2, nx, ny))
        self._f_int = np.zeros((nx, ny))
        self._rhs = np.zeros((nx, ny))
        self._dv = np.zeros((nx, ny))
        self._work = np.zeros((nx, ny))
        # Per slot of the column window (column q from its start, row jt at column_index(q, jt, nt, nc)).
        self._s_ub = np.zeros((2, nc * nt))
        self._s_vb = np.zeros((2, nc * nt))
        self._s_u = np.zeros((2, ns, nc * nt))
        self._s_g = np.zeros((2, ns, nc * nt))
        self._s_f = np.zeros((2, nc * nt))
        self._s_sch = np.zeros(nc * nt, np.int64)  # each column's scheme this step (layout.SCHEMES)
        self._out = np.zeros(K.OUT_SIZE)
        self._tread_rows = self.body.tread_rows.astype(np.int64)
        self._mirror = p.mirror_rows and self._mirror_symmetric()
        # Everything a call changes besides the arrays above (`tire_call`), and its fixed numbers.
        self._call = np.zeros(TC.CALL_SIZE)
        self._consts = self._call_constants()
        self._probe_rows = None  # `surface_probe_x_m`'s (footprint, its rows' |centre|)
        self.reset()

    def _call_constants(self) -> np.ndarray:
        p, fp = self.params, self.footprint
        c = np.zeros(TC.CONST_SIZE)
        c[TC.P_BODY_DT], c[TC.P_BODY_SUBSTEPS], c[TC.P_DT] = self.body_dt, p.body_substeps, p.dt_s
        c[TC.P_RADIUS], c[TC.P_PRESSURE], c[TC.P_AREA_PER_L] = self.rolling_radius_m, fp.pressure_Pa, fp._area_per_L
        c[TC.P_TREAD_WIDTH], c[TC.P_PITCH] = p.lattice.tread_width_m, self.tread.pitch_m
        c[TC.P_DECAY_TIME], c[TC.P_TRAIL_DECAYS] = self.tread.decay_time_s, p.tread.trail_decay_times
        c[TC.P_CIRCUMFERENCE], c[TC.P_CAMBER_TRANSFER] = p.lattice.circumference_m, p.footprint.camber_load_transfer
        c[TC.P_RADIAL_STIFFNESS] = p.radial_stiffness_N_per_m
        c[TC.P_LATERAL_ON], c[TC.P_MIRROR_ROUND_OFF] = self.LATERAL_ON_MPS, self.MIRROR_ROUND_OFF
        c.setflags(write=False)
        return c

    def _mirror_symmetric(self) -> bool:
        """Whether tread row jt and row ny_tread - 1 - jt mirror each other: their
        footprint rows and body rows, and the body across its width (exactly)."""
        fp, b, rows = self.footprint, self.body, self._tread_rows
        ny = len(b.mass)

        def mirrored(a, axis=0):
            return np.array_equal(a, np.flip(a, axis))

        return (all(mirrored(a) for a in (fp.alpha, fp.centre, fp.cover, fp.profile, b.mass))
                and all(mirrored(a, 1) for a in (b.k_row, b.c_row, b.k_link, b.c_link))
                and np.array_equal(rows + rows[::-1], np.full(len(rows), ny - 1)))

    # -- state -----------------------------------------------------------
    def reset(self, t: float = 0.0) -> None:
        """Undeformed tire at rest, time t."""
        for k in self._STATE:
            getattr(self, k).fill(0)
        self._last.fill(-10)  # no column was integrated in the previous step
        if self._T_grid is not None:  # the T0 field restarts at the tire's own temperature
            self._T_bin.fill(self.temperature_bin(self.params.friction.temperature_C))
            self._surface[...] = self._T_bin
        self._call[TC.C_T] = t
        # Mirrored calls need a mirror-symmetric state: one integrated in full (a row on another
        # surface, a camber, a spin) leaves it asymmetric, and the tire integrates every row after.
        self._call[TC.C_MIRRORING] = self._mirror

    def _complete_mirrors(self) -> None:
        """Give the mirror rows their state: mirrored calls (`TireParams.mirror_rows`) leave
        that copy due until the next call that integrates every row.  Whatever reads the
        tread's arrays (not the body's, which every call completes) calls this first."""
        K.copy_due_mirrors(self._mirror_due, self._tu, self._tv, self._tu1, self._tv1, self._r, self._nu, self._nu1,
                           self._last, self._contact, self._load, self._stress)

    def get_state(self) -> dict:
        """A deep copy of everything that evolves (for logging, rewinding, forking)."""
        self._complete_mirrors()
        return {k: getattr(self, k).copy() for k in self._STATE}

    def set_state(self, state: dict) -> None:
        for k in self._STATE:
            getattr(self, k)[...] = state[k]

    def __getstate__(self) -> dict:
        # Without the kernel's bound groups and compiled entry (which does not pickle): the
        # next advance binds them anew, as `TireHeat` takes its entry anew.
        state = self.__dict__.copy()
        state["_kernel_groups"] = state["_advance_entry"] = None
        return state

    def copy(self) -> Tire:
        """An independent tire in the same state (shares only the immutable layout and the
        friction stacks it has built, `set_surfaces`)."""
        other = copy.copy(self)
        for k in self._STATE + self._SCRATCH:
            setattr(other, k, getattr(self, k).copy())
        other._kernel_groups = None
        return other

    # -- road surfaces ---------------------------------------------------
    def set_surfaces(self, laws) -> None:
        """The friction laws of the road surfaces the tire may meet; index 0 is
        the tire's own law (`self.friction`) and the default under every column."""
        laws = list(laws)
        if not laws:
            raise ValueError("set_surfaces needs at least one FrictionLaw")
        ref = laws[0]
        for law in laws:
            if law.table.shape != ref.table.shape or (law.log10v_min, law.dlog10v) != (ref.log10v_min, ref.dlog10v):
                raise ValueError("the surfaces' friction laws must share one log10 v grid (FrictionLaw.from_branches)")
        # Laws over pressure must share one ln p grid; a law independent of
        # pressure is repeated at each of its nodes.
        over_p = [law for law in laws if law.p_tables is not None]
        n_p = over_p[0].n_pressures if over_p else 1
        grid = (over_p[0].ln_p_min, over_p[0].dln_p, n_p) if over_p else (0.0, 1.0, 1)
        if any((law.ln_p_min, law.dln_p, law.n_pressures) != grid for law in over_p):
            raise ValueError("the surfaces' friction laws over pressure must share one pressure grid")
        self.surfaces = laws
        self._kernel_groups = None
        self._n_p, self._ln_p_min, self._dln_p = n_p, grid[0], grid[1]
        key = (tuple(map(id, laws)), None if self._T_grid is None else self._T_grid.tobytes())
        built = self._stacks.get(key)
        if built is None:
            while len(self._stacks) >= 4:  # the oldest go: a host may switch surfaces many times
                self._stacks.pop(next(iter(self._stacks)))
            built = self._stacks[key] = (tuple(laws), *self._stacked(laws, n_p))
        self._tables, self._kinks, self._r0s = built[1:]
        if hasattr(self, "_surface"):
            self._road_ids.fill(0)
            self._surface[...] = self._T_bin

    def _stacked(self, laws, n_p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kernel's (tables, kinks, r0s) of the road laws (`set_surfaces`), each as a
        family over the T0 grid when the field is on."""
        families = None
        if self._T_grid is not None:  # each road law as a family over the T0 grid
            _check_temperature_grid(laws, self._T_grid)
            families = [law.tables_at_temperatures(self._T_grid) for law in laws]
            if n_p > 1 or any(f is None for f in families):
                laws, families = [at_T for law in laws for at_T in law.at_temperatures(self._T_grid)], None
        if families is not None:  # the families' arrays as they are, not 300 laws' restacked
            def joined(i):  # one family's own array (no 4 MB copy), else all of them end to end
                return np.ascontiguousarray(families[0][i] if len(families) == 1 else
                                            np.concatenate([f[i] for f in families]))
            return joined(0), joined(1), np.concatenate([np.full(len(f[0]), f[2]) for f in families])
        if n_p == 1:
            return (np.ascontiguousarray(np.stack([law.table for law in laws])),
                    np.ascontiguousarray(np.stack([law.kink for law in laws])), np.array([law.r0_m for law in laws]))
        rep = lambda law, a, b: a if law.p_tables is not None else np.repeat(b[None], n_p, axis=0)  # noqa: E731
        return (np.ascontiguousarray(np.concatenate([rep(law, law.p_tables, law.table) for law in laws])),
                np.ascontiguousarray(np.concatenate([rep(law, law.p_kinks, law.kink) for law in laws])),
                np.concatenate([law.p_r0_m if law.p_tables is not None else np.full(n_p, law.r0_m) for law in laws]))

    # -- the background temperature field ---------------------------------
    @property
    def temperature_grid_C(self) -> np.ndarray | None:
        """The T0 grid (C) of the temperature field, None when it is off."""
        return None if self._T_grid is None else self._T_grid.copy()

    def enable_temperature_field(self, grid_C) -> None:
        """Let T0 vary per tread row and probe (`set_temperature_bins`): every road
        law becomes a family over `grid_C` (C, uniform, increasing), rebuilt from
        its branches (`FrictionLaw.at_temperature`).  The grid must lie within
        every surface's tabulated temperatures: outside them a table is only a
        generic WLF shift, which the tire refuses.  Bins start at the grid node
        nearest to the tire's own temperature_C."""
        grid = np.asarray(grid_C, dtype=float)
        if grid.ndim != 1 or len(grid) < 2 or np.any(np.diff(grid) <= 0) or not np.allclose(
                np.diff(grid), grid[1] - grid[0]):
            raise ValueError("the temperature grid must be uniform and increasing, with 2 nodes or more")
        _check_temperature_grid(self.surfaces, grid)
        self._T_grid = grid
        self._T_bin.fill(self.temperature_bin(self.params.friction.temperature_C))
        self.set_surfaces(self.surfaces)

    def temperature_bin(self, temperature_C):
        """Nearest node of the T0 grid (int, or an int array), clipped to the grid."""
        g = self._T_grid
        k = np.rint((np.asarray(temperature_C, dtype=float) - g[0]) / (g[1] - g[0])).astype(np.int64)
        return np.clip(k, 0, len(g) - 1)

    @property
    def temperature_bins(self) -> np.ndarray:
        """The T0 node under each probe of each tread row, (ny_tread, N_SURFACE_PROBES) (a copy)."""
        return self._T_bin.copy()

    def set_temperature_bins(self, bins) -> None:
        """T0 node (index into `temperature_grid_C`) under each probe of each tread row,
        (ny_tread, N_SURFACE_PROBES), for the coming advances."""
        if self._T_grid is None:
            raise ValueError("the temperature field is off (enable_temperature_field)")
        bins = np.asarray(bins)
        if bins.shape != self._T_bin.shape or bins.min() < 0 or bins.max() >= len(self._T_grid):
            raise ValueError(f"temperature bins must have shape {self._T_bin.shape} and lie in 0..{len(self._T_grid) - 1}")
        self._T_bin[...] = bins
        TC.surface_table_ids(self._road_ids, self._T_bin, len(self._T_grid), self._surface)

    def surface_probe_x_m(self, normal_load_N: float | None = None) -> np.ndarray:
        """Footprint x (m) of the road-surface probes of every row: N_SURFACE_PROBES
        equally spaced over the footprint and two pitches beyond each end."""
        load = float(self._call[TC.C_LOAD]) if normal_load_N is None else normal_load_N
        abs_centre, alpha, margin_m, index = self._probe_layout()
        x = np.empty(self.N_SURFACE_PROBES)
        probe_positions(abs_centre, alpha, self.footprint.length_scale_m(load), margin_m, index, x)
        return x

    def _probe_layout(self) -> tuple:
        """`probe_positions`'s arguments but the length scale: the rows' |centre| and
        half lengths per unit L, the margin beyond the ends (m) and the probes' index."""
        fp = self.footprint
        if self._probe_rows is None or self._probe_rows[0] is not fp:
            self._probe_rows = (fp, np.abs(fp.centre))
        return self._probe_rows[1], fp.alpha, 2.0 * self.tread.pitch_m, _PROBE_INDEX

    def _probe_bin_args(self) -> tuple:
        """`thermal.take_probe_bins`'s arguments from this tire: its per-call state (the
        load), the footprint's pressure and area per unit L, `_probe_layout`, and its
        road ids, T0 bins, T0 nodes and table ids (`set_temperature_bins`)."""
        fp = self.footprint
        return (self._call, float(fp.pressure_Pa), float(fp._area_per_L), *self._probe_layout(), self._road_ids,
                self._T_bin, len(self._T_grid), self._surface)

    def set_road_surface(self, ids) -> None:
        """Which surface (index into the `set_surfaces` list) lies under each probe
        of each tread row, (ny_tread, N_SURFACE_PROBES), for the coming advances.
        A column in contact feels the surface of its nearest probe: switching is
        per column, and a column keeps its slid distance (its rubber stays hot)
        when it slides onto another surface."""
        ids = np.asarray(ids)
        if ids.shape != self._surface.shape:
            raise ValueError(f"road surface ids must have shape {self._surface.shape}, got {ids.shape}")
        if ids.size and (ids.min() < 0 or ids.max() >= len(self.surfaces)):
            raise ValueError(f"road surface ids must lie in 0..{len(self.surfaces) - 1}")
        self._road_ids[...] = ids
        if self._T_grid is None:
            self._surface[...] = ids
        else:
            TC.surface_table_ids(self._road_ids, self._T_bin, len(self._T_grid), self._surface)

    # -- the three phases ------------------------------------------------
    def synchronize(self, t: float, wheel: WheelState) -> None:
        """Take the wheel's kinematics and load for the coming advance."""
        fin = math.isfinite
        if not (fin(wheel.vx_mps) and fin(wheel.vy_mps) and fin(wheel.omega_radps) and fin(wheel.normal_load_N)
                and fin(wheel.spin_radps) and fin(wheel.camber_rad)):
            raise TireError(f"non-finite wheel state at t = {t:.6f} s: {wheel}")
        self._call[TC.C_VX:TC.C_CAMBER + 1] = (wheel.vx_mps, wheel.vy_mps, wheel.omega_radps, wheel.normal_load_N,
                                               wheel.spin_radps, wheel.camber_rad)

    @property
    def slip(self) -> Slip:
        vx, vy, omega = self._call[TC.C_VX:TC.C_OMEGA + 1].tolist()
        v_R = omega * self.rolling_radius_m
        vsx = vx - v_R
        ratio = vsx / vx if abs(vx) > 1e-3 else 0.0
        angle = math.atan2(vy, abs(vx)) if abs(vx) + abs(vy) > 1e-3 else 0.0
        return Slip(math.hypot(vx, vy), v_R, vsx, vy, ratio, angle)

    def advance(self, dt: float, spin: SpinCoupling | None = None) -> TireForce:
        """Integrate over dt (s) in body steps; a fraction of a step is carried over.

        The force is the mean over the body steps taken.  The tire's
        inertia sees the wheel's accelerations since the previous advance.
        Without `spin` the wheel's spin is held at the synchronized value;
        with it the spin is integrated together with the tire in body steps
        (see `SpinCoupling`), and `omega_end_radps` is where it ends.  A host
        that integrates the spin itself with the mean torque -R_e fx_N plus
        the same other torques lands on the same spin.
        """
        args = self._call_args(dt, spin)
        self._entry(args)(*args)
        self._check_call(dt)
        return self.force

    def _call_args(self, dt: float, spin: SpinCoupling | None) -> tuple:
        """`tire_call.advance_call`'s arguments for an advance by dt, of the types that
        `_advance_entry` was taken for (the scalars as floats)."""
        layout, tables = self._kernel_groups or self._bind_kernel_groups()
        if spin is None:
            return self._call, self._consts, float(dt), False, 0.0, 0.0, layout, tables, self._out
        return (self._call, self._consts, float(dt), True, float(spin.inertia_kgm2), float(spin.torque_Nm),
                layout, tables, self._out)

    def _bind_kernel_groups(self) -> tuple[tuple, tuple]:
        """The kernel's arguments that stay between calls: the state and scratch arrays and
        the layout, then the friction tables (rebound by `set_surfaces` and `copy`).  The
        compiled entry for them is taken anew at the next `advance` (`_entry`)."""
        fl, tl, op, b, fp = self.friction, self.tread, self._op, self.body, self.footprint
        layout = (self._bu, self._bv, b.mass, b.k_row, b.c_row, b.k_link, b.c_link,
                  op.P, op.cyc_c, op.cyc_inv, op.cyc_q, op.cyc_fac, op.cyc_v_last, op.n_even,
                  self._f_tread, self._f_int, self._rhs, self._dv, self._work,
                  self._tu, self._tv, self._tu1, self._tv1, self._r, self._nu, self._nu1, self._last, self._contact,
                  self._load, self._stress, self._mirror_due,
                  self._s_ub, self._s_vb, self._s_u, self._s_g, self._s_f, self._s_sch,
                  tl.mass, tl.k, tl.c, tl.beta, tl.sub, tl.fac_c, tl.fac_inv, tl.green,
                  self._att_i0, self._att_w, self._tread_rows, fp.row_y_m,
                  fp.alpha, fp.centre, fp.cover, fp.profile)
        tables = (self._tables, fl.log10v_min, fl.dlog10v, self._r0s, self._kinks, self._surface,
                  self._n_p, self._ln_p_min, self._dln_p,
                  tl.pitch_m, b.dx_m, tl.area_m2)
        self._kernel_groups = (layout, tables)
        self._advance_entry = None  # taken at the first advance: a tire in a MuJoCo element never takes it
        return self._kernel_groups

    def _entry(self, args: tuple):
        """`tire_call.advance_call`'s compiled entry for `_call_args`' arguments."""
        if self._advance_entry is None:
            self._advance_entry = entry_point(TC.advance_call, args)
        return self._advance_entry

    def _check_call(self, dt: float) -> None:
        """TireError (where and when) or ValueError for what the last call, by dt, left in
        call[C_CODE]."""
        code = self._call[TC.C_CODE]
        if code == TC.CALL_OK:
            return
        if code == TC.CALL_BAD_DT:
            raise ValueError(f"dt must be a non-negative number, got {dt}")
        if code == TC.CALL_FORCE_NON_FINITE:
            raise TireError(f"tire force went non-finite at t = {self.t:.6f} s (wheel {self.wheel})")
        out = self._out
        step_in_call = int(out[K.OUT_ERR_SUBSTEP]) - self._step
        t_fail = self.t + step_in_call * self.params.dt_s
        if out[K.OUT_ERROR] == K.ERR_FRICTION:
            where = f"tread row {int(out[K.OUT_ERR_ROW])}, column {int(out[K.OUT_ERR_COL])} (friction solve)"
        elif out[K.OUT_ERROR] == K.ERR_SPIN:
            where = "the wheel's spin (integrated with the tire: SpinCoupling)"
        else:
            where = f"body lattice, {'xy'[int(out[K.OUT_ERR_ROW])]} direction"
        raise TireError(f"simulation went non-finite at t = {t_fail:.6f} s in {where}; wheel state {self.wheel}")

    # -- the per-call state (`tire_call`'s C_* slots) ----------------------
    @property
    def t(self) -> float:
        """The tire's time (s): where its last body step ended."""
        return float(self._call[TC.C_T])

    @property
    def wheel(self) -> WheelState:
        """The synchronized wheel state."""
        return WheelState(*self._call[TC.C_VX:TC.C_CAMBER + 1].tolist())

    @property
    def force(self) -> TireForce:
        """The mean force on the rim over the last advance that took a body step."""
        return TireForce(*self._call[TC.C_FX:TC.C_ROAD_FY + 1].tolist())

    @property
    def omega_radps(self) -> float:
        """The synchronized spin, `wheel.omega_radps` without building the WheelState."""
        return float(self._call[TC.C_OMEGA])

    @property
    def energy(self) -> EnergyLedger:
        """The energies since reset (a snapshot)."""
        return EnergyLedger(*self._call[TC.C_RIM_WORK:TC.C_DAMPING_WORK + 1].tolist())

    @property
    def heat_work_J(self) -> tuple[float, float]:
        """(`energy.friction_J`, `energy.body_damping_J`), the heat's two sources, without
        building the EnergyLedger."""
        friction_J, damping_J = self._call[TC.C_FRICTION_WORK:TC.C_DAMPING_WORK + 1].tolist()
        return friction_J, damping_J

    @property
    def omega_end_radps(self) -> float:
        """The spin at the end of the last advance with `SpinCoupling` (rad/s)."""
        return float(self._call[TC.C_OMEGA_END])

    @property
    def contact_columns(self) -> float:
        """Tread columns in contact over the last advance, the mean over its tread steps."""
        return float(self._call[TC.C_CONTACT_COLUMNS])

    @property
    def sliding_fraction(self) -> float:
        """The share of them sliding faster than 1 mm/s over the last advance."""
        return float(self._call[TC.C_SLIDING_FRACTION])

    @property
    def _step(self) -> int:
        return int(self._call[TC.C_STEP])

    @property
    def _roll(self) -> float:
        return float(self._call[TC.C_ROLL])

    @property
    def _lateral(self) -> bool:
        """Whether the lateral state is integrated (see LATERAL_ON_MPS)."""
        return bool(self._call[TC.C_LATERAL])

    @_lateral.setter
    def _lateral(self, on: bool) -> None:
        self._call[TC.C_LATERAL] = on

    @property
    def _mirroring(self) -> bool:
        """Whether calls may integrate half the rows (`TireParams.mirror_rows`)."""
        return bool(self._call[TC.C_MIRRORING])

    # -- inspection ------------------------------------------------------
    def body_displacement(self) -> np.ndarray:
        """(2, Nx, Ny) copy of the body blocks' displacement from rest (m), rim frame."""
        return self._bu.copy()

    def max_body_displacement_m(self) -> float:
        return float(np.max(np.hypot(self._bu[0], self._bu[1])))

    def block_positions(self) -> np.ndarray:
        """(2, Nx, Ny) undeformed positions in footprint coordinates (m): x along
        the heading (0 at the footprint centre, periodic), y across the sheet."""
        lat = self.params.lattice
        dx = self.body.dx_m
        x = np.arange(lat.nx) * dx - self._roll
        x = (x + 0.5 * lat.circumference_m) % lat.circumference_m - 0.5 * lat.circumference_m
        dy = self.body.dy_row_m
        y = np.cumsum(dy) - 0.5 * dy
        y = y - 0.5 * (y[0] + y[-1])
        return np.stack(np.broadcast_arrays(x[:, None], y[None, :]))

    def tread_snapshot(self) -> dict[str, np.ndarray]:
        """Columns in contact: positions x, y (m), friction stress (Pa, force on the
        tread), normal pressure (Pa), slid distance (m) and sliding speed (m/s)."""
        self._complete_mirrors()
        mask = self._contact.astype(bool) & (self._last == self._step)
        jt, k = np.nonzero(mask)
        return {"x_m": self.column_x_m(k), "y_m": self.footprint.row_y_m[jt], "row": jt, "column": k,
                "stress_x_Pa": self._stress[0, jt, k], "stress_y_Pa": self._stress[1, jt, k],
                "pressure_Pa": self._load[jt, k] / self.tread.area_m2, "slid_m": self._r[jt, k],
                "sliding_speed_mps": self._nu[jt, k]}

    def column_x_m(self, columns=None) -> np.ndarray:
        """Footprint x (m, > 0 ahead of the centre) of tread columns (default: all)."""
        k = np.arange(self._r.shape[1]) if columns is None else np.asarray(columns)
        C = self.params.lattice.circumference_m
        x = (k + 0.5) * self.tread.pitch_m - 0.5 * self.body.dx_m - self._roll
        return (x + 0.5 * C) % C - 0.5 * C

    def column_ahead(self, row: int | None = None) -> tuple[int, int]:
        """(row, column) of the tread column next to enter the footprint when
        rolling forward: wholly ahead of the leading edge, in `row` (default
        the middle tread row)."""
        row = self.params.lattice.ny_tread // 2 if row is None else row
        lead = float(np.max(self.footprint.half_lengths_m(self.wheel.normal_load_N))) + self.tread.pitch_m
        x = self.column_x_m()
        ahead = np.nonzero(x > lead)[0]
        return row, int(ahead[np.argmin(x[ahead])]) if len(ahead) else int(np.argmax(x))

    def column_state(self, row: int, column: int) -> dict[str, float]:
        """One tread column: footprint x (m), the shear stress in its bottom layer
        (Pa; equals the friction stress while it grips, and shows its ringing
        after it leaves the footprint), slid distance (m), in contact."""
        self._complete_mirrors()
        x = self.column_x_m(column)
        live = self._last[row, column] == self._step
        shear = [0.0, 0.0]
        ns = self.params.tread.n_slices
        if live:
            i = K.column_index(column, row, *self._r.shape)
            for d in range(2):
                if ns >= 2:
                    u, v = self._tu[d, -2:, i], self._tv[d, -2:, i]
                    f = self.tread.k[-1] * (u[1] - u[0]) + self.tread.c[-1] * (v[1] - v[0])
                    shear[d] = float(f / self.tread.area_m2)
                else:
                    shear[d] = float(self._stress[d, row, column])
        return {"x_m": float(x), "stress_x_Pa": shear[0], "stress_y_Pa": shear[1],
                "slid_m": float(self._r[row, column]) if live else 0.0,
                "in_contact": bool(live and self._contact[row, column])}


_PROBE_INDEX = np.arange(Tire.N_SURFACE_PROBES, dtype=float)  # surface_probe_x_m's
_PROBE_INDEX.setflags(write=False)


def _check_temperature_grid(laws, grid: np.ndarray) -> None:
    """Every law's branches must tabulate the whole T0 grid (no WLF extrapolation)."""
    for i, law in enumerate(laws):
        rng = law.temperature_range_C()
        if rng is None or grid[0] < rng[0] - 1e-9 or grid[-1] > rng[1] + 1e-9:
            raise ValueError(f"surface {i}: the temperature grid {grid[0]:g}..{grid[-1]:g} C lies outside its "
                             f"branches' temperatures {'none' if rng is None else f'{rng[0]:g}..{rng[1]:g} C'}")


def advance_tires(tires, dt: float, spins=None, executor=None) -> list[TireForce]:
    """Advance independent tires by dt each (`Tire.advance`), their kernels
    concurrently on `executor` (a `mjtire.parallel.KernelPool`, or e.g. a
    ThreadPoolExecutor, whose workers the calling thread joins: the kernels
    release the GIL) or one after the other without it.  The tires share nothing, so
    the results are bit-identical to advancing them one by one, whatever the
    number of threads."""
    spins = [None] * len(tires) if spins is None else list(spins)
    if executor is None or len(tires) < 2:
        return [t.advance(dt, s) for t, s in zip(tires, spins)]
    calls = [t._call_args(dt, s) for t, s in zip(tires, spins)]
    run_calls(shared_entry([t._entry(a) for t, a in zip(tires, calls)], TC.advance_call), calls, executor)
    for t in tires:
        t._check_call(dt)
    return [t.force for t in tires]
