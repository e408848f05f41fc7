"""The thermal ring: closed-form relaxation and steady states, its energy ledger, and transport by rolling."""

import copy
import math
import pickle

import numpy as np
import pytest
from scipy.linalg import expm

from mjtire.params import FootprintParams, TireParams
from mjtire.thermal import (
    LED_DAMPING_IN,
    LED_FRICTION_IN,
    ThermalError,
    ThermalParams,
    ThermalRing,
    TireHeat,
    pairwise_sum,
    ring_films,
    ring_means,
    ring_step,
)
from mjtire.tire import Tire, WheelState

R, WIDTH, ROWS = 0.316, 0.2, 6


def ring(**kw):
    init = {k: kw.pop(k) for k in ("initial_C", "air_C", "road_C") if k in kw}
    return ThermalRing(ThermalParams(**kw), R, WIDTH, ROWS, **init)


def lumped_matrix(r: ThermalRing, speed, everywhere_road: bool, contact_time=0.01):
    """The four-node network (all surface cells, all bulk cells, carcass, gas) of a ring whose
    cells are all alike: C dT/dt = A T + b, with the ambient (air, road) in b."""
    p, n = r.params, r.n_rows * r.params.n_cells
    CS, CB = n * r.cap_surface_JpK, n * r.cap_bulk_JpK
    Gsb, Gbc = n * r.g_surface_bulk_WpK, n * r.g_bulk_carcass_WpK
    h_out = (p.road_film_Wpm2K(contact_time) if everywhere_road else p.air_film_Wpm2K(speed)) * n * r.cell_area_m2
    t_out = r.road_C if everywhere_road else r.air_C
    gca, gcg, grim = p.air_film_Wpm2K(speed) * p.sidewall_area_m2, p.inner_film_Wpm2K * p.inner_area_m2, \
        p.inner_film_Wpm2K * p.rim_area_m2
    C = np.array([CS, CB, p.carcass_heat_capacity_JpK, p.gas_heat_capacity_JpK])
    A = np.array([[-h_out - Gsb, Gsb, 0, 0],
                  [Gsb, -Gsb - Gbc, Gbc, 0],
                  [0, Gbc, -Gbc - gca - gcg, gcg],
                  [0, 0, gcg, -gcg - grim]])
    b = np.array([h_out * t_out, 0, gca * r.air_C, grim * r.air_C])
    return C, A, b


def test_relaxation_to_ambient_follows_the_networks_own_time_constants():
    """No heat input: a tire at 80 C in 20 C air relaxes as exp(C^-1 A t) (the lumped network's
    eigenmodes); the explicit sub-stepping converges to it at first order."""
    speed = 20.0
    C, A, b = lumped_matrix(ring(initial_C=80.0, air_C=20.0), speed, everywhere_road=False)
    T_inf = np.linalg.solve(A, -b)
    t_end = 300.0
    exact = T_inf + expm(np.diag(1 / C) @ A * t_end) @ (np.full(4, 80.0) - T_inf)
    errs = []
    for n_sub in (600, 1200):
        r = ring(initial_C=80.0, air_C=20.0)
        z = np.zeros(ROWS)
        ring_step(r.surface_C, r.bulk_C, r._lump, t_end, n_sub, 0.0, 0.0, z, z, z, 0.0, r.cap_surface_JpK,
                  r.cap_bulk_JpK, r.g_surface_bulk_WpK, r.g_bulk_carcass_WpK, r.cell_area_m2,
                  r.params.air_film_Wpm2K(speed), 0.0, 20.0, 20.0, r.params.carcass_heat_capacity_JpK,
                  r.params.air_film_Wpm2K(speed) * r.params.sidewall_area_m2,
                  r.params.inner_film_Wpm2K * r.params.inner_area_m2, r.params.gas_heat_capacity_JpK,
                  r.params.inner_film_Wpm2K * r.params.rim_area_m2, True, r.ledger)
        got = np.array([r.surface_C.mean(), r.bulk_C.mean(), r.carcass_C, r.gas_C])
        assert np.ptp(r.surface_C) < 1e-9  # all cells alike
        errs.append(np.max(np.abs(got - exact)))
    assert errs[0] < 0.3  # K, after a 60 K relaxation over 300 s
    assert errs[1] == pytest.approx(errs[0] / 2, rel=0.1)  # first order in the sub-step


def test_steady_heat_input_reaches_the_closed_form_steady_state():
    """A footprint over the whole ring (every cell on the road) with a steady friction power:
    the steady state solves A T = -(b + q) of the lumped network."""
    p = ThermalParams()
    r = ring(initial_C=20.0, air_C=20.0, road_C=30.0)
    q_total = 400.0  # W of friction, the rubber's share goes in
    t_c = 0.01
    q = np.array([q_total * p.rubber_share, 0, 0, 0])
    lo, hi = np.full(ROWS, -math.pi * R), np.full(ROWS, math.pi * R)
    # Speed and footprint length set the contact time t_c = 2 pi R / v: pass v so that it is 0.01 s.
    v = 2 * math.pi * R / t_c
    C, A, b = lumped_matrix(r, v, everywhere_road=True, contact_time=t_c)
    T_ss = np.linalg.solve(A, -(b + q))
    for _ in range(400):
        r.advance(10.0, 0.0, v, lo, hi, np.full(ROWS, q_total / ROWS), 0.0)
    got = np.array([r.surface_C.mean(), r.bulk_C.mean(), r.carcass_C, r.gas_C])
    assert got == pytest.approx(T_ss, abs=0.05)


def test_energy_ledger_balances_while_rolling_braking_and_cooling():
    """Stored change = friction's rubber share + damping - air - road - rim, and the friction's
    road share is booked: the ledger closes to round-off through a varied history."""
    r = ring(initial_C=40.0, air_C=15.0, road_C=25.0)
    rng = np.random.default_rng(3)
    half = np.linspace(0.05, 0.07, ROWS)
    fric_total = 0.0
    for k in range(300):
        v = 27.0 * (1 - k / 300)
        omega = v / R * (1 - 0.1 * rng.random())
        qf = rng.random(ROWS) * 300.0
        fric_total += 0.01 * qf.sum()
        r.advance(0.01, omega, v, -half, 0.8 * half, qf, 50.0 * rng.random())
    bal = r.balance_J()
    lhs = bal["stored_change_J"]
    rhs = bal["friction_to_rubber_J"] + bal["damping_J"] - bal["to_air_J"] - bal["to_road_J"] - bal["to_rim_J"]
    assert lhs == pytest.approx(rhs, rel=1e-9, abs=1e-6)
    assert bal["friction_to_rubber_J"] + bal["friction_to_road_J"] == pytest.approx(fric_total, rel=1e-12)
    assert min(bal["friction_to_rubber_J"], bal["to_air_J"], bal["to_road_J"], bal["to_rim_J"]) > 0.0


def test_rolling_carries_the_heated_tread_backwards_out_of_the_footprint():
    """Heat a standing footprint, then roll the wheel forward by an angle: the hot rubber is now
    behind the contact (x = -angle R), and the rubber under the contact is the cold one that
    came from ahead."""
    r = ring(initial_C=20.0, air_C=20.0, road_C=20.0, gas=False)
    half = np.full(ROWS, 0.06)
    for _ in range(20):
        r.advance(0.1, 0.0, 0.0, -half, half, np.full(ROWS, 200.0), 0.0)
    hot = r.surface_at(2, [0.0])[0]
    assert hot > 25.0
    turn = 1.0  # rad
    r.advance(0.01, turn / 0.01, turn / 0.01 * R, -half, half, np.zeros(ROWS), 0.0)
    assert r.surface_at(2, [-turn * R])[0] > 0.8 * (hot - 20) + 20
    assert r.surface_at(2, [0.0])[0] < 21.0


def test_a_footprint_across_the_rings_seam_heats_as_one_away_from_it():
    """The ring is periodic: a standing footprint centred on its seam (material angle 0) heats the
    same cells, turned by half a revolution, as one centred at pi (a whole number of cells apart)."""
    a, b = (ring(initial_C=20.0, air_C=20.0, road_C=20.0, gas=False) for _ in range(2))
    b.psi_rad = math.pi
    lo, hi = np.linspace(-0.09, -0.05, ROWS), np.linspace(0.04, 0.08, ROWS)
    for r in (a, b):
        for _ in range(10):
            r.advance(0.1, 0.0, 0.0, lo, hi, np.full(ROWS, 200.0), 0.0)
    half_turn = a.params.n_cells // 2
    assert a.surface_C.max() > 25.0
    assert np.allclose(np.roll(a.surface_C, half_turn, axis=1), b.surface_C, rtol=0, atol=1e-9)
    assert np.allclose(np.roll(a.bulk_C, half_turn, axis=1), b.bulk_C, rtol=0, atol=1e-9)


@pytest.mark.parametrize("gas", [True, False])
def test_the_compiled_films_and_sub_steps_are_the_parameters_own(gas):
    """The ring's compiled step takes its film coefficients and its sub-steps from numbers
    fixed at construction: they must be what ThermalParams computes, bit for bit, from
    standstill to 80 m/s and below, inside and above the contact times it clips to."""
    p = ThermalParams(gas=gas, road_contact_share=0.4, max_contact_time_s=0.5)
    r = ThermalRing(p, 0.3, 0.2, 6)
    for speed in (0.0, 0.3, 27.0, -27.0, 80.0):
        for t_c in (1e-9, 1e-6, 0.004, 0.5, 3.0):
            assert ring_films(r._consts, speed, t_c) == (p.air_film_Wpm2K(speed), p.road_film_Wpm2K(t_c))
    # Stability: half the explicit limit of the fastest node (surface to air and bulk, here).
    h = p.road_film_Wpm2K(0.004)
    rate = (h * r.cell_area_m2 + r.g_surface_bulk_WpK) / r.cap_surface_JpK
    assert r.sub_steps(0.01, 0.0, 0.0, 0.004) == math.ceil(0.01 * rate / 0.5)
    # The footprint moves by at most half a cell a sub-step.
    assert r.sub_steps(0.01, 300.0, 27.0, 0.004) == math.ceil(300.0 * 0.01 / (math.pi / p.n_cells))


@pytest.mark.parametrize("load_N", [3500.0, 0.0])
def test_the_heats_ring_step_is_the_rings_advance_over_the_tires_footprint(load_N):
    """TireHeat's compiled ring step (`heat_ring_step`) takes the tire's mean powers over the
    ring's step and each row's footprint ends at the tire's load: it must advance the ring as
    `ThermalRing.advance` does, fed from the tire's energies and footprint, bit for bit; and
    airborne (no load, no footprint) put no heat in.  On an elliptic footprint the rows'
    lengths, and so their shares of the friction heat, differ."""
    tire = Tire(TireParams(footprint=FootprintParams(shape="ellipse")))
    R = tire.rolling_radius_m
    tire.synchronize(0.0, WheelState(27.0, 0.0, 0.9 * 27.0 / R, 3500.0))
    heat = TireHeat.for_tire(tire, initial_C=60.0)
    twin = copy.deepcopy(heat.ring)
    for _ in range(50):
        tire.advance(1e-3)
    heat.start(tire)
    e0 = tire.energy
    tire.synchronize(tire.t, WheelState(27.0, 0.0, 0.9 * 27.0 / R, load_N))
    t = angle = 0.0
    stepped = []
    for _ in range(10):
        tire.advance(1e-3)
        stepped.append(heat.after_advance(tire, 1e-3))
        t, angle = t + 1e-3, angle + tire.omega_radps * 1e-3
    assert stepped == [False] * 9 + [True]
    e1 = tire.energy
    friction_W, damping_W = (e1.friction_J - e0.friction_J) / t, (e1.body_damping_J - e0.body_damping_J) / t
    fp = tire.footprint
    L = fp.length_scale_m(load_N)
    share = fp.alpha * fp.cover / (fp.alpha * fp.cover).sum()
    assert share.max() > 1.1 * share.min()
    twin.advance(t, angle / t, 27.0, (fp.centre - fp.alpha) * L, (fp.centre + fp.alpha) * L,
                 friction_W * share if L > 0 else np.zeros(len(share)), damping_W if L > 0 else 0.0)
    for a, b in ((heat.ring.surface_C, twin.surface_C), (heat.ring.bulk_C, twin.bulk_C),
                 (heat.ring.ledger, twin.ledger), (heat.ring._lump, twin._lump)):
        assert np.array_equal(a, b)
    assert heat.fed_friction_J == friction_W * t
    if load_N > 0.0:
        assert friction_W > 0.0 and heat.ring.ledger[LED_FRICTION_IN] > 0.0 and heat.ring.ledger[LED_DAMPING_IN] > 0.0
    else:
        assert heat.ring.ledger[LED_FRICTION_IN] == heat.ring.ledger[LED_DAMPING_IN] == 0.0


def test_the_ring_means_are_numpys():
    """The compiled means add in numpy's own order (pairwise), so they carry its bits, over
    the sizes of one block, of the default ring and of rings far larger; the hottest cell is
    the maximum, and NaN where any cell is."""
    rng = np.random.default_rng(7)
    for n in (*range(1, 140), 432, 1000, 6 * 4096, 100_003):
        a = rng.normal(80.0, 30.0, n)
        assert pairwise_sum(a) == a.sum(), n
    ts, tb = rng.normal(80.0, 30.0, (6, 72)), rng.normal(70.0, 5.0, (6, 72))
    assert ring_means(ts, tb) == (float(ts.sum()) / ts.size, float(ts.max()), float(tb.sum()) / tb.size)
    ts[3, 40] = math.nan
    assert math.isnan(ring_means(ts, tb)[1])


def test_friction_heat_splits_by_effusivity():
    p = ThermalParams()
    e_r = math.sqrt(0.30 * 1200 * 2000)
    assert p.rubber_share == pytest.approx(e_r / (e_r + math.sqrt(1.2 * 2300 * 920)))
    assert ThermalParams(road_effusivity_Ws05pm2K=1e9).rubber_share < 1e-5  # a perfect conductor takes it all


@pytest.mark.parametrize("kw, field", [
    ({"rubber_heat_capacity_JpkgK": -1.0}, "rubber_heat_capacity_JpkgK"),
    ({"rubber_conductivity_WpmK": 0.0}, "rubber_conductivity_WpmK"),
    ({"road_contact_share": 1.5}, "road_contact_share"),
    ({"n_cells": 3}, "n_cells"),
    ({"initial_C": -300.0}, "initial_C"),
    ({"air_C": float("nan")}, "air_C"),
])
def test_bad_thermal_parameters_are_named(kw, field):
    with pytest.raises(ThermalError, match=field):
        ring(**kw)


def test_a_braking_tire_heats_its_ring_and_the_ledgers_agree():
    """On a tire sliding at 10 % slip: heat stored + heat lost (air, road, rim, and the friction's
    road share) = friction work + damping work of the tire's own ledger, over the run; the rubber
    under the footprint is hotter than the rubber that has not been through it."""
    from mjtire.params import fast_tire

    tire = Tire(fast_tire())
    heat = TireHeat.for_tire(tire, initial_C=80.0, air_C=80.0, road_C=80.0, step_s=0.005)
    v, s = 20.0, 0.1
    tire.synchronize(0.0, WheelState(v, 0.0, v * (1 - s) / tire.rolling_radius_m, 3000.0))
    f0, d0 = tire.energy.friction_J, tire.energy.body_damping_J
    for _ in range(100):
        tire.advance(1e-3)
        heat.after_advance(tire, 1e-3)
    bal = heat.ring.balance_J()
    work = (tire.energy.friction_J - f0) + (tire.energy.body_damping_J - d0)
    assert work > 100.0
    out = bal["to_air_J"] + bal["to_road_J"] + bal["to_rim_J"] + bal["friction_to_road_J"]
    assert bal["stored_change_J"] + out == pytest.approx(work, rel=0.01)
    assert heat.temperatures_C()["surface_max_C"] > 80.1  # ambient at 80 C: only the tire heats it


def test_a_tire_and_its_heat_pickled_or_copied_mid_run_go_on_bit_for_bit():
    """A tire and its heat hold compiled entries of their steps, which do not pickle: pickled,
    unpickled or deep-copied in the middle of a run (a worker process, a saved state), they
    bind them anew and go on as the originals do, bit for bit."""
    tire = Tire()
    tire.synchronize(0.0, WheelState(27.0, 0.0, 0.95 * 27.0 / tire.rolling_radius_m, 3000.0))
    heat = TireHeat.for_tire(tire)
    heat.couple(tire)  # its T0 bins' entry too
    for _ in range(15):  # past the heat's first ring step
        tire.advance(1e-3)
        heat.after_advance(tire, 1e-3)
    twins = [pickle.loads(pickle.dumps((tire, heat))), copy.deepcopy((tire, heat))]
    for _ in range(15):
        for t, h in [(tire, heat), *twins]:
            t.advance(1e-3)
            h.after_advance(t, 1e-3)
    for t, h in twins:
        assert t.force == tire.force and np.array_equal(h.ring.surface_C, heat.ring.surface_C)
        assert h.ring.surface_C is not heat.ring.surface_C
