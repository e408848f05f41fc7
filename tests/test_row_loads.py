"""Normal load across the footprint, seen through the tread columns (MODEL.md section 6).

Two facts for any footprint: each tread row carries a load proportional to the
part of its width inside the footprint (cover) times its length times its mean
pressure profile, and the contact pressure, averaged over the area the
footprint covers, is the footprint's pressure p (area = F_N / p).  The
references are closed forms of each shape, not the code's geometry:

- ellipse: a row's length is the band mean of sqrt(1 - eta^2), eta = y / (w/2);
- trapezoid: length proportional to 1 + kappa eta, kappa = (ratio - 1) / (ratio + 1);
- the pressure map below: the left half (y > 0) at pressure 2 over the whole
  length, the right half at 1 over the rear half only;
- a rectangle half as wide as the tread: rows wholly inside, half inside, outside.

Loads are averaged over many positions of the column grid while rolling.
A column carries load only while at least half of it is on the road, and the
kernel rescales the loads to F_N, so the interior pressure is above p by the
lost edge area (a quarter pitch per row on average, ~1 % of a 0.1 m row).
"""

import math

import numpy as np
import pytest

from mjtire import Tire, TireParams, WheelState
from mjtire.params import FootprintParams

LOAD = 2000.0
ROWS = 6


def rolling_loads(footprint: FootprintParams, snapshots: int = 40):
    """Per-row load (N) and interior contact pressure (Pa), averaged while rolling at 3.7 m/s.

    Interior: columns between the first and last loaded column of their row,
    pressure = load / (pitch * row width * cover) with the closed-form cover.
    """
    t = Tire(TireParams().replace(footprint=footprint))
    assert t.params.lattice.ny_tread == ROWS
    v = 3.7  # 1.85 mm per body step, 0.37 pitch: snapshots sample the grid at many phases
    t.synchronize(0.0, WheelState(v, 0.0, v / t.rolling_radius_m, LOAD))
    t.advance(0.01)
    row_load = np.zeros(ROWS)
    p_sum, p_n = np.zeros(ROWS), np.zeros(ROWS)
    dy = t.params.lattice.tread_width_m / ROWS
    cover = closed_form_cover(footprint.width_m, t.params.lattice.tread_width_m)
    for _ in range(snapshots):
        t.advance(t.body_dt)
        snap = t.tread_snapshot()
        load = snap["pressure_Pa"] * t.tread.area_m2
        for j in range(ROWS):
            in_row = snap["row"] == j
            row_load[j] += load[in_row].sum()
            x = snap["x_m"][in_row]
            inner = (x > x.min()) & (x < x.max()) if len(x) > 2 else np.zeros(len(x), bool)
            p_sum[j] += np.sum(load[in_row][inner] / (t.tread.pitch_m * dy * cover[j]))
            p_n[j] += inner.sum()
    return row_load / snapshots, np.divide(p_sum, p_n, out=np.zeros(ROWS), where=p_n > 0), t


def closed_form_cover(width_m: float, tread_width_m: float) -> np.ndarray:
    edges = -0.5 * tread_width_m + tread_width_m / ROWS * np.arange(ROWS + 1)
    lo, hi = np.maximum(edges[:-1], -0.5 * width_m), np.minimum(edges[1:], 0.5 * width_m)
    return np.clip(hi - lo, 0.0, None) / (tread_width_m / ROWS)


def ellipse_lengths() -> np.ndarray:
    edges = np.linspace(-1.0, 1.0, ROWS + 1)
    F = 0.5 * (edges * np.sqrt(1 - edges ** 2) + np.arcsin(edges))  # integral of sqrt(1 - e^2)
    return np.diff(F) / np.diff(edges)


def trapezoid_lengths(ratio: float) -> np.ndarray:
    eta = np.linspace(-1.0, 1.0, ROWS + 1)
    return 1.0 + (ratio - 1.0) / (ratio + 1.0) * 0.5 * (eta[:-1] + eta[1:])


@pytest.fixture(scope="module")
def half_map(tmp_path_factory):
    grid = np.ones((60, 20))  # rows across y from -w/2 to +w/2, columns along x from -L to L
    grid[30:] *= 2.0
    grid[:30, 10:] = 0.0
    path = tmp_path_factory.mktemp("map") / "map.csv"
    np.savetxt(path, grid, delimiter=",")
    return str(path)


def cases(half_map):
    """(footprint, per-row weight cover * length * mean pressure, per-row interior pressure / p)."""
    ones = np.ones(ROWS)
    left = np.arange(ROWS) >= ROWS // 2
    map_level = np.where(left, 2.0, 1.0)
    map_length = np.where(left, 2.0, 1.0)
    map_mean = np.sum(map_level * map_length) / np.sum(map_length)  # area-weighted mean = p
    half = closed_form_cover(0.1, 0.2)
    return {
        "ellipse": (FootprintParams(shape="ellipse"), ellipse_lengths(), ones),
        "trapezoid": (FootprintParams(shape="trapezoid", trapezoid_ratio=2.0), trapezoid_lengths(2.0), ones),
        "map": (FootprintParams(shape="map", pressure_map_csv=half_map), map_level * map_length, map_level / map_mean),
        "narrow": (FootprintParams(width_m=0.1), half, np.where(half > 0, 1.0, 0.0)),
    }


@pytest.mark.parametrize("case", ["ellipse", "trapezoid", "map", "narrow"])
def test_row_loads_follow_cover_length_and_pressure(half_map, case):
    footprint, weight, _ = cases(half_map)[case]
    row_load, _, _ = rolling_loads(footprint)
    assert row_load.sum() == pytest.approx(LOAD, rel=1e-9)
    expected = LOAD * weight / weight.sum()
    assert np.allclose(row_load, expected, rtol=0.025, atol=1e-9), (row_load, expected)


@pytest.mark.parametrize("case", ["ellipse", "trapezoid", "map", "narrow"])
def test_contact_pressure_is_the_footprint_pressure(half_map, case):
    footprint, weight, level = cases(half_map)[case]
    _, pressure, t = rolling_loads(footprint)
    loaded = weight > 0
    assert np.allclose(pressure[loaded], footprint.pressure_Pa * level[loaded], rtol=0.025), pressure
    assert np.all(pressure[~loaded] == 0.0)


def test_each_tread_row_carries_its_own_friction_in_its_bottom_layer():
    """With camber the rows' loads differ tenfold across the width; a gripping column's bottom
    layer (the shear its slices carry, `Tire.column_state`) must carry the friction of its own
    row, not of another: the state, the friction and the loads are indexed per row apart."""
    t = Tire()
    t.synchronize(0.0, WheelState(20.0, 0.3, 0.97 * 20.0 / t.rolling_radius_m, 2000.0, camber_rad=math.radians(6)))
    for _ in range(200):
        t.advance(1e-3)
    snap = t.tread_snapshot()
    friction, shear = [], []
    for jt in range(t.params.lattice.ny_tread):
        cols = snap["column"][snap["row"] == jt]
        assert len(cols) > 5
        for d, key in enumerate(("stress_x_Pa", "stress_y_Pa")):
            friction.append(float(np.mean(t._stress[d, jt, cols])))
            shear.append(float(np.mean([t.column_state(jt, k)[key] for k in cols])))
    friction, shear = np.array(friction), np.array(shear)
    assert np.max(np.abs(friction)) > 10.0 * np.min(np.abs(friction))  # the rows differ
    assert np.allclose(shear, friction, rtol=0.02, atol=0.0)
