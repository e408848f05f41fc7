"""mjtire.plane_contact and mjtire.wheel_frame: the road's compiled plane case and the
element's compiled kinematics, against the numpy arithmetic they replace."""

import numpy as np

from mjtire import wheel_frame as wf
from mjtire.plane_contact import _dot3, plane_contact, plane_hit


def numpy_plane(c, a, n, p, R):
    """The numpy code that plane_contact replaces (mjtire.road before it)."""
    h = float((c - p) @ n)
    w = n - float(n @ a) * a
    nw = float(np.sqrt(float(w @ w)))
    if nw < 1e-9 or h < 0.0:
        return None
    depth = R * nw - h
    if depth <= 0.0:
        return None
    return c - (R / nw) * w + depth * n, depth, h


def test_plane_contact_matches_the_numpy_arithmetic():
    rng = np.random.default_rng(7)
    # Exact bits where this numpy's 3-vector dot is the fused chain the kernel writes (OpenBLAS
    # with FMA); within a few ulps elsewhere.
    x, y = rng.normal(size=(2, 2000, 3))
    exact = all(float(u @ v) == _dot3(*u, *v) for u, v in zip(x, y))
    out = np.zeros(5)
    hits = 0
    for _ in range(3000):
        n = rng.normal(size=3) * 0.05 + [0.0, 0.0, 1.0]
        n /= np.linalg.norm(n)
        a = rng.normal(size=3) * 0.1 + [0.0, 1.0, 0.0]
        a /= np.linalg.norm(a)
        p = rng.normal(size=3)
        c = p + n * rng.uniform(-0.05, 0.35) + rng.normal(size=3) * 0.1
        ref = numpy_plane(c, a, n, p, 0.316)
        got = plane_contact(c, a, n, p, 0.316, out)
        assert got == (ref is not None)
        if ref is None:
            continue
        hits += 1
        q, depth, h = ref
        if exact:
            assert out[:3].tolist() == q.tolist() and out[3] == depth and out[4] == h
        else:
            np.testing.assert_allclose(out, [*q, depth, h], rtol=0, atol=1e-12)
    assert 1000 < hits < 3000  # both outcomes were exercised


def test_airborne_cases():
    out = np.zeros(5)
    up, p, axis = np.array([0.0, 0.0, 1.0]), np.zeros(3), np.array([0.0, 1.0, 0.0])
    assert plane_contact(np.array([0.0, 0.0, 0.30]), axis, up, p, 0.316, out)
    assert abs(out[3] - 0.016) < 1e-12 and out[4] == 0.30 and abs(out[2]) < 1e-15  # the point lies on the plane
    assert not plane_contact(np.array([0.0, 0.0, 0.40]), axis, up, p, 0.316, out)  # above the reach
    assert not plane_contact(np.array([0.0, 0.0, -0.01]), axis, up, p, 0.316, out)  # below the plane
    assert not plane_contact(np.array([0.0, 0.0, 0.30]), up, up, p, 0.316, out)  # axis along the normal


def _frame_of(normal, angle_rad):
    """A plane's frame as MuJoCo's geom_xmat (3x3: its columns the plane's axes in the world,
    z the normal), turned by angle about the normal."""
    z = np.asarray(normal, float) / np.linalg.norm(normal)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    x, y = np.cos(angle_rad) * x + np.sin(angle_rad) * y, -np.sin(angle_rad) * x + np.cos(angle_rad) * y
    return np.stack([x, y, z], axis=1)  # columns: the plane's axes in the world


def test_a_bounded_plane_ends_at_its_half_sizes_along_its_own_axes():
    rng = np.random.default_rng(3)
    out = np.zeros(5)
    axis = np.array([0.0, 1.0, 0.0])
    seen = set()
    for _ in range(400):
        X = _frame_of(rng.normal(size=3) * 0.1 + [0, 0, 1], rng.uniform(0, 2 * np.pi))
        p = rng.normal(size=3)
        size = np.array([rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), 0.1])
        # The disc's lowest point lands near (u, v) in the plane's own coordinates.
        u, v = rng.uniform(-1.5, 1.5, size=2) * size[:2]
        centre = p + u * X[:, 0] + v * X[:, 1] + 0.30 * X[:, 2]
        assert plane_contact(centre, axis, X[:, 2].copy(), p, 0.316, out)
        local = (out[:3] - p) @ X  # the point in the plane's coordinates, as the numpy code had it
        inside = abs(local[0]) <= size[0] and abs(local[1]) <= size[1]
        got = plane_hit(centre, axis, p[None], X.reshape(1, 9), 0, size, 0.316, out)
        assert got == inside
        seen.add(got)
        # An unbounded plane (half sizes 0) has no edge.
        assert plane_hit(centre, axis, p[None], X.reshape(1, 9), 0, np.zeros(3), 0.316, out)
    assert seen == {True, False}


def _expected_frame(c, a, w6, n, q, depth, h, touching, k, cd):
    """The element's kinematics in numpy (its module docstring): heading a x n / |a x n|,
    left n x heading, camber asin(a . n), velocities along them, the radial spring-damper."""
    head = np.cross(a, n)
    head /= np.linalg.norm(head)
    left = np.cross(n, head)
    w, v = w6[:3], w6[3:]
    comp = depth if touching else 0.0
    rate = -float(v @ n)
    load = max(0.0, k * comp + cd * rate) if comp > 0 else 0.0
    return np.concatenate([c, head, left, a, [v @ head, v @ left, -rate, w @ a, np.arcsin(np.clip(a @ n, -1, 1)), h,
                                              comp, rate, load], n, q, [w @ n]])


def test_the_wheel_frame_is_the_elements_kinematics():
    rng = np.random.default_rng(11)
    out = np.zeros(wf.KIN_SIZE)
    k, cd = 2.5e5, 500.0
    for _ in range(300):
        n = rng.normal(size=3) * 0.1 + [0, 0, 1]
        n /= np.linalg.norm(n)
        a = rng.normal(size=3) * 0.2 + [0, 1, 0]
        a /= np.linalg.norm(a)
        c, q, w6 = rng.normal(size=3), rng.normal(size=3), rng.normal(size=6) * 10
        depth, h, touching = rng.uniform(-0.01, 0.03), rng.uniform(0.2, 0.35), bool(rng.uniform() < 0.8)
        assert wf.wheel_frame(c, a, w6, n, q, depth, h, touching, k, cd, out) == wf.FRAME_OK
        np.testing.assert_allclose(out, _expected_frame(c, a, w6, n, q, depth, h, touching, k, cd), rtol=1e-12,
                                   atol=1e-12)
        head, left = out[wf.KIN_HEADING:wf.KIN_HEADING + 3], out[wf.KIN_LEFT:wf.KIN_LEFT + 3]
        assert abs(head @ n) < 1e-12 and abs(head @ a) < 1e-12 and abs(np.linalg.norm(left) - 1) < 1e-12
        assert out[wf.KIN_LOAD] >= 0.0 and (out[wf.KIN_LOAD] == 0.0 or touching)
    # A wheel lying flat (axis along the normal) has no heading.
    up = np.array([0.0, 0.0, 1.0])
    assert wf.wheel_frame(c, up, w6, up, q, 0.01, 0.3, True, k, cd, out) == wf.FRAME_AXIS_ALONG_NORMAL


def test_the_wheel_over_a_plane_is_its_contact_then_its_frame():
    rng = np.random.default_rng(5)
    out, ref, hit = np.zeros(wf.KIN_SIZE), np.zeros(wf.KIN_SIZE), np.zeros(5)
    axis = np.array([0.0, 1.0, 0.0])
    X = _frame_of([0.05, 0.02, 1.0], 0.3)
    p, size = np.array([0.2, -0.1, 0.05]), np.array([3.0, 2.0, 0.1])
    last = np.array([0.0, 0.0, 1.0])
    for height, along in ((0.30, 0.0), (0.40, 0.0), (0.30, 5.0)):  # on it, above its reach, off its edge
        centre = p + along * X[:, 0] + height * X[:, 2]
        w6 = rng.normal(size=6)
        up = last.copy()
        answer = wf.wheel_over_plane(centre, axis, w6, p[None], X.reshape(1, 9), 0, size, 0.316, 2.5e5, 500.0, up,
                                     hit, out)
        if along == 0.0 and height == 0.30:
            assert answer == wf.FRAME_OK and np.array_equal(up, X[:, 2])  # the plane's normal is kept
            plane_contact(centre, axis, X[:, 2].copy(), p, 0.316, hit)
            wf.wheel_frame(centre, axis, w6, X[:, 2].copy(), hit, hit[3], hit[4], True, 2.5e5, 500.0, ref)
            assert np.array_equal(out, ref) and out[wf.KIN_LOAD] > 0
        else:
            assert answer == wf.FRAME_AIRBORNE and np.array_equal(up, last)  # the last normal stays
            assert out[wf.KIN_LOAD] == 0.0 and np.isnan(out[wf.KIN_CONTACT]) and out[wf.KIN_HEIGHT] == np.inf
