"""Physics of the lattice tire on the rig: limits, symmetries, closed forms, convergence."""

import dataclasses
import dataclasses as dc
import math

import numpy as np
import pytest

from mjtire import Tire, TireError, TireParams, WheelState
from mjtire import tire_call as TC
from mjtire.lattice import kernels as K
from mjtire.lattice.modes import lowest_mode
from mjtire.rig import SettleCriterion, TireTestRig, cornering_stiffness, slip_stiffness, steady_state

QUICK = SettleCriterion(max_time_s=0.6)


@pytest.fixture(scope="module")
def tire():
    return Tire()


def with_footprint(shape: str) -> Tire:
    p = TireParams()
    return Tire(p.replace(footprint=dc.replace(p.footprint, shape=shape)))


def test_free_rolling_gives_no_longitudinal_force(tire):
    pt = steady_state(tire, 27.0, 0.0, 0.0, 2000.0, QUICK, fresh=True)
    assert pt.settled
    assert abs(pt.mu_x) < 0.02
    assert abs(pt.mu_y) < 1e-9 and abs(pt.mz_Nm) < 1e-9


def test_small_slip_sticks_at_the_inlet_and_slides_at_the_exit(tire):
    s, v = 0.015, 27.0
    steady_state(tire, v, s, 0.0, 2000.0, QUICK, fresh=True)
    snap = tire.tread_snapshot()
    half = tire.footprint.half_lengths_m(2000.0).max()
    inner = (snap["row"] == tire.params.lattice.ny_tread // 2) & (np.abs(snap["x_m"]) < half - tire.tread.pitch_m)
    x, nu, tau = snap["x_m"][inner], snap["sliding_speed_mps"][inner], -snap["stress_x_Pa"][inner]
    front, rear = x > 0.5 * half, x < -0.5 * half
    assert front.sum() >= 4 and rear.sum() >= 4
    assert np.all(nu[front] < 1e-7)  # stuck: rubber creeps at nm/s
    assert np.all(nu[rear] > 1e-4)  # sliding, a thousand times faster
    order = np.argsort(-x)
    assert np.all(np.diff(nu[order][rear[order]]) > 0)  # ever faster towards the exit
    assert np.all(np.diff(tau[order][front[order]]) > 0)  # stuck bristles load up (brush)


def test_locked_wheel_slides_on_the_hot_branch(tire):
    v = 27.0
    tire.reset()
    tire.synchronize(0.0, WheelState(v, 0.0, 0.0, 2000.0))
    tire.advance(0.2)
    forces = [tire.advance(1e-3) for _ in range(round(3e3 / tire.rotational_mode.frequency_Hz))]
    mu_hot = tire.friction.mu(v, np.inf)
    assert abs(np.mean([f.mu_x for f in forces]) - mu_hot) < 0.01 * mu_hot  # rim: mean over 3 periods
    assert abs(-forces[-1].road_fx_N / 2000.0 - mu_hot) < 1e-3 * mu_hot


def test_standstill_is_finite_and_force_free(tire):
    tire.reset()
    tire.synchronize(0.0, WheelState(0.0, 0.0, 0.0, 3000.0))
    for _ in range(50):
        f = tire.advance(1e-3)
    assert f.fx_N == 0.0 and f.fy_N == 0.0 and f.fz_N == 3000.0


def test_stopping_from_speed_to_rest_stays_finite(tire):
    """A wheel braked through lock to standstill: no singularity at v = 0."""
    tire.reset()
    rig = TireTestRig(tire, speed=lambda t: max(10.0 - 40.0 * t, 0.0), normal_load=2000.0, slip=None,
                      omega=lambda t: max(10.0 - 60.0 * t, 0.0) / tire.rolling_radius_m)
    res = rig.run(0.6)
    assert np.all(np.isfinite(res.fx_N)) and np.all(np.abs(res.fx_N) < 1.6 * 2000.0)  # peak 1.38 F_N (a run)
    # At rest the tread keeps its shear and lets it go only by slow creep: over
    # the last 0.1 s the force relaxes by under 10 %, smoothly (no ringing above 1 %).
    # Bounds from a run, with margin (2026-12-16: 2.5 % relaxation, 0.02 % ringing).
    tail = np.abs(res.fx_N[-100:])
    assert 0.9 * tail[0] < tail[-1] < tail[0]
    trend = np.polyval(np.polyfit(np.arange(100), tail, 2), np.arange(100))
    assert np.max(np.abs(tail - trend)) < 0.01 * tail.mean()


def test_non_finite_wheel_state_is_refused(tire):
    with pytest.raises(TireError, match="non-finite"):
        tire.synchronize(0.0, WheelState(math.nan, 0.0, 0.0, 2000.0))


def test_an_advance_shorter_than_a_body_step_carries_its_time_over():
    """Advances of 2e-4 s on a 5e-4 s body step: no step, no step, then one (6e-4 s are
    due), none, one (1e-3 s due), none.  A dt that is not a non-negative number is refused
    and changes nothing."""
    t = Tire()
    assert t.body_dt == 5e-4
    t.synchronize(0.0, WheelState(20.0, 0.0, 19.0 / t.rolling_radius_m, 2000.0))
    times, forces = [], []
    for _ in range(6):
        forces.append(t.advance(2e-4).fx_N)
        times.append(t.t)
    assert times == [0.0, 0.0, 5e-4, 5e-4, 1e-3, 1e-3]
    assert forces[0] == forces[1] == 0.0 != forces[2] == forces[3] != forces[4] == forces[5]
    state = t.get_state()
    for bad in (-1e-3, math.nan, math.inf):
        with pytest.raises(ValueError, match="dt must be a non-negative number"):
            t.advance(bad)
    after = t.get_state()
    after["_call"][TC.C_CODE] = state["_call"][TC.C_CODE]  # the call's outcome, not state
    assert all(np.array_equal(state[k], v) for k, v in after.items())


@pytest.mark.parametrize("shape", ["rectangle", "ellipse"])
def test_cornering_is_antisymmetric_for_symmetric_footprints(shape):
    t = with_footprint(shape)
    th = math.radians(2.0)
    a = steady_state(t, 27.0, 0.0, th, 2000.0, QUICK, fresh=True)
    b = steady_state(t, 27.0, 0.0, -th, 2000.0, QUICK, fresh=True)
    assert a.mu_y > 0.1
    assert abs(a.mu_y + b.mu_y) < 1e-3 * abs(a.mu_y)
    assert abs(a.mz_Nm + b.mz_Nm) < 1e-3 * abs(a.mz_Nm) + 1e-6
    assert a.mz_Nm > 0  # self-aligning: turns the heading towards the velocity


@pytest.mark.parametrize("shape, expect_moment", [("rectangle", False), ("ellipse", False), ("trapezoid", True)])
def test_aligning_moment_under_pure_braking_only_for_asymmetric_footprint(shape, expect_moment):
    t = with_footprint(shape)
    pt = steady_state(t, 27.0, 0.05, 0.0, 2000.0, QUICK, fresh=True)
    if expect_moment:
        # Sign from the load asymmetry (longer, more loaded shoulder at y > 0); the
        # magnitude against the load centroid is in test_aligning_moment.py.
        assert pt.mz_Nm > 0.0
    else:
        assert abs(pt.mz_Nm) < 1e-6


def test_stiff_body_constant_mu_agrees_with_brush_model(brush_tire):
    """Rigid carcass + constant friction = the brush model with uniform pressure (see conftest.brush_tire)."""
    t = brush_tire()
    p = t.params
    mu0 = t.friction.table[0, -1]
    assert np.all(t.friction.table == mu0)
    G, h = p.tread.shear_modulus_top_Pa, p.tread.height_m
    w, pr, load, v = p.footprint.width_m, p.footprint.pressure_Pa, 2000.0, 10.0
    L = load / (pr * w)
    k_b = G / h
    for s in (0.002, 0.005, 0.01, 0.03):
        sigma = s / (1.0 - s)  # slip velocity over rolling velocity
        xs = mu0 * pr / (k_b * sigma)  # length of the adhesion zone
        fx = w * (k_b * sigma * xs ** 2 / 2 + mu0 * pr * (L - xs)) if xs < L else w * k_b * sigma * L ** 2 / 2
        pt = steady_state(t, v, s, 0.0, load, QUICK)
        assert abs(-pt.fx_N - fx) < 0.02 * fx, (s, -pt.fx_N, fx)


def test_free_vibration_matches_the_modal_analysis():
    """Belt flicked against the rim: frequency and decay of the rotational mode."""
    t = Tire()
    mode = lowest_mode(t.body, 0)
    t._bv[0, :, t.body.tread_rows] = 0.1  # uniform circumferential belt velocity
    t.synchronize(0.0, WheelState(0.0))
    dt = 1e-4
    f = np.array([t.advance(dt).fx_N for _ in range(2000)])
    crossings = np.nonzero((f[:-1] < 0) & (f[1:] >= 0))[0]
    period = np.mean(np.diff(crossings)) * dt
    assert abs(1.0 / period - mode.frequency_Hz) < 0.01 * mode.frequency_Hz
    peaks = [np.max(f[a:b]) for a, b in zip(crossings[:-1], crossings[1:])]
    zeta = np.log(peaks[0] / peaks[-1]) / (2 * np.pi * (len(peaks) - 1))
    assert abs(zeta - mode.damping_ratio) < 0.1 * mode.damping_ratio


def test_default_modes_meet_their_targets(tire):
    rot, lat = tire.rotational_mode, tire.lateral_mode
    assert 30 <= rot.frequency_Hz <= 50 and 40 <= lat.frequency_Hz <= 60
    assert 0.02 <= rot.damping_ratio <= 0.08 and 0.02 <= lat.damping_ratio <= 0.08


def test_energy_ledger_of_a_sliding_wheel():
    """Locked at speed: friction power is |F_road| v, and the rim feeds exactly that."""
    t = Tire()
    v = 15.0
    t.synchronize(0.0, WheelState(v, 0.0, 0.0, 2000.0))
    t.advance(0.2)
    e0 = dataclasses.replace(t.energy)
    road, rim = 0.0, 0.0
    for _ in range(100):
        f = t.advance(1e-3)
        road += -f.road_fx_N * v * 1e-3
        rim += -f.fx_N * v * 1e-3
    friction = t.energy.friction_J - e0.friction_J
    assert abs(friction - road) < 1e-3 * road
    assert abs((t.energy.rim_work_J - e0.rim_work_J) - rim) < 1e-9 * rim
    assert abs(rim - friction) < 0.01 * friction


@pytest.mark.slow
def test_slip_and_cornering_stiffness_meet_their_targets():
    """Targets at 4 kN and 0.15 MPa (see TireParams)."""
    p = TireParams()
    t = Tire(p.replace(footprint=dc.replace(p.footprint, pressure_Pa=1.5e5)))
    cx = slip_stiffness(t, 27.0, 4000.0, criterion=QUICK)
    ca = cornering_stiffness(t, 27.0, 4000.0, criterion=QUICK)
    assert 20.0 <= cx / 4000.0 <= 30.0
    assert 50e3 <= ca <= 100e3


@pytest.mark.slow
def test_mu_max_converges_under_step_and_mesh_refinement():
    p = TireParams()
    variants = {
        "base": p,
        "half step": p.replace(dt_s=p.dt_s / 2, body_substeps=2 * p.body_substeps),
        "finer tread": p.replace(tread=dc.replace(p.tread, columns_per_block=2 * p.tread.columns_per_block)),
        "finer body": p.replace(lattice=dc.replace(p.lattice, nx=2 * p.lattice.nx, ny_tread=2 * p.lattice.ny_tread),
                                tread=dc.replace(p.tread, columns_per_block=p.tread.columns_per_block // 2)),
    }
    mu_max = {}
    for name, params in variants.items():
        t = Tire(params)
        mu_max[name] = max(steady_state(t, 27.0, s, 0.0, 2000.0, QUICK).mu_x for s in (0.045, 0.05, 0.055))
    for value in mu_max.values():
        assert abs(value - mu_max["base"]) < 0.01 * mu_max["base"], mu_max


@pytest.mark.parametrize("slip_angle_deg", [0.0, 1.0], ids=["straight (mirrored rows)", "cornering (every row)"])
def test_calls_of_an_odd_number_of_tread_steps_continue_bit_identically(tire, slip_angle_deg):
    """The kernel writes each tread step's state over the history and swaps
    the arrays' names; after an odd number of steps (1.5 ms: 15) it swaps the
    live columns' values back.  Four 1.5 ms calls and six 1 ms calls (even)
    must leave the same state in every column integrated last (the others
    are dead: a column re-entering the window starts afresh)."""
    steady_state(tire, 20.0, 0.05, math.radians(slip_angle_deg), 2000.0, QUICK, fresh=True)
    assert tire._lateral == (slip_angle_deg != 0.0)
    fork = tire.copy()
    for _ in range(4):
        tire.advance(1.5e-3)
    for _ in range(6):
        fork.advance(1e-3)
    a, b = tire.get_state(), fork.get_state()
    assert tire._step == fork._step and tire._roll == fork._roll
    nt, nc = a["_last"].shape
    live = np.zeros(nt * nc, bool)
    for jt, k in zip(*np.nonzero(a["_last"] == tire._step)):
        live[K.column_index(k, jt, nt, nc)] = True
    assert live.sum() > 100
    for key in Tire._STATE:
        if key == "_call":
            continue  # its time and energies are sums over other calls
        if key in ("_tu", "_tv", "_tu1", "_tv1"):
            assert np.array_equal(a[key][..., live], b[key][..., live]), key
        else:
            assert np.array_equal(a[key], b[key]), key
    assert tire.advance(1e-3) == fork.advance(1e-3)


def test_copies_and_restored_states_continue_bit_identically(tire):
    steady_state(tire, 20.0, 0.05, math.radians(1.0), 2000.0, QUICK, fresh=True)
    fork = tire.copy()
    saved = tire.get_state()
    a = [tire.advance(1e-3) for _ in range(20)]
    b = [fork.advance(1e-3) for _ in range(20)]
    assert a == b
    tire.set_state(saved)
    c = [tire.advance(1e-3) for _ in range(20)]
    assert a == c


@pytest.mark.parametrize("speed, slip", [(50.0, 0.05), (50.0, 1.0), (0.5, 0.2)])
def test_stable_across_the_speed_range(tire, speed, slip):
    tire.reset()
    res = TireTestRig(tire, speed=speed, normal_load=2000.0, slip=slip).run(0.3)
    assert np.all(np.isfinite(res.fx_N))
    tail = slice(-round(3e3 / tire.rotational_mode.frequency_Hz), None)
    mu_rim, mu_road = res.mu_x[tail].mean(), (-res.road_fx_N[tail] / 2000.0).mean()
    assert 0.2 < mu_road < 1.5
    assert abs(mu_rim - mu_road) < 0.02


def test_a_state_gone_non_finite_stops_with_where_and_when():
    t = Tire()
    t.synchronize(0.0, WheelState(20.0, 0.0, 19.0 / t.rolling_radius_m, 2000.0))
    t.advance(0.01)
    t._bu[0, 0, t.body.tread_rows[2]] = math.nan  # corrupt one block under the footprint
    with pytest.raises(TireError, match=r"non-finite at t = 0\.01\d* s in (tread row \d+, column \d+|body lattice)"):
        t.advance(0.01)


def test_straight_running_skips_the_lateral_state_without_changing_anything():
    """Without lateral slip the y direction is not integrated; integrating it changes no bit
    (on every row: straight running would otherwise mirror half of them, tests/test_mirror_rows.py)."""
    a, b = Tire(TireParams(mirror_rows=False)), Tire(TireParams(mirror_rows=False))
    b._lateral = True  # force the two-direction path
    for t in (a, b):
        t.synchronize(0.0, WheelState(20.0, 0.0, 19.0 / t.rolling_radius_m, 2000.0))
    fa = [a.advance(1e-3) for _ in range(50)]
    fb = [b.advance(1e-3) for _ in range(50)]
    assert fa == fb and not a._lateral
    a.synchronize(a.t, WheelState(20.0, 0.3, 19.0 / a.rolling_radius_m, 2000.0))
    assert a.advance(1e-3).fy_N != 0.0 and a._lateral


def test_round_off_sideways_slip_leaves_the_lateral_state_off_and_what_it_leaves_out_is_millinewtons():
    """A car's straight run has vy and yaw rates of round-off; just below Tire.LATERAL_ON_MPS
    the lateral state (forced on) gives a force of a few mN, which the tire then leaves out."""
    below = 0.9 * Tire.LATERAL_ON_MPS
    a, b = Tire(), Tire()
    b._lateral = True
    for t in (a, b):
        t.synchronize(0.0, WheelState(20.0, below, 19.0 / t.rolling_radius_m, 2000.0, spin_radps=1e-12))
    fa = [a.advance(1e-3) for _ in range(300)]
    fb = [b.advance(1e-3) for _ in range(300)]
    assert not a._lateral and all(f.fy_N == 0.0 for f in fa)
    assert 0.0 < abs(fb[-1].fy_N) < 0.01
    assert abs(fb[-1].fx_N - fa[-1].fx_N) < 1e-6 * abs(fa[-1].fx_N)
    a.synchronize(a.t, WheelState(20.0, 2.0 * Tire.LATERAL_ON_MPS, 19.0 / a.rolling_radius_m, 2000.0))
    a.advance(1e-3)
    assert a._lateral


def _locked(tire, ids, steps=200):
    tire.reset()
    tire.synchronize(0.0, WheelState(20.0, 0.0, 0.0, 2000.0))
    tire.set_road_surface(ids)
    return [tire.advance(1e-3) for _ in range(steps)][-1]


def test_road_surfaces_switch_friction_per_column():
    """A locked wheel on a surface with half the friction feels half the force;
    split between two surfaces, each column feels its own: the force is the
    mean, and a left/right split yaws the wheel towards the grippier side."""
    t = Tire()
    half = dataclasses.replace(t.friction, table=0.5 * t.friction.table)
    t.set_surfaces([t.friction, half])
    shape = (t.params.lattice.ny_tread, t.N_SURFACE_PROBES)
    own = _locked(t, np.zeros(shape, int))
    wet = _locked(t, np.ones(shape, int))
    # Not exact: the tread's ringing after the lock differs with the friction level.
    assert wet.road_fx_N == pytest.approx(0.5 * own.road_fx_N, rel=2e-3)
    ahead = np.zeros(shape, int)
    ahead[:, t.surface_probe_x_m(2000.0) > 0] = 1  # the front half of the footprint is wet
    front = _locked(t, ahead)
    assert front.road_fx_N == pytest.approx(0.75 * own.road_fx_N, rel=0.02)
    left = np.zeros(shape, int)
    left[t.footprint.row_y_m > 0] = 1  # wet on the left: the right side brakes harder
    a, b = _locked(t, left), _locked(t, 1 - left)
    assert a.road_fx_N == pytest.approx(0.75 * own.road_fx_N, rel=1e-3)
    assert a.mz_Nm < -5.0 and b.mz_Nm == pytest.approx(-a.mz_Nm, rel=1e-6)
    with pytest.raises(ValueError, match="shape"):
        t.set_road_surface(np.zeros((2, 2), int))
    with pytest.raises(ValueError, match="0..1"):
        t.set_road_surface(np.full(shape, 2))


def test_tires_advanced_in_threads_match_advancing_them_one_by_one():
    from concurrent.futures import ThreadPoolExecutor

    from mjtire.tire import advance_tires

    wheels = [WheelState(27.0, 0.0, 0.95 * 27.0 / 0.316, 2000.0), WheelState(20.0, 0.5, 19.0 / 0.316, 3000.0),
              WheelState(10.0, -0.3, 0.0, 2500.0), WheelState(0.0, 0.0, 0.0, 1000.0)]
    serial, threaded = [Tire() for _ in wheels], [Tire() for _ in wheels]
    with ThreadPoolExecutor(2) as pool:
        for tires, ex in ((serial, None), (threaded, pool)):
            for t, w in zip(tires, wheels):
                t.synchronize(0.0, w)
            forces = [advance_tires(tires, 1e-3, executor=ex) for _ in range(30)]
            if ex is None:
                expected = forces
    assert forces == expected
    for a, b in zip(serial, threaded):
        assert np.array_equal(a._tu, b._tu) and np.array_equal(a._bu, b._bu)


def test_a_wheel_steered_at_standstill_builds_the_bore_torque_of_a_sliding_footprint():
    """Parking: a wheel turned about the road normal at 0.5 rad/s, not rolling.
    The twist builds up the aligning moment against the turning, it overshoots
    while the blocks still slide on cold rubber (the law's memory), and it
    settles at the bore torque of a rigid uniform-pressure rectangle sliding on
    the hot branch: M = p * integral of mu_hot(w r) r dA (computed here from the
    friction law over the footprint, independent of the lattice)."""
    t, load, w = Tire(), 3000.0, 0.5
    t.synchronize(0.0, WheelState(0.0, 0.0, 0.0, load, spin_radps=w))
    mz = np.array([t.advance(1e-3).mz_Nm for _ in range(800)])
    L, half_w = t.footprint.length_scale_m(load), 0.5 * t.params.footprint.width_m
    n = 400
    x = (np.arange(n) + 0.5) / n * 2 * L - L
    y = (np.arange(n) + 0.5) / n * 2 * half_w - half_w
    r = np.hypot(*np.meshgrid(x, y)).ravel()
    bore = load / (4 * L * half_w) * np.sum(t.friction.mu(w * r, np.inf) * r) * (2 * L / n) * (2 * half_w / n)
    assert np.all(np.diff(mz[:50]) < 0)  # it builds against the turning
    assert mz[-100:].mean() == pytest.approx(-bore, rel=0.02)
    assert mz.min() < 1.03 * mz[-1]  # breakaway on the cold branch first
    t.reset()
    t.synchronize(0.0, WheelState(0.0, 0.0, 0.0, load, spin_radps=-w))
    mirrored = np.array([t.advance(1e-3).mz_Nm for _ in range(50)])
    assert np.array_equal(mirrored, -mz[:50])


def test_turn_slip_while_rolling_is_mirror_symmetric_and_zero_spin_changes_nothing():
    a, b, c = Tire(), Tire(), Tire()
    R = a.rolling_radius_m
    for tire, spin in ((a, 0.3), (b, -0.3), (c, 0.0)):
        tire.synchronize(0.0, WheelState(20.0, 0.0, 20.0 / R, 3000.0, spin_radps=spin))
    fa, fb = [a.advance(1e-3) for _ in range(150)][-1], [b.advance(1e-3) for _ in range(150)][-1]
    assert fa.fy_N == pytest.approx(-fb.fy_N, rel=1e-9) and fa.mz_Nm == pytest.approx(-fb.mz_Nm, rel=1e-9)
    assert abs(fa.fy_N) > 20.0  # turn slip alone makes a lateral force (-34 N at 0.3 rad/s, 20 m/s: run value)
    ref = Tire()
    ref.synchronize(0.0, WheelState(20.0, 0.0, 20.0 / R, 3000.0))
    assert [c.advance(1e-3) for _ in range(20)] == [ref.advance(1e-3) for _ in range(20)]
