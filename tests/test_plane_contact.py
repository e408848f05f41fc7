"""mjtire.plane_contact: the compiled plane case of the road lookup against its numpy arithmetic."""

import numpy as np

from mjtire.plane_contact import _dot3, plane_contact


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
