"""The heat's pictures for recordings (mjtire.recording_heat): placed where the material is."""

import math

import numpy as np

from mjtire.params import FrictionParams, TireParams
from mjtire.recording_heat import footprint_temperature_picture, ring_picture, temperature_scale
from mjtire.thermal import TireHeat
from mjtire.tire import Tire


def _heated_tire(psi_rad):
    tire = Tire(TireParams(friction=FrictionParams(compound="passenger_wide", temperature_C=20.0)))
    heat = TireHeat.for_tire(tire, initial_C=20.0, air_C=20.0, road_C=20.0)
    heat.couple(tire)
    heat.ring.psi_rad = psi_rad
    return tire, heat


def test_the_strip_puts_the_cell_under_the_footprint_at_x_0_whatever_the_rings_angle():
    """One hot cell, the one under the footprint's centre: in the strip it lies at x = 0 (within a
    cell) however far the ring has turned, in every row; the scale spans its temperature."""
    for psi in (0.1, 2.0, 5.9):
        tire, heat = _heated_tire(psi)
        r = heat.ring
        j = int(psi / (2 * math.pi) * r.params.n_cells)
        r.surface_C[:, j] = 60.0
        lo, hi = temperature_scale(r.surface_C)
        assert lo <= 20.0 and hi >= 60.0
        pic = ring_picture(heat, tire, lo, hi)
        assert pic.rgba.shape[:2] == (r.n_rows, r.params.n_cells)
        col = int(np.argmax(pic.rgba[0, :, :3].astype(int).sum(axis=1)))  # viridis: hot is bright
        x = pic.origin_m[0] + (col + 0.5) * pic.pixel_m[0]
        assert abs(x) <= 1.01 * pic.pixel_m[0]
        assert np.all(pic.rgba[:, col] == pic.rgba[0, col])
        assert abs(pic.size_m[0] - 2 * math.pi * r.radius_m) < 1e-9  # the ring's real circumference


def test_the_footprint_picture_shows_each_rows_friction_temperature():
    """After a thermal update the laws' T0 follow the ring: a hot row in the ring is the hot row of
    the footprint picture, below the strip."""
    tire, heat = _heated_tire(1.0)
    heat.ring.surface_C[2] = 80.0
    heat.update_friction(tire)
    lo, hi = temperature_scale(heat.ring.surface_C)
    ring = ring_picture(heat, tire, lo, hi)
    fp = footprint_temperature_picture(tire, ring, lo, hi)
    bright = fp.rgba[:, :, :3].astype(int).sum(axis=2).mean(axis=1)
    ring_bright = ring.rgba[:, :, :3].astype(int).sum(axis=2).mean(axis=1)
    assert int(np.argmax(bright)) == int(np.argmax(ring_bright))
    assert fp.origin_m[1] > ring.origin_m[1] + ring.size_m[1]
