"""The tire's heat: a rolling ring of tread temperatures, a carcass and the inflation gas.

The tread is a ring of `n_cells` circumferential cells per tread row, each
with a surface layer (thickness h_s) over a bulk layer (h_b); the ring turns
with the wheel, so heat put in at the footprint travels round and cools
before it comes back.  Under the ring lies one carcass node, inside it the
gas (optional).  Temperatures in deg C, powers in W, energies in J.

Heat sources
    friction: the power of the tread's sliding friction, per tread row, put
    into the surface cells under the footprint.  Only the rubber's share
    beta = e_rubber / (e_rubber + e_road) enters (Blok's partition between
    two semi-infinite bodies meeting at a heat source; e = sqrt(k rho c) is
    the effusivity); the rest goes into the road.
    hysteresis: the body's damping power, put into the bulk cells under the
    footprint (where the tread is deformed).

Heat losses
    air: convection from the surface cells outside the footprint,
    h_air(v) = h_free + c_forced v^0.8 (a turbulent flat plate, Nu = 0.037
    Re^0.8 Pr^1/3 over 1 m of tread: 7.3 W/(m^2 K) per (m/s)^0.8; Incropera
    and DeWitt, "Fundamentals of Heat and Mass Transfer", eq. 7.38), and
    from the carcass through the sidewalls at the same h_air.
    road: conduction from the surface cells under the footprint,
    h_road = phi (2 / sqrt(pi)) e_eff / sqrt(t_c), the mean flux of two
    semi-infinite bodies in contact for the time t_c = footprint length / v
    (e_eff = e_r e_road / (e_r + e_road)); phi is the share of the nominal
    footprint where rubber touches the road at the tread's scale.
    gas: carcass to gas and gas to rim (ambient) by convection.

Conduction: surface to bulk through half of each layer, bulk to carcass
through the other half of the bulk.  The cells exchange no heat along the
ring or across the rows (their conduction over a cell's 2-3 cm takes hours).

The step is explicit in time with sub-steps chosen for stability and so
that the footprint moves at most half a cell per sub-step; `ring_step` is
compiled, allocation-free, and keeps a ledger whose terms balance the
stored heat exactly (the tests check it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import entry_point, njit
from .footprint import length_scale, probe_positions
from .tire import TireError
from .tire_call import C_LOAD, C_VX, surface_table_ids

# Ledger entries (J, cumulative).
LED_FRICTION_IN, LED_FRICTION_ROAD, LED_DAMPING_IN, LED_AIR, LED_ROAD, LED_RIM = range(6)
LED_SIZE = 6


class ThermalError(ValueError):
    """A thermal parameter is out of its range (the message names it)."""


class ThermalRangeError(TireError):
    """The tread's temperature left the range the friction branches tabulate (a simulation
    failure: the CLI exits 3 with this one line)."""


@dataclass(frozen=True)
class ThermalParams:
    """The tire's thermal parameters (SI units; defaults: a passenger tire).

    Rubber: the default compound's own thermal data (rho 1200 kg/m^3, c 2000
    J/(kg K), k 0.30 W/(m K): scenarios/theory_passenger.toml, whose flash
    temperature uses them; filled tread compounds lie at rho 1100-1200,
    c 1600-2000, k 0.2-0.3).  Road: dense asphalt k 1.2, rho 2300, c 920 (the same
    ranges in road-engineering tables).  Layers: a 1 mm surface over the
    rest of an 8 mm passenger tread.  Carcass: 6 kg of steel, textile and
    rubber at 1500 J/(kg K).  Gas: 0.09 kg of air (250 kPa in 30 l at
    300 K), c_v 718 J/(kg K).  Film coefficients inside the tire (carcass to
    gas, gas to rim) 20 W/(m^2 K), natural convection outside 5 W/(m^2 K).
    road_contact_share 0.3 is a choice (Persson's area of real contact at
    the tread's macro scale is of this order).
    """

    n_cells: int = 72
    surface_thickness_m: float = 1.0e-3
    bulk_thickness_m: float = 7.0e-3
    rubber_density_kgpm3: float = 1200.0
    rubber_heat_capacity_JpkgK: float = 2000.0
    rubber_conductivity_WpmK: float = 0.30
    road_effusivity_Ws05pm2K: float = math.sqrt(1.2 * 2300.0 * 920.0)
    road_contact_share: float = 0.3
    carcass_heat_capacity_JpK: float = 6.0 * 1500.0
    sidewall_area_m2: float = 0.37
    inner_area_m2: float = 0.40
    rim_area_m2: float = 0.30
    inner_film_Wpm2K: float = 20.0
    free_convection_Wpm2K: float = 5.0
    forced_convection_Wpm2K_per_mps08: float = 7.3
    gas: bool = True
    gas_heat_capacity_JpK: float = 0.087 * 718.0
    max_contact_time_s: float = 1.0

    def __post_init__(self):
        for name in ("surface_thickness_m", "bulk_thickness_m", "rubber_density_kgpm3", "rubber_heat_capacity_JpkgK",
                     "rubber_conductivity_WpmK", "road_effusivity_Ws05pm2K", "carcass_heat_capacity_JpK",
                     "gas_heat_capacity_JpK", "max_contact_time_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ThermalError(f"thermal.{name} must be a positive finite number, got {v!r}")
        for name in ("road_contact_share", "sidewall_area_m2", "inner_area_m2", "rim_area_m2", "inner_film_Wpm2K",
                     "free_convection_Wpm2K", "forced_convection_Wpm2K_per_mps08"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ThermalError(f"thermal.{name} must be a finite number >= 0, got {v!r}")
        if self.road_contact_share > 1.0:
            raise ThermalError(f"thermal.road_contact_share must be in [0, 1], got {self.road_contact_share!r}")
        if not (isinstance(self.n_cells, int) and 8 <= self.n_cells <= 4096):
            raise ThermalError(f"thermal.n_cells must be an integer in 8..4096, got {self.n_cells!r}")

    @property
    def rubber_effusivity_Ws05pm2K(self) -> float:
        return math.sqrt(self.rubber_conductivity_WpmK * self.rubber_density_kgpm3 * self.rubber_heat_capacity_JpkgK)

    @property
    def rubber_share(self) -> float:
        """beta: the rubber's share of the friction heat."""
        e_r = self.rubber_effusivity_Ws05pm2K
        return e_r / (e_r + self.road_effusivity_Ws05pm2K)

    def air_film_Wpm2K(self, speed_mps: float) -> float:
        """The tread's film coefficient to the air at the wheel's speed (`ring_films` has it
        compiled: change both)."""
        return self.free_convection_Wpm2K + self.forced_convection_Wpm2K_per_mps08 * abs(speed_mps) ** 0.8

    def road_film_Wpm2K(self, contact_time_s: float) -> float:
        """Mean conductance of the footprint to the road over a contact of contact_time_s
        (`ring_films` has it compiled: change both)."""
        e_r, e_g = self.rubber_effusivity_Ws05pm2K, self.road_effusivity_Ws05pm2K
        t_c = min(max(contact_time_s, 1e-6), self.max_contact_time_s)
        return self.road_contact_share * 2.0 / math.sqrt(math.pi) * (e_r * e_g / (e_r + e_g)) / math.sqrt(t_c)


@njit(cache=True)
def probe_bins(surface_C, psi_rad, probe_x_m, radius_m, lo_C, hi_C, grid0_C, dgrid_C, n_grid, bins):
    """The T0 grid node (grid0_C + k dgrid_C, k < n_grid) nearest to the surface temperature of
    the ring cell under each probe (x along the road from the contact centre, m) of each row,
    into bins (rows, probes); `ThermalRing.surface_at` for the cells.  Returns -1, or
    row * n_probes + probe of the probe furthest outside lo_C..hi_C (bins are then not all set)."""
    n_rows, n_cells = surface_C.shape
    n_probes = len(probe_x_m)
    two_pi = 2.0 * math.pi
    worst, excess = -1, 0.0
    for i in range(n_rows):
        for k in range(n_probes):
            ang = (psi_rad + probe_x_m[k] / radius_m) % two_pi
            T = surface_C[i, min(int(ang / two_pi * n_cells), n_cells - 1)]
            out = max(lo_C - T, T - hi_C)
            if out > excess:
                worst, excess = i * n_probes + k, out
            bins[i, k] = min(max(int(np.rint((T - grid0_C) / dgrid_C)), 0), n_grid - 1)
    return worst


@njit(fastmath=False)
def take_probe_bins(surface_C, psi, radius_m, lo_C, hi_C, grid0_C, dgrid_C, bins, probe_x, call, pressure_Pa,
                    area_per_L, abs_centre, alpha, margin_m, index, road_ids, T_bin, n_grid, surface):
    """`TireHeat.update_friction` for the tire whose per-call state is `call`
    (`Tire._probe_bin_args`): the probes' positions at its load into probe_x
    (`Tire.surface_probe_x_m`), the T0 node under each into bins (`probe_bins`,
    at the ring's angle psi[0]) and, if all lie in lo_C..hi_C, the tire's T0 bins
    and table ids (`Tire.set_temperature_bins`).  Returns probe_bins' -1, or
    its probe furthest outside the range (the tire's bins are then as they were)."""
    L = length_scale(call[C_LOAD], pressure_Pa, area_per_L)
    probe_positions(abs_centre, alpha, L, margin_m, index, probe_x)
    worst = probe_bins(surface_C, psi[0], probe_x, radius_m, lo_C, hi_C, grid0_C, dgrid_C, n_grid, bins)
    if worst < 0:
        T_bin[:, :] = bins
        surface_table_ids(road_ids, T_bin, n_grid, surface)
    return worst


@njit(cache=True)
def _overlap(a0, a1, b0, b1):
    """Length of [a0, a1] inside [b0, b1] (angles already unwrapped near each other)."""
    lo = a0 if a0 > b0 else b0
    hi = a1 if a1 < b1 else b1
    return hi - lo if hi > lo else 0.0


@njit(cache=True)
def ring_step(ts, tb, lump, dt, n_sub, psi0, dpsi, fp_lo, fp_hi, q_fric, q_damp, cap_s, cap_b, g_sb, g_bc,
              a_cell, h_air, h_road, t_air, t_road, cap_c, g_c_air, g_cg, cap_g, g_g_rim, gas_on, ledger):
    """Advance the ring by dt in n_sub explicit sub-steps; the footprint's centre moves from
    material angle psi0 by dpsi (rad) over the step.

    ts, tb (n_rows, n_cells): surface and bulk temperatures; lump [carcass, gas]; fp_lo, fp_hi
    (n_rows,): each row's footprint from its centre (rad, lo < hi); q_fric (n_rows,): friction
    power into each row's rubber (W); q_damp: hysteresis power into the footprint's bulk (W).
    cap_s, cap_b: a cell's heat capacities (J/K); g_sb, g_bc: a cell's conductances (W/K);
    a_cell: a cell's area (m^2); h_air, h_road: film coefficients (W/(m^2 K)); cap_c, cap_g,
    g_c_air, g_cg, g_g_rim: the carcass and gas nodes.  ledger (LED_SIZE,) accumulates J.
    """
    n_rows, n_cells = ts.shape
    width = 2.0 * math.pi / n_cells
    h = dt / n_sub
    fp_total = 0.0
    for i in range(n_rows):
        fp_total += fp_hi[i] - fp_lo[i]
    # The ledger's sums, added to it once: a running sum in memory is a chain through every cell.
    e_fric = e_damp = e_air = e_road = e_rim = 0.0
    for k in range(n_sub):
        centre = psi0 + dpsi * (k + 0.5) / n_sub
        centre -= 2.0 * math.pi * math.floor(centre / (2.0 * math.pi))
        tc, tg = lump[0], lump[1]
        flow_c = 0.0
        for i in range(n_rows):
            lo, hi = centre + fp_lo[i], centre + fp_hi[i]
            span = fp_hi[i] - fp_lo[i]
            # Only the cells from j0 to j0 + n_fp (mod n_cells) can lie under the footprint
            # (a cell to spare at each end); the others' overlap is 0 without testing.
            j0 = int(math.floor(lo / width)) - 1
            n_fp = int(math.floor(hi / width)) + 1 - j0
            ahead = (-j0) % n_cells  # (j - j0) mod n_cells, counted up (an integer modulo per cell cost a third)
            for j in range(n_cells):
                s, b = ts[i, j], tb[i, j]
                ov = 0.0
                if ahead <= n_fp:
                    c0 = j * width
                    # The footprint may wrap past 0 or 2 pi: test the cell at its three images.
                    ov = (_overlap(c0, c0 + width, lo, hi) + _overlap(c0 + 2.0 * math.pi, c0 + width + 2.0 * math.pi, lo, hi)
                          + _overlap(c0 - 2.0 * math.pi, c0 + width - 2.0 * math.pi, lo, hi))
                ahead = ahead + 1 if ahead + 1 < n_cells else 0
                if ov == 0.0:
                    # Out of the footprint (most cells): the terms below with f = 0, less the zeros.
                    q_air = h_air * a_cell * (s - t_air)
                    q_sb = g_sb * (s - b)
                    q_bc = g_bc * (b - tc)
                    ts[i, j] = s + h * (-q_air - q_sb) / cap_s
                    tb[i, j] = b + h * (q_sb - q_bc) / cap_b
                    flow_c += q_bc
                    e_air += q_air
                    continue
                f = ov / width  # the cell's share under the footprint
                q_in_s = q_fric[i] * ov / span if span > 0.0 else 0.0
                q_in_b = q_damp * ov / fp_total if fp_total > 0.0 else 0.0
                q_air = h_air * a_cell * (1.0 - f) * (s - t_air)
                q_road = h_road * a_cell * f * (s - t_road)
                q_sb = g_sb * (s - b)
                q_bc = g_bc * (b - tc)
                ts[i, j] = s + h * (q_in_s - q_air - q_road - q_sb) / cap_s
                tb[i, j] = b + h * (q_in_b + q_sb - q_bc) / cap_b
                flow_c += q_bc
                e_fric += q_in_s
                e_damp += q_in_b
                e_air += q_air
                e_road += q_road
        q_c_air = g_c_air * (tc - t_air)
        q_cg = g_cg * (tc - tg) if gas_on else 0.0
        lump[0] = tc + h * (flow_c - q_c_air - q_cg) / cap_c
        e_air += q_c_air
        if gas_on:
            q_rim = g_g_rim * (tg - t_air)
            lump[1] = tg + h * (q_cg - q_rim) / cap_g
            e_rim += q_rim
    ledger[LED_FRICTION_IN] += h * e_fric
    ledger[LED_DAMPING_IN] += h * e_damp
    ledger[LED_AIR] += h * e_air
    ledger[LED_ROAD] += h * e_road
    ledger[LED_RIM] += h * e_rim


# `ring_advance`'s fixed numbers (`ThermalRing._consts`).
(R_RADIUS, R_RUBBER_SHARE, R_FREE_CONVECTION, R_FORCED_CONVECTION, R_ROAD_FILM, R_MAX_CONTACT, R_CELL_AREA,
 R_CAP_SURFACE, R_CAP_BULK, R_G_SURFACE_BULK, R_G_BULK_CARCASS, R_CELLS, R_CELLS_TOTAL, R_SIDEWALL, R_INNER,
 R_INNER_AREA, R_RIM_AREA, R_CAP_CARCASS, R_CAP_GAS, R_GAS) = range(20)
RING_CONST_SIZE = 20


@njit(fastmath=False)  # contraction would change the bits
def ring_advance(ts, tb, lump, ledger, psi, c, t_air, t_road, dt, omega_radps, speed_mps, footprint_lo_m,
                 footprint_hi_m, friction_power_W, damping_power_W, scratch):
    """`ThermalRing.advance` on its arrays (psi (1,): the material angle under the footprint's
    centre), fixed numbers c (R_* layout) and ambient temperatures (C), in the operations of
    the Python it replaces; scratch (3, n_rows) takes the footprint in radians and the power
    into the rubber."""
    n = len(footprint_lo_m)
    R = c[R_RADIUS]
    lo, hi, q = scratch[0], scratch[1], scratch[2]
    length, total = -np.inf, 0.0
    for i in range(n):
        lo[i] = footprint_lo_m[i] / R
        hi[i] = footprint_hi_m[i] / R
        length = max(length, hi[i] - lo[i])
        q[i] = friction_power_W[i] * c[R_RUBBER_SHARE]
        total += friction_power_W[i]
    length = length * R if n else 0.0
    t_c = length / abs(speed_mps) if abs(speed_mps) > 1e-9 else c[R_MAX_CONTACT]
    ledger[LED_FRICTION_ROAD] += dt * total * (1.0 - c[R_RUBBER_SHARE])
    h_air, h_road = ring_films(c, speed_mps, t_c)
    n_sub = ring_sub_steps(c, dt, omega_radps, h_air, h_road)
    gas = c[R_GAS] != 0.0
    ring_step(ts, tb, lump, dt, n_sub, psi[0], omega_radps * dt, lo, hi, q, damping_power_W, c[R_CAP_SURFACE],
              c[R_CAP_BULK], c[R_G_SURFACE_BULK], c[R_G_BULK_CARCASS], c[R_CELL_AREA], h_air, h_road, t_air,
              t_road, c[R_CAP_CARCASS], h_air * c[R_SIDEWALL], c[R_INNER] * c[R_INNER_AREA], c[R_CAP_GAS],
              c[R_INNER] * c[R_RIM_AREA], gas, ledger)
    psi[0] = (psi[0] + omega_radps * dt) % (2.0 * math.pi)


@njit(fastmath=False)
def heat_ring_step(ts, tb, lump, ledger, psi, c, t_air, t_road, scratch, call, dt, omega_radps, friction_W,
                   damping_W, pressure_Pa, area_per_L, lo_per_L, hi_per_L, share, lo, hi, power):
    """`TireHeat._step`'s ring step for the tire whose per-call state is `call`
    (`tire_call`'s C_* slots: its load and speed): each row's footprint ends, from
    lo_per_L and hi_per_L times the footprint's length scale at the load, into lo and
    hi (m); the row's share of the friction power (W) into power; then `ring_advance`
    over dt (s).  Airborne (L = 0) no power goes in."""
    load = max(call[C_LOAD], 0.0)
    L = length_scale(load, pressure_Pa, area_per_L) if load > 0 else 0.0
    for i in range(len(share)):
        lo[i] = lo_per_L[i] * L
        hi[i] = hi_per_L[i] * L
        power[i] = friction_W * share[i] if L > 0 else 0.0
    ring_advance(ts, tb, lump, ledger, psi, c, t_air, t_road, dt, omega_radps, call[C_VX], lo, hi, power,
                 damping_W if L > 0 else 0.0, scratch)


@njit(fastmath=False)
def ring_films(c, speed_mps, contact_time_s):
    """(`ThermalParams.air_film_Wpm2K`, `road_film_Wpm2K`) from the ring's fixed numbers c."""
    h_air = c[R_FREE_CONVECTION] + c[R_FORCED_CONVECTION] * abs(speed_mps) ** 0.8
    return h_air, c[R_ROAD_FILM] / math.sqrt(min(max(contact_time_s, 1e-6), c[R_MAX_CONTACT]))


@njit(fastmath=False)
def ring_sub_steps(c, dt, omega_radps, h_air, h_road):
    """`ThermalRing.sub_steps` with the air's and the road's film conductances (W/m^2/K) given."""
    a = c[R_CELL_AREA]
    h_max = max(h_air, h_road)
    rate = max((h_max * a + c[R_G_SURFACE_BULK]) / c[R_CAP_SURFACE],
               (c[R_G_SURFACE_BULK] + c[R_G_BULK_CARCASS]) / c[R_CAP_BULK])
    rate_c = (c[R_CELLS_TOTAL] * c[R_G_BULK_CARCASS] + h_air * c[R_SIDEWALL]
              + c[R_INNER] * c[R_INNER_AREA]) / c[R_CAP_CARCASS]
    rate = max(rate, rate_c)
    if c[R_GAS] != 0.0:
        rate = max(rate, c[R_INNER] * (c[R_INNER_AREA] + c[R_RIM_AREA]) / c[R_CAP_GAS])
    n_stable = math.ceil(dt * rate / 0.5)
    n_move = math.ceil(abs(omega_radps) * dt / (0.5 * 2.0 * math.pi / c[R_CELLS]))
    return max(1, n_stable, n_move)


@njit(fastmath=False)
def _block_sum(a, i0, n):
    """numpy's pairwise sum of a[i0:i0 + n] for n <= 128: eight accumulators."""
    if n < 8:
        res = 0.0
        for i in range(i0, i0 + n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[i0], a[i0 + 1], a[i0 + 2], a[i0 + 3], a[i0 + 4], a[i0 + 5], a[i0 + 6], a[i0 + 7]
    end = i0 + n - n % 8
    for i in range(i0 + 8, end, 8):
        r0, r1, r2, r3 = r0 + a[i], r1 + a[i + 1], r2 + a[i + 2], r3 + a[i + 3]
        r4, r5, r6, r7 = r4 + a[i + 4], r5 + a[i + 5], r6 + a[i + 6], r7 + a[i + 7]
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    for i in range(end, i0 + n):
        res += a[i]
    return res


@njit(fastmath=False)
def pairwise_sum(a):
    """a.sum() of a 1-D float array in numpy's own order, so that a compiled mean has
    numpy's bits: blocks of at most 128 (`_block_sum`), halved at multiples of 8 and
    added up the halving's tree.  The tree is walked with a stack of its own: numba's
    cache does not keep recursive functions (loaded from it, one crashed)."""
    n = a.size
    if n <= 128:
        return _block_sum(a, 0, n)
    first, size, stage, left = (np.zeros(64, np.int64), np.zeros(64, np.int64), np.zeros(64, np.int64),
                                np.zeros(64))
    size[0], sp, ret = n, 0, 0.0
    while sp >= 0:
        i0, m = first[sp], size[sp]
        if m <= 128:
            ret = _block_sum(a, i0, m)
            sp -= 1
            continue
        half = m // 2 - (m // 2) % 8
        if stage[sp] == 0:  # the left half first
            stage[sp] = 1
            first[sp + 1], size[sp + 1], stage[sp + 1] = i0, half, 0
            sp += 1
        elif stage[sp] == 1:  # its sum kept, then the right half
            left[sp], stage[sp] = ret, 2
            first[sp + 1], size[sp + 1], stage[sp + 1] = i0 + half, m - half, 0
            sp += 1
        else:
            ret = left[sp] + ret
            sp -= 1
    return ret


@njit(fastmath=False)
def ring_means(surface_C, bulk_C):
    """(mean, max) of the surface temperatures and the mean of the bulk's (C), as numpy's
    sum / size and max give them (NaN where any is NaN)."""
    ts, tb = surface_C.ravel(), bulk_C.ravel()
    hottest = -math.inf
    for v in ts:
        if math.isnan(v):
            hottest = v
            break
        hottest = max(hottest, v)
    return pairwise_sum(ts) / ts.size, hottest, pairwise_sum(tb) / tb.size


class ThermalRing:
    """The thermal state of one tire (see the module docstring).

    radius_m, tread_width_m, n_rows: the tread's geometry (a `Tire`'s lattice);
    initial_C: every node's starting temperature; air_C, road_C: ambient.
    """

    def __init__(self, params: ThermalParams, radius_m: float, tread_width_m: float, n_rows: int,
                 initial_C: float = 20.0, air_C: float = 20.0, road_C: float = 20.0):
        for name, v in (("initial_C", initial_C), ("air_C", air_C), ("road_C", road_C)):
            if not (math.isfinite(v) and v > -273.15):
                raise ThermalError(f"thermal.{name} must be a finite temperature above absolute zero, got {v!r}")
        self.params = p = params
        self.radius_m, self.n_rows = float(radius_m), int(n_rows)
        self.air_C, self.road_C = float(air_C), float(road_C)
        self.cell_area_m2 = (tread_width_m / n_rows) * (2.0 * math.pi * radius_m / p.n_cells)
        rc = p.rubber_density_kgpm3 * p.rubber_heat_capacity_JpkgK
        k, a = p.rubber_conductivity_WpmK, self.cell_area_m2
        self.cap_surface_JpK = rc * p.surface_thickness_m * a
        self.cap_bulk_JpK = rc * p.bulk_thickness_m * a
        self.g_surface_bulk_WpK = k * a / (0.5 * (p.surface_thickness_m + p.bulk_thickness_m))
        self.g_bulk_carcass_WpK = k * a / (0.5 * p.bulk_thickness_m)
        self.surface_C = np.full((self.n_rows, p.n_cells), float(initial_C))
        self.bulk_C = np.full((self.n_rows, p.n_cells), float(initial_C))
        self._lump = np.array([float(initial_C), float(initial_C) if p.gas else float(air_C)])
        self.ledger = np.zeros(LED_SIZE)
        self._psi = np.zeros(1)  # material angle under the footprint's centre (`psi_rad`)
        self._consts = self._ring_constants()
        self._scratch = np.zeros((3, self.n_rows))
        self._stored0 = self.stored_J()

    def _ring_constants(self) -> np.ndarray:
        """`ring_advance`'s fixed numbers, each as the Python it replaced computed it."""
        p, c = self.params, np.zeros(RING_CONST_SIZE)
        e_r, e_g = p.rubber_effusivity_Ws05pm2K, p.road_effusivity_Ws05pm2K
        c[R_RADIUS], c[R_RUBBER_SHARE] = self.radius_m, p.rubber_share
        c[R_FREE_CONVECTION], c[R_FORCED_CONVECTION] = p.free_convection_Wpm2K, p.forced_convection_Wpm2K_per_mps08
        c[R_ROAD_FILM] = p.road_contact_share * 2.0 / math.sqrt(math.pi) * (e_r * e_g / (e_r + e_g))
        c[R_MAX_CONTACT], c[R_CELL_AREA] = p.max_contact_time_s, self.cell_area_m2
        c[R_CAP_SURFACE], c[R_CAP_BULK] = self.cap_surface_JpK, self.cap_bulk_JpK
        c[R_G_SURFACE_BULK], c[R_G_BULK_CARCASS] = self.g_surface_bulk_WpK, self.g_bulk_carcass_WpK
        c[R_CELLS], c[R_CELLS_TOTAL] = p.n_cells, self.n_rows * p.n_cells
        c[R_SIDEWALL], c[R_INNER], c[R_INNER_AREA] = p.sidewall_area_m2, p.inner_film_Wpm2K, p.inner_area_m2
        c[R_RIM_AREA], c[R_CAP_CARCASS], c[R_CAP_GAS] = p.rim_area_m2, p.carcass_heat_capacity_JpK, p.gas_heat_capacity_JpK
        c[R_GAS] = p.gas
        c.setflags(write=False)
        return c

    @property
    def psi_rad(self) -> float:
        """The material angle under the footprint's centre (rad)."""
        return float(self._psi[0])

    @psi_rad.setter
    def psi_rad(self, value: float) -> None:
        self._psi[0] = value

    @property
    def carcass_C(self) -> float:
        return float(self._lump[0])

    @property
    def gas_C(self) -> float | None:
        return float(self._lump[1]) if self.params.gas else None

    def stored_J(self) -> float:
        """Heat stored above 0 deg C in every node (J)."""
        e = self.cap_surface_JpK * float(self.surface_C.sum()) + self.cap_bulk_JpK * float(self.bulk_C.sum())
        e += self.params.carcass_heat_capacity_JpK * self._lump[0]
        if self.params.gas:
            e += self.params.gas_heat_capacity_JpK * self._lump[1]
        return float(e)

    def stored_change_J(self) -> float:
        return self.stored_J() - self._stored0

    def sub_steps(self, dt: float, omega_radps: float, speed_mps: float, contact_time_s: float) -> int:
        """Sub-steps for stability (half the explicit limit) and for the footprint to move at
        most half a cell each."""
        p = self.params
        return ring_sub_steps(self._consts, dt, omega_radps, p.air_film_Wpm2K(speed_mps),
                              p.road_film_Wpm2K(contact_time_s))

    def advance(self, dt: float, omega_radps: float, speed_mps: float, footprint_lo_m, footprint_hi_m,
                friction_power_W, damping_power_W: float) -> None:
        """Advance by dt (s).  omega_radps: the wheel's spin (the ring turns with it; the
        footprint's material angle advances by omega dt); speed_mps: the wheel centre's speed
        over the road (air and contact time); footprint_lo_m, footprint_hi_m (n_rows,): each
        row's footprint ends along the road from the contact centre (m); friction_power_W
        (n_rows,): the friction power of each row (W, >= 0; the rubber's share goes in);
        damping_power_W: the body's damping power (W, >= 0).  Compiled (`ring_advance`)."""
        ring_advance(self.surface_C, self.bulk_C, self._lump, self.ledger, self._psi, self._consts, self.air_C,
                     self.road_C, float(dt), float(omega_radps), float(speed_mps),
                     np.asarray(footprint_lo_m, dtype=float), np.asarray(footprint_hi_m, dtype=float),
                     np.asarray(friction_power_W, dtype=float), float(damping_power_W), self._scratch)

    def balance_J(self) -> dict[str, float]:
        """The ledger: heat in (friction's rubber share, damping), heat out (air, road, rim), the
        friction heat that went into the road, and the change of stored heat."""
        L = self.ledger
        return {"friction_to_rubber_J": float(L[LED_FRICTION_IN]), "friction_to_road_J": float(L[LED_FRICTION_ROAD]),
                "damping_J": float(L[LED_DAMPING_IN]), "to_air_J": float(L[LED_AIR]), "to_road_J": float(L[LED_ROAD]),
                "to_rim_J": float(L[LED_RIM]), "stored_change_J": self.stored_change_J()}

    def surface_at(self, row: int, x_m) -> np.ndarray:
        """Surface temperatures (deg C) of row at road positions x_m from the contact centre
        (the cell of the material there now)."""
        ang = (self.psi_rad + np.asarray(x_m, dtype=float) / self.radius_m) % (2.0 * math.pi)
        j = np.minimum((ang / (2.0 * math.pi) * self.params.n_cells).astype(np.int64), self.params.n_cells - 1)
        return self.surface_C[row, j]


class TireHeat:
    """A `ThermalRing` fed by one `Tire`: call `after_advance(tire, dt)` after each advance.

    It takes the tire's friction and damping work from its energy ledger and
    advances the ring on its own longer step `step_s` with their mean powers.
    The friction power is shared among the tread rows by their share of the
    load (each row's footprint area: an approximation that ignores how much
    more a row slides than another).  The footprint's ends per row come from
    the tire's footprint at its load; the ring turns with the wheel's spin.
    """

    def __init__(self, ring: ThermalRing, step_s: float = 0.01):
        if not (math.isfinite(step_s) and step_s > 0):
            raise ThermalError(f"thermal.step_s must be a positive number, got {step_s!r}")
        self.ring, self.step_s = ring, float(step_s)
        self._elapsed = 0.0
        self._friction_J = self._damping_J = None
        self._angle_rad = 0.0
        self._rows = None  # (footprint, `heat_ring_step`'s arguments for it): from the first step
        self._ring_step = None  # `heat_ring_step`'s compiled entry
        self._take_bins = None  # `take_probe_bins`'s
        self.fed_friction_J = self.fed_damping_J = 0.0  # the tire's work handed to the ring so far
        self.coupled = False
        self.temperature_range_C: tuple[float, float] | None = None
        self._bins = None  # `_bins_for`

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_ring_step"] = state["_take_bins"] = None  # compiled entries do not pickle: taken anew
        return state

    def couple(self, tire, step_C: float = 1.0) -> None:
        """Make each tread column's friction law follow the surface temperature of its ring
        cell: the tire's road laws become families over a T0 grid of `step_C` (C) steps
        spanning the temperatures that every road surface's branches tabulate
        (`Tire.enable_temperature_field`); after each thermal step each probe of each row
        takes the node nearest to the surface temperature of the ring cell there.  The
        flash temperature stays the law's (the cold-hot weight is unchanged)."""
        ranges = [law.temperature_range_C() for law in tire.surfaces]
        if any(r is None or r[1] <= r[0] for r in ranges):
            raise ThermalError("thermal.enabled: the friction branches must tabulate two or more temperatures "
                               "(the thermal model does not extrapolate a single table with WLF); set [thermal] "
                               "enabled = false to run at a fixed T0")
        lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
        n = int(math.floor((hi - lo) / step_C + 1e-9))
        self.temperature_range_C = (lo, hi)
        tire.enable_temperature_field(lo + step_C * np.arange(n + 1))
        self.coupled = True
        self.update_friction(tire)

    def update_friction(self, tire) -> None:
        """Set the tire's T0 bins from the ring's surface under each probe; refuse a
        temperature outside the branches' range (ThermalRangeError names it).  One
        compiled call (`take_probe_bins`), after each ring step."""
        r = self.ring
        lo, hi = self.temperature_range_C
        grid0, dgrid, bins, x = self._bins_for(tire)
        args = (r.surface_C, r._psi, r.radius_m, lo, hi, grid0, dgrid, bins, x, *tire._probe_bin_args())
        if self._take_bins is None:
            self._take_bins = entry_point(take_probe_bins, args)
        worst = self._take_bins(*args)
        if worst >= 0:
            i, k = divmod(worst, len(x))
            T = r.surface_at(i, x[k:k + 1])[0]
            raise ThermalRangeError(f"at t = {tire.t:.3f} s the tread surface temperature {T:.1f} C in tread "
                                    f"row {i} lies outside the "
                                    f"friction branches' range {lo:g}..{hi:g} C (the thermal model does not "
                                    f"extrapolate the compound); use a warmer start, air or road, or a compound "
                                    f"tabulated over a wider range")

    def _bins_for(self, tire) -> tuple[float, float, np.ndarray, np.ndarray]:
        """(first node, spacing) of the tire's T0 grid and arrays for its bins and the
        probes' positions, kept while the tire's grid is the same object."""
        grid = tire._T_grid
        if self._bins is None or self._bins[0] is not grid:
            shape = (self.ring.surface_C.shape[0], tire.N_SURFACE_PROBES)
            self._bins = (grid, float(grid[0]), float(grid[1] - grid[0]), np.empty(shape, np.int64),
                          np.empty(tire.N_SURFACE_PROBES))
        return self._bins[1:]

    @classmethod
    def for_tire(cls, tire, params: ThermalParams | None = None, initial_C: float | None = None,
                 air_C: float = 20.0, road_C: float = 20.0, step_s: float = 0.01) -> TireHeat:
        """A ring on this tire's tread (its radius, tread width and rows), starting at
        initial_C (None: the tire's friction temperature T0)."""
        lat = tire.params.lattice
        t0 = tire.params.friction.temperature_C if initial_C is None else initial_C
        return cls(ThermalRing(params or ThermalParams(), lat.radius_m, lat.tread_width_m, lat.ny_tread, t0, air_C,
                               road_C), step_s)

    def start(self, tire) -> None:
        """Count the tire's work from now on (else from the first `after_advance`'s end)."""
        self._friction_J, self._damping_J = tire.energy.friction_J, tire.energy.body_damping_J
        self._elapsed = self._angle_rad = 0.0

    def after_advance(self, tire, dt: float) -> bool:
        """Count the tire's last advance by dt (s); True when the ring took its step (only then
        do its temperatures change)."""
        if self._friction_J is None:
            e = tire.energy
            self._friction_J, self._damping_J = e.friction_J, e.body_damping_J
        self._elapsed += dt
        self._angle_rad += tire.omega_radps * dt
        if self._elapsed < self.step_s - 1e-12:
            return False
        self._step(tire)
        return True

    def flush(self, tire) -> None:
        """Advance the ring over the time since its last step (the end of a run), so that
        `fed_friction_J` and `fed_damping_J` hold all of the tire's work since `start`."""
        if self._friction_J is not None and self._elapsed > 0.0:
            self._step(tire)

    def _step(self, tire) -> None:
        friction_J, damping_J = tire.heat_work_J
        t = self._elapsed
        friction_W = max(friction_J - self._friction_J, 0.0) / t
        damping_W = max(damping_J - self._damping_J, 0.0) / t
        fp = tire.footprint
        if self._rows is None or self._rows[0] is not fp:  # the footprint's rows, per unit L, and their shares
            share = fp.alpha * fp.cover
            share = share / share.sum() if share.sum() > 0 else np.full(len(share), 1.0 / len(share))
            self._rows = (fp, (float(fp.pressure_Pa), float(fp._area_per_L), fp.centre - fp.alpha,
                               fp.centre + fp.alpha, share, *np.zeros((3, len(share)))))
        r = self.ring
        args = (r.surface_C, r.bulk_C, r._lump, r.ledger, r._psi, r._consts, float(r.air_C), float(r.road_C),
                r._scratch, tire._call, t, self._angle_rad / t, friction_W, damping_W, *self._rows[1])
        if self._ring_step is None:
            self._ring_step = entry_point(heat_ring_step, args)
        self._ring_step(*args)
        self.fed_friction_J += friction_W * t
        self.fed_damping_J += damping_W * t
        self._friction_J, self._damping_J = friction_J, damping_J
        self._elapsed = self._angle_rad = 0.0
        if self.coupled:
            self.update_friction(tire)

    def temperatures_C(self) -> dict[str, float]:
        """Means over the ring: surface, bulk; the carcass and gas."""
        r = self.ring
        surface, hottest, bulk = ring_means(r.surface_C, r.bulk_C)  # numpy's bits, at a fifth of its cost
        out = {"surface_C": surface, "surface_max_C": hottest, "bulk_C": bulk, "carcass_C": r.carcass_C}
        if r.gas_C is not None:
            out["gas_C"] = r.gas_C
        return out
