"""mjtire.ray_contact: the road's compiled ray answer against the numpy arithmetic it replaces."""

import math

import numpy as np

from mjtire import ray_contact as rc

FAN = np.radians([0.0, 15.0, 30.0, 45.0, -15.0, -30.0, -45.0])


def numpy_fan(up, a):
    """The numpy code `fan_directions` replaces (mjtire.road before it)."""
    w = up - float(up @ a) * a
    w /= math.sqrt(float(w @ w))
    u, f = -w, np.cross(a, w)
    return np.cos(FAN)[:, None] * u + np.sin(FAN)[:, None] * f


def numpy_answer(c, a, R, up, dirs, gid, dist, nrm, first_cast):
    """The numpy code `ray_answer` replaces: (outcome, contact point, normal, depth, height)."""
    radial = np.where(gid >= 0, R - dist, -np.inf)
    radial[np.einsum("ij,ij->i", nrm, dirs) > 0] = -np.inf
    k = int(np.argmax(radial))
    if not radial[k] > 0.0:
        return (rc.ANSWER_AIRBORNE,)
    if k == 0:
        n0 = nrm[0]
        if first_cast and float(n0 @ up) < math.cos(rc.RECAST_RAD):
            return rc.ANSWER_RECAST, None, n0
        p0 = c + dist[0] * dirs[0]
        h = float((c - p0) @ n0)
        w = n0 - float(n0 @ a) * a
        nw = math.sqrt(float(w @ w))
        depth = R * nw - h
        if depth <= 0.0:
            return (rc.ANSWER_AIRBORNE,)
        return rc.ANSWER_CENTRE, c - (R / nw) * w + depth * n0, n0, depth, h
    tilt = math.acos(max(-1.0, min(1.0, float(nrm[k] @ up))))
    if first_cast and rc.RECAST_RAD < tilt < rc.SLOPE_CHANGE_RAD:
        return rc.ANSWER_RECAST, None, nrm[k]
    return rc.ANSWER_FAN, c + dist[k] * dirs[k], -dirs[k], radial[k], dist[k]


def test_the_fan_lies_in_the_wheel_plane_as_numpy_lays_it_out():
    rng = np.random.default_rng(2)
    dirs = np.zeros((len(FAN), 3))
    for _ in range(200):
        up = rng.normal(size=3) * 0.2 + [0, 0, 1]
        up /= np.linalg.norm(up)
        a = rng.normal(size=3) * 0.2 + [0, 1, 0]
        a /= np.linalg.norm(a)
        assert rc.fan_directions(up, a, np.cos(FAN), np.sin(FAN), dirs)
        np.testing.assert_allclose(dirs, numpy_fan(up, a), rtol=0, atol=1e-15)
        assert np.max(np.abs(dirs @ a)) < 1e-15  # in the wheel plane
        assert np.all(dirs @ up < 0)  # downwards, the fan within 45 deg
    assert not rc.fan_directions(up, up, np.cos(FAN), np.sin(FAN), dirs)  # a wheel lying flat


def test_the_ray_answer_is_the_numpy_answer_for_every_outcome():
    rng = np.random.default_rng(4)
    R, out = 0.316, np.zeros(9)
    a = np.array([0.0, 1.0, 0.0])
    up = np.array([0.0, 0.0, 1.0])
    dirs = numpy_fan(up, a)
    seen = set()
    for _ in range(3000):
        c = rng.normal(size=3)
        gid = np.where(rng.uniform(size=len(FAN)) < 0.8, rng.integers(0, 4, len(FAN)), -1).astype(np.int32)
        dist = np.where(gid >= 0, rng.uniform(0.2, 0.45, len(FAN)), -1.0)
        # Surfaces mostly facing up; now and then tilted (slopes, edges) or hit from inside.
        nrm = rng.normal(size=(len(FAN), 3)) * rng.choice([0.0, 1e-4, 0.05, 0.5, 3.0], size=(len(FAN), 1)) + [0, 0, 1]
        nrm /= np.linalg.norm(nrm, axis=1)[:, None]
        first = bool(rng.uniform() < 0.5)
        ref = numpy_answer(c, a, R, up, dirs, gid, dist, nrm, first)
        got = rc.ray_answer(c, a, R, up, dirs, gid, dist, nrm, first, out)
        assert got == ref[0]
        seen.add(got)
        if got == rc.ANSWER_RECAST:
            np.testing.assert_array_equal(out[3:6], ref[2])
        elif got in (rc.ANSWER_CENTRE, rc.ANSWER_FAN):
            np.testing.assert_allclose(out[:8], [*ref[1], *ref[2], ref[3], ref[4]], rtol=0, atol=1e-12)
            assert out[6] > 0.0  # the tire is compressed
    assert seen == {rc.ANSWER_AIRBORNE, rc.ANSWER_RECAST, rc.ANSWER_CENTRE, rc.ANSWER_FAN}


def test_only_the_car_s_own_geoms_are_passed_through():
    is_road = np.array([True, False, True])
    assert rc.all_road(np.array([0, 2, -1], np.int32), is_road)
    assert not rc.all_road(np.array([0, 1, -1], np.int32), is_road)


def test_the_surface_probes_are_cast_where_numpy_put_them():
    rng = np.random.default_rng(9)
    ys, xs = np.linspace(-0.08, 0.08, 6), np.linspace(-0.1, 0.1, 16)
    vec = np.zeros(3 * len(ys) * len(xs))
    for _ in range(50):
        c, q = rng.normal(size=3), rng.normal(size=3)
        h, l = rng.normal(size=3), rng.normal(size=3)
        rows = q + ys[:, None] * l  # the numpy code `probe_directions` replaces (mjtire.surfaces before it)
        for targets, which, ends in ((np.concatenate([rows + xs[0] * h, rows + xs[-1] * h]), np.zeros(0, np.int64), True),
                                     ((rows[[1, 4]][:, None, :] + xs[None, :, None] * h).reshape(-1, 3),
                                      np.array([1, 4]), False)):
            v = targets - c
            dist = np.linalg.norm(v, axis=1)
            cutoff = rc.probe_directions(tuple(c), q, tuple(h), tuple(l), xs, ys, which, ends, vec)
            np.testing.assert_allclose(vec[:v.size], (v / dist[:, None]).ravel(), rtol=0, atol=1e-15)
            assert cutoff == 1.5 * float(np.max(dist)) + 0.1


def test_a_row_whose_ends_lie_on_one_surface_takes_it_whole():
    surface_of = np.array([0, 2, 1])  # geom -> surface
    ids, split = np.full((3, 4), -1), np.zeros(3, np.int64)
    # Trailing ends, then leading ends: row 0 on geom 1 at both, row 1 from geom 1 to geom 2,
    # row 2 from geom 2 to off the road (the tire's own, as geom 0).
    gid = np.array([1, 1, 2, 1, 2, -1], np.int32)
    assert rc.surfaces_from_ends(gid, surface_of, ids, split) == 2
    assert np.all(ids[0] == 2) and list(split[:2]) == [1, 2]
    rc.surfaces_of_rows(np.array([1, 1, 2, 2, 0, -1, 1, 2], np.int32), surface_of, ids, split[:2])
    assert list(ids[1]) == [2, 2, 1, 1] and list(ids[2]) == [0, 0, 2, 1]
