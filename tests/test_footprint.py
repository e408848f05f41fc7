"""Footprint shapes, pressure maps and gradients, seen through the tire's column loads."""

import dataclasses as dc

import numpy as np
import pytest

from mjtire import Tire, TireParams, WheelState
from mjtire.footprint import footprint_geometry
from mjtire.params import FootprintParams, LatticeParams, ParameterError


def loads_after_rolling(footprint: FootprintParams, load_N: float = 2000.0, lattice: LatticeParams | None = None):
    p = TireParams()
    t = Tire(p.replace(footprint=footprint, lattice=lattice or p.lattice))
    t.synchronize(0.0, WheelState(5.0, 0.0, 5.0 / t.rolling_radius_m, load_N))
    t.advance(0.01)
    return t, t.tread_snapshot()


@pytest.mark.parametrize("shape", ["rectangle", "ellipse", "trapezoid"])
def test_column_loads_carry_exactly_the_normal_force(shape):
    t, snap = loads_after_rolling(FootprintParams(shape=shape), 3000.0)
    assert np.sum(snap["pressure_Pa"]) * t.tread.area_m2 == pytest.approx(3000.0, rel=1e-12)


def test_shapes_have_equal_area_and_their_own_outline():
    lat = LatticeParams(ny_tread=10)
    rect = footprint_geometry(FootprintParams(shape="rectangle"), lat)
    ell = footprint_geometry(FootprintParams(shape="ellipse"), lat)
    trap = footprint_geometry(FootprintParams(shape="trapezoid", trapezoid_ratio=2.0), lat)
    area = 2000.0 / 1e5
    for g in (rect, ell, trap):
        assert np.sum(2 * g.half_lengths_m(2000.0) * g.row_width_m * g.cover) == pytest.approx(area)
    a_rect, a_ell, a_trap = (g.half_lengths_m(2000.0) for g in (rect, ell, trap))
    assert np.ptp(a_rect) == 0
    # Ellipse: each row's length is the band average of sqrt(1 - eta^2) (closed form).
    half_band = 0.5 * ell.row_width_m / 0.1
    lo, hi = ell.row_y_m / 0.1 - half_band, ell.row_y_m / 0.1 + half_band
    F = lambda e: 0.5 * (e * np.sqrt(1 - e ** 2) + np.arcsin(e))  # noqa: E731
    band_mean = (F(hi) - F(lo)) / (hi - lo)
    assert np.allclose(a_ell / a_ell.max(), band_mean / band_mean.max(), rtol=0.01)
    # Trapezoid: length linear in y, twice as long at y = +w/2 as at -w/2.
    slope, intercept = np.polyfit(trap.row_y_m, a_trap, 1)
    assert np.allclose(np.polyval([slope, intercept], trap.row_y_m), a_trap, rtol=1e-9)
    assert (intercept + 0.1 * slope) / (intercept - 0.1 * slope) == pytest.approx(2.0)


def test_footprint_length_follows_the_load_at_fixed_width():
    g = footprint_geometry(FootprintParams(), LatticeParams())
    assert np.allclose(g.half_lengths_m(4000.0), 2 * g.half_lengths_m(2000.0))


def test_inlet_gradient_raises_the_pressure_at_the_leading_edge():
    _, snap = loads_after_rolling(FootprintParams(inlet_gradient=0.2))
    row = snap["row"] == 2
    x, p = snap["x_m"][row], snap["pressure_Pa"][row]
    inner = np.abs(x) < 0.04  # away from partially loaded edge columns
    slope = np.polyfit(x[inner], p[inner], 1)[0]
    # p = p0 (1 + g x / a) with a = 0.05 m: slope = 0.2 p0 / 0.05.
    assert slope == pytest.approx(0.2 * 1e5 / 0.05, rel=0.05)


def test_pressure_map_sets_the_outline_and_the_pressure(tmp_path):
    # A map with two halves across the width: the left half (y > 0) at twice the pressure,
    # and the right half only over the rear part of the footprint.
    grid = np.ones((60, 20))
    grid[30:] *= 2.0
    grid[:30, 10:] = 0.0
    path = tmp_path / "map.csv"
    np.savetxt(path, grid, delimiter=",")
    t, snap = loads_after_rolling(FootprintParams(shape="map", pressure_map_csv=str(path)))
    left, right = snap["y_m"] > 0, snap["y_m"] < 0
    assert snap["x_m"][right].max() < 0.005  # right half only behind the centre
    mid_left = left & (np.abs(snap["x_m"]) < 0.02)
    mid_right = right & (snap["x_m"] < -0.01) & (snap["x_m"] > -0.03)
    ratio = snap["pressure_Pa"][mid_left].mean() / snap["pressure_Pa"][mid_right].mean()
    assert ratio == pytest.approx(2.0, rel=0.02)


def test_a_narrow_footprint_leaves_the_shoulder_rows_unloaded():
    t, snap = loads_after_rolling(FootprintParams(width_m=0.1))
    assert np.all(np.abs(snap["y_m"]) <= 0.05 + 1e-12)
    assert np.any(np.abs(snap["y_m"]) > 0.04)


@pytest.mark.parametrize("bad, field", [
    (dict(shape="circle"), "footprint.shape"),
    (dict(shape="map"), "footprint.pressure_map_csv"),
    (dict(pressure_Pa=-1.0), "footprint.pressure_Pa"),
    (dict(inlet_gradient=2.0), "footprint.inlet_gradient"),
])
def test_bad_footprint_names_the_field(bad, field):
    with pytest.raises(ParameterError) as err:
        TireParams.from_dict({"footprint": bad})
    assert err.value.field == field


def test_map_that_is_not_a_grid_is_refused(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("1,2,x\n")
    with pytest.raises(ParameterError, match="pressure_map_csv"):
        footprint_geometry(dc.replace(FootprintParams(), shape="map", pressure_map_csv=str(path)), LatticeParams())
