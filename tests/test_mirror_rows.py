"""Straight running on a mirror-symmetric tire integrates half the tread rows.

`TireParams.mirror_rows` (on by default): with no lateral state, no spin
about the road normal, no camber and each row on its mirror's surfaces,
`kernels.advance` integrates rows jt < (nt + 1) / 2 and copies them to
their mirrors.  The full tire (`mirror_rows = false`) must follow the same
solution to round-off, and must stay bit-identical to it wherever the
mirror does not apply.
"""

import dataclasses
import math

import numpy as np
import pytest

from mjtire import Tire, TireParams
from mjtire.lattice import kernels as K
from mjtire.params import fast_tire
from mjtire.rig import wheel_state


def pair(base: TireParams | None = None):
    base = base or TireParams()
    return Tire(dataclasses.replace(base, mirror_rows=True)), Tire(dataclasses.replace(base, mirror_rows=False))


def live_slots(tire):
    """The tread state's slots of the columns integrated in the last step
    (the others are dead: a column re-entering the window starts afresh)."""
    nt, nc = tire._last.shape
    live = np.zeros(nt * nc, bool)
    for jt, k in zip(*np.nonzero(tire._last == tire._step)):
        live[K.column_index(k, jt, nt, nc)] = True
    return live


def run(tire, wheel, steps, dt=1e-3):
    out = []
    for _ in range(steps):
        tire.synchronize(tire.t, wheel)
        out.append(tire.advance(dt))
    return out


def odd_rows() -> TireParams:
    p = TireParams()
    return p.replace(lattice=dataclasses.replace(p.lattice, ny_tread=5))


@pytest.mark.parametrize("base", [TireParams(), fast_tire(), odd_rows()],
                         ids=["default (6 rows)", "fast (4 rows)", "5 rows (a middle row)"])
@pytest.mark.parametrize("slip", [0.05, 0.15])
def test_the_mirrored_rows_follow_the_full_tire_to_round_off(base, slip):
    mirrored, full = pair(base)
    assert mirrored._mirror and not full._mirror
    wheel = wheel_state(27.0, slip, 0.0, 2000.0, mirrored.rolling_radius_m)
    a, b = run(mirrored, wheel, 250), run(full, wheel, 250)
    fx_a, fx_b = np.array([f.fx_N for f in a]), np.array([f.fx_N for f in b])
    assert np.max(np.abs(fx_a - fx_b)) < 1e-9 * np.max(np.abs(fx_b))
    assert np.max(np.abs(fx_b)) > 500.0 * slip / 0.15  # it brakes: a real comparison
    mirrored._complete_mirrors()
    nt = mirrored._stress.shape[1]
    scale = np.max(np.abs(full._stress))
    assert np.max(np.abs(mirrored._stress - full._stress)) < 1e-9 * scale
    live = live_slots(full)
    for key in ("_tu", "_tv", "_tu1", "_tv1"):
        a_, b_ = getattr(mirrored, key)[..., live], getattr(full, key)[..., live]
        assert np.max(np.abs(a_ - b_)) < 1e-9 * np.max(np.abs(b_)), key
    for key in ("_r", "_nu", "_nu1", "_load"):
        assert np.max(np.abs(getattr(mirrored, key) - getattr(full, key))) < 1e-9 * np.max(np.abs(getattr(full, key)))
    assert np.array_equal(mirrored._last, full._last) and np.array_equal(mirrored._contact, full._contact)
    # Mirrored: each row is its mirror's copy, and the rows' aligning moments cancel exactly.
    for jt in range(nt // 2):
        assert np.array_equal(mirrored._stress[:, jt], mirrored._stress[:, nt - 1 - jt])
    assert a[-1].mz_Nm == 0.0
    assert a[-1].fx_N == pytest.approx(b[-1].fx_N, rel=1e-9)
    # The body too, stepped in its first half of rows: it follows the full one and is even.
    assert np.max(np.abs(mirrored._bu - full._bu)) < 1e-9 * np.max(np.abs(full._bu))
    assert np.array_equal(mirrored._bu, mirrored._bu[:, :, ::-1]) and np.array_equal(mirrored._bv, mirrored._bv[:, :, ::-1])
    assert mirrored.energy.body_damping_J == pytest.approx(full.energy.body_damping_J, rel=1e-9)
    # What the footprint sums: each mirrored row's friction counts for its mirror too.
    assert [f.road_fx_N for f in a] == pytest.approx([f.road_fx_N for f in b], rel=1e-9)
    assert mirrored.contact_columns == pytest.approx(full.contact_columns, rel=1e-12)
    assert mirrored.sliding_fraction == pytest.approx(full.sliding_fraction, rel=1e-12)
    assert mirrored.energy.friction_J == pytest.approx(full.energy.friction_J, rel=1e-9)


@pytest.mark.parametrize("rows", [6, 5])
def test_a_mirrored_stretch_hands_a_valid_state_to_the_full_rows(rows):
    """Straight (mirrored), then sideways slip (every row): the mirror rows must
    carry the state copied into them, so the two tires go on together."""
    mirrored, full = pair(TireParams() if rows == 6 else odd_rows())
    straight = wheel_state(27.0, 0.08, 0.0, 2000.0, mirrored.rolling_radius_m)
    run(mirrored, straight, 150), run(full, straight, 150)
    turning = wheel_state(27.0, 0.08, math.radians(2.0), 2000.0, mirrored.rolling_radius_m)
    a, b = run(mirrored, turning, 60), run(full, turning, 60)
    assert mirrored._lateral
    for fa, fb in zip(a, b):
        assert fa.fx_N == pytest.approx(fb.fx_N, rel=1e-8, abs=1e-6)
        assert fa.fy_N == pytest.approx(fb.fy_N, rel=1e-8, abs=1e-6)
        assert fa.mz_Nm == pytest.approx(fb.mz_Nm, rel=1e-7, abs=1e-6)
    assert abs(b[-1].fy_N) > 500.0


def test_the_mirror_rows_copy_left_due_is_the_copy_after_every_call():
    """Mirrored calls leave the mirror rows' copy due until a call that integrates every
    row, or a reader, needs it; over many calls (a wheel turn and more, the window
    wrapping round), the copy then made must give the same bits as one made after
    every call."""
    late, each = pair()[0], pair()[0]
    straight = wheel_state(27.0, 0.08, 0.0, 2000.0, late.rolling_radius_m)
    for tire in (late, each):
        tire.synchronize(0.0, straight)
    for _ in range(400):  # 0.4 s at 27 m/s: 5 turns of the wheel
        late.advance(1e-3)
        each.advance(1e-3)
        each._complete_mirrors()
    nt = late._stress.shape[1]
    assert late._mirror_due[K.MIRROR_DUE] == 1 and each._mirror_due[K.MIRROR_DUE] == 0
    assert not np.array_equal(late._stress[:, nt - 1], late._stress[:, 0])  # the copy is really left due
    turning = wheel_state(27.0, 0.08, math.radians(2.0), 2000.0, late.rolling_radius_m)
    a, b = run(late, turning, 40), run(each, turning, 40)
    assert a == b
    live = live_slots(each)  # the slices of dead columns are never read: a column re-entering starts afresh
    for key in Tire._STATE:
        x, y = getattr(late, key), getattr(each, key)
        assert np.array_equal(x[..., live], y[..., live]) if key in ("_tu", "_tv", "_tu1", "_tv1") else \
            np.array_equal(x, y), key


def test_a_cars_round_off_yaw_and_camber_keep_the_mirror():
    """A car's straight stop has yaw rates of 1e-14 rad/s and cambers of 1e-15 rad
    (Tire.MIRROR_ROUND_OFF): mirrored, they are dropped, and the tire follows the
    full one, which integrates them, to round-off."""
    mirrored, full = pair()
    wheel = dataclasses.replace(wheel_state(27.0, 0.06, 0.0, 3500.0, mirrored.rolling_radius_m),
                                spin_radps=3e-14, camber_rad=-2e-15)
    a, b = run(mirrored, wheel, 150), run(full, wheel, 150)
    assert not mirrored._lateral
    mirrored._complete_mirrors()
    nt = mirrored._stress.shape[1]
    assert np.array_equal(mirrored._stress[:, 0], mirrored._stress[:, nt - 1])  # mirrored
    for fa, fb in zip(a, b):
        assert fa.fx_N == pytest.approx(fb.fx_N, rel=1e-9)
    assert abs(b[-1].mz_Nm) < 1e-6 and a[-1].mz_Nm == 0.0


@pytest.mark.parametrize("case", ["camber", "turn slip", "slip angle", "mu split"])
def test_where_the_mirror_does_not_hold_every_row_is_integrated(case):
    """Camber, spin about the normal, lateral slip, or different surfaces under a
    row and its mirror: mirror_rows must change nothing (the same bits)."""
    mirrored, full = pair()
    angle, kw = {"camber": (0.0, dict(camber_rad=math.radians(3.0))), "turn slip": (0.0, dict(turn_slip_per_m=0.05)),
                 "slip angle": (math.radians(1.0), {}), "mu split": (0.0, {})}[case]
    wheel = wheel_state(20.0, 0.05, angle, 2500.0, mirrored.rolling_radius_m, **kw)
    if case == "mu split":
        for t in (mirrored, full):
            t.set_surfaces([t.friction, t.friction.scaled(0.5)])
            ids = np.zeros(t._surface.shape, np.int64)
            ids[: ids.shape[0] // 2] = 1  # the right half of the rows on the slippery surface
            t.set_road_surface(ids)
    a, b = run(mirrored, wheel, 120), run(full, wheel, 120)
    assert a == b
    assert np.array_equal(mirrored._tu, full._tu)


def test_an_asymmetric_footprint_is_never_mirrored(tmp_path):
    grid = np.ones((12, 40))  # rows across the width, columns along the footprint
    grid[6:] *= 1.5  # one side of the width pressed harder
    path = tmp_path / "map.csv"
    np.savetxt(path, grid, delimiter=",")
    p = TireParams()
    p = p.replace(footprint=dataclasses.replace(p.footprint, shape="map", pressure_map_csv=str(path)))
    assert not Tire(p)._mirror
    assert Tire()._mirror


def test_the_body_solve_is_exact_and_an_even_load_needs_the_even_modes_alone():
    """kernels.body_solve against a dense solve of A = I (x) B + L (x) D (the
    trapezoidal step's matrix, layout's module docstring): every mode for any
    load; the even modes alone (a mirrored step) for a load even across the
    width, and nothing of an odd one."""
    from mjtire.lattice.layout import _tridiag

    tire = Tire()
    b, op, nx = tire.body, tire._op, tire.params.lattice.nx
    ny = len(b.mass)
    a, bb = 0.5 * tire.body_dt, 0.25 * tire.body_dt ** 2
    rng = np.random.default_rng(1)
    work, out = np.zeros((nx, ny)), np.zeros((nx, ny))
    for d in range(2):
        B = np.diag(b.mass) + a * _tridiag(b.c_link[d]) + bb * _tridiag(b.k_link[d])
        D = a * b.c_row[d] + bb * b.k_row[d]
        L = 2.0 * np.eye(nx) - np.roll(np.eye(nx), 1, axis=0) - np.roll(np.eye(nx), -1, axis=0)
        A = np.kron(np.eye(nx), B) + np.kron(L, np.diag(D))
        args = (op.P[d], op.cyc_c[d], op.cyc_inv[d], op.cyc_q[d], op.cyc_fac[d], op.cyc_v_last[d])
        n_even = int(op.n_even[d])
        assert n_even == ny // 2
        r = rng.standard_normal((nx, ny))
        even, odd = 0.5 * (r + r[:, ::-1]), 0.5 * (r - r[:, ::-1])
        for rhs, n_modes, expect in ((r, ny, r), (even, n_even, even), (odd, n_even, 0.0 * odd)):
            K.body_solve(np.ascontiguousarray(rhs), *args, n_modes, ny, work, out)
            exact = np.linalg.solve(A, np.ravel(expect)).reshape(nx, ny)
            assert np.max(np.abs(out - exact)) < 1e-10 * np.max(np.abs(np.linalg.solve(A, np.ravel(r))))


def test_a_stretch_that_breaks_the_symmetry_ends_the_mirror_for_the_run():
    """One edge row on a wet patch for 20 ms breaks the left-right symmetry; from then on the
    mirrored tire integrates every row, as the full one does, and the two agree to round-off
    after the patch too (a mirror resumed there would snap the state back to symmetric,
    which the body, still bent by the patch, is not)."""
    mirrored, full = pair()
    for t in (mirrored, full):
        t.set_surfaces([t.friction, t.friction.scaled(0.5)])
    wheel = wheel_state(27.0, 0.08, 0.0, 3000.0, mirrored.rolling_radius_m)
    run(mirrored, wheel, 100), run(full, wheel, 100)
    assert mirrored._mirroring
    ids = np.zeros(mirrored._surface.shape, np.int64)
    ids[0] = 1
    for surfaces in (ids, np.zeros_like(ids)):
        for t in (mirrored, full):
            t.set_road_surface(surfaces)
        a, b = run(mirrored, wheel, 20), run(full, wheel, 20)
    assert not mirrored._mirroring
    fx_a, fx_b = np.array([f.fx_N for f in a]), np.array([f.fx_N for f in b])
    assert np.max(np.abs(fx_a - fx_b)) < 1e-9 * np.max(np.abs(fx_b))
    assert np.max(np.abs(mirrored._bu - full._bu)) < 1e-9 * np.max(np.abs(full._bu))
    odd = np.max(np.abs(full._bu - full._bu[:, :, ::-1]))
    assert odd > 1e-6 * np.max(np.abs(full._bu))  # the body remembers the patch: no round-off test
    mirrored.reset()
    assert mirrored._mirroring  # a fresh run mirrors again
