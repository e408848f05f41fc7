"""The tire's heat as pictures for recordings (pure numpy; `mjtire.recording` logs them).

- `ring_picture`: the tread ring's surface temperature (C) unrolled around the
  circumference as a coloured strip, x along the heading with the footprint's
  centre at 0 (the material there now), the tire's left at the top, one pixel
  per ring cell and tread row, at the ring's real size.
- `footprint_temperature_picture`: the T0 each tread row's friction law takes
  at each road-surface probe (`Tire.surface_probe_x_m`, the temperature bins
  the thermal model set), drawn below the strip at the footprint's length.

Both share one colour scale (`temperature_scale`), so that the footprint's
temperatures read against the ring's.  Picture coordinates as in
`mjtire.recording_images`.
"""

from __future__ import annotations

import math

import numpy as np

from .recording_images import Picture, colormap


class WithHeat:
    """An element (a `TireElement`, or anything with `.tire`) carrying its tire's heat
    (`mjtire.thermal.TireHeat`) for the recorder; every other attribute is the element's."""

    def __init__(self, element, heat):
        self._element, self.heat = element, heat

    def __getattr__(self, name):
        return getattr(self._element, name)


def temperature_scale(*arrays, min_span_K: float = 2.0) -> tuple[float, float]:
    """(lo, hi) in C: whole degrees around the values, at least `min_span_K` apart."""
    v = np.concatenate([np.ravel(np.asarray(a, float)) for a in arrays])
    lo, hi = math.floor(float(np.min(v))), math.ceil(float(np.max(v)))
    if hi - lo < min_span_K:
        mid = 0.5 * (lo + hi)
        lo, hi = math.floor(mid - 0.5 * min_span_K), math.ceil(mid + 0.5 * min_span_K)
    return float(lo), float(hi)


def _row_order(tire, n_rows: int) -> np.ndarray:
    """Tread rows from the tire's left (+y, top of the picture) to its right."""
    y = getattr(getattr(tire, "footprint", None), "row_y_m", None)
    if y is None or len(y) != n_rows:
        return np.arange(n_rows)[::-1]
    return np.argsort(np.asarray(y, float))[::-1]


def ring_picture(heat, tire, lo: float, hi: float) -> Picture:
    """The ring's surface temperature (C) around the circumference (module docstring)."""
    r = heat.ring
    n = r.params.n_cells
    width = 2.0 * math.pi / n
    # Each cell's centre relative to the footprint's centre, wrapped to [-pi, pi).
    rel = ((np.arange(n) + 0.5) * width - r.psi_rad + math.pi) % (2.0 * math.pi) - math.pi
    order = np.argsort(rel)
    rows = _row_order(tire, r.n_rows)
    img = r.surface_C[rows][:, order]
    row_m = float(tire.params.lattice.tread_width_m) / r.n_rows
    px = (width * r.radius_m, row_m)
    origin = (-math.pi * r.radius_m, -0.5 * r.n_rows * row_m)
    return Picture("ring", colormap(img, lo, hi), origin, px, lo, hi, "C", "viridis")


def footprint_temperatures_C(tire) -> np.ndarray:
    """(ny_tread, probes): the T0 (C) of each tread row's friction law at each surface probe."""
    return np.asarray(tire.temperature_grid_C, float)[np.asarray(tire.temperature_bins)]


def footprint_temperature_picture(tire, ring: Picture, lo: float, hi: float) -> Picture:
    """The friction laws' T0 over the footprint (module docstring), below `ring`."""
    T = footprint_temperatures_C(tire)
    rows = _row_order(tire, T.shape[0])
    x = np.asarray(tire.surface_probe_x_m(), float)
    dx = float(x[1] - x[0]) if len(x) > 1 else 0.01
    w, h = ring.size_m
    origin = (float(x[0]) - 0.5 * dx, ring.origin_m[1] + 1.35 * h)
    return Picture("footprint", colormap(T[rows], lo, hi), origin, (dx, ring.pixel_m[1]), lo, hi, "C", "viridis")
