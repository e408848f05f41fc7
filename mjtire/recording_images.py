"""The tire as pictures for recordings: lattice and footprint images, colour bars.

Pure numpy (no rerun): `mjtire.recording` logs what these functions return.

Picture coordinates are metres seen from above the road, drawn in a 2D view
whose screen y points down: screen x = footprint x (along the heading, > 0
ahead of the footprint centre, increasing to the right), screen y = -y
(so the tire's left, +y in ISO 8855, is at the top).  An image's top-left
corner and pixel size in those coordinates (`Picture.origin_m`,
`Picture.pixel_m`) place it at its real aspect ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Picture", "colormap", "colorbar", "lattice_pictures", "footprint_pictures", "is_roundoff", "nice_ceil"]

# Viridis at 9 evenly spaced stops (matplotlib's table), for sequential quantities.
_VIRIDIS = np.array([
    [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
    [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]], dtype=float)
# Blue - white - red (matplotlib's RdBu reversed, 5 stops), for signed quantities.
_DIVERGING = np.array([[33, 102, 172], [146, 197, 222], [247, 247, 247], [244, 165, 130], [178, 24, 43]], dtype=float)


def is_roundoff(values, scale: float, rel: float = 1e-9) -> bool:
    """True when every value is zero to round-off: max |value| <= rel * scale
    (scale: a magnitude of the same unit the quantity would have if it were real,
    e.g. the load times the radius for a moment).  NaNs are ignored; an empty or
    all-NaN input is round-off."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return (not len(v)) or float(np.max(np.abs(v))) <= rel * max(abs(float(scale)), 1e-300)


def colormap(values, lo: float, hi: float, kind: str = "viridis") -> np.ndarray:
    """RGBA uint8 (..., 4) of values mapped linearly from [lo, hi] (clipped); NaN -> transparent."""
    table = _VIRIDIS if kind == "viridis" else _DIVERGING
    v = np.asarray(values, dtype=float)
    f = np.clip((v - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros(v.shape)
    f = np.where(np.isfinite(f), f, 0.0)
    stops = np.linspace(0.0, 1.0, len(table))
    rgb = np.stack([np.interp(f, stops, table[:, c]) for c in range(3)], axis=-1)
    alpha = np.where(np.isfinite(v), 255.0, 0.0)[..., None]
    return np.concatenate([rgb, alpha], axis=-1).round().astype(np.uint8)


@dataclass(frozen=True)
class Picture:
    """An RGBA image placed in picture coordinates (module docstring).

    rgba: (rows, cols, 4) uint8; origin_m: screen (x, y) of the top-left
    corner (m); pixel_m: (width, height) of one pixel (m); lo, hi: the values
    at the ends of its colour scale, in `unit`; kind: "viridis" or "diverging".
    """

    name: str
    rgba: np.ndarray
    origin_m: tuple[float, float]
    pixel_m: tuple[float, float]
    lo: float
    hi: float
    unit: str
    kind: str

    @property
    def size_m(self) -> tuple[float, float]:
        return self.rgba.shape[1] * self.pixel_m[0], self.rgba.shape[0] * self.pixel_m[1]


def colorbar(pic: Picture, steps: int = 32, gap_m: float | None = None) -> tuple[Picture, list, list[str]]:
    """A vertical colour bar to the right of `pic` (hi at the top), with the
    screen positions and texts of its end labels."""
    w, h = pic.size_m
    gap = 0.04 * w if gap_m is None else gap_m
    vals = np.linspace(pic.hi, pic.lo, steps)[:, None]
    bar = colormap(vals, pic.lo, pic.hi, pic.kind)
    px = (0.03 * w, h / steps)
    x0 = pic.origin_m[0] + w + gap
    bp = Picture(pic.name + "_scale", bar, (x0, pic.origin_m[1]), px, pic.lo, pic.hi, pic.unit, pic.kind)
    # Rerun centres a label on its point: the ends' labels go above and below the bar.
    xl = x0 + 0.5 * px[0]
    pos = [(xl, pic.origin_m[1] - 0.12 * h), (xl, pic.origin_m[1] + 1.12 * h)]
    return bp, pos, [f"{pic.hi:+.3g} {pic.unit}" if pic.kind != "viridis" else f"{pic.hi:.3g} {pic.unit}",
                     f"{pic.lo:+.3g} {pic.unit}" if pic.kind != "viridis" else f"{pic.lo:.3g} {pic.unit}"]


def _symmetric(a: np.ndarray) -> float:
    m = float(np.nanmax(np.abs(a))) if np.any(np.isfinite(a)) else 0.0
    return m if m > 0 else 1.0


def lattice_pictures(x_m: np.ndarray, y_m: np.ndarray, ux_m: np.ndarray, uy_m: np.ndarray, dy_row_m=None,
                     gap_m: float | None = None) -> list[Picture]:
    """The body displacement unrolled around the circumference: u_x and u_y (mm) as two
    images, u_x above u_y, each on a viridis scale from its smallest to its largest value
    (braking pulls the whole belt back; the scale shows what varies around it).  u_y is
    left out when it is zero to round-off against u_x (pure braking).

    x_m, y_m, ux_m, uy_m: (nx, ny) arrays of `Tire.block_positions()` and
    `Tire.body_displacement()`; dy_row_m: the rows' widths (m; default from y).
    Columns are put in order of x (the footprint at x = 0 in the middle), rows
    repeated so that a pixel is about as tall as it is wide.
    """
    x = np.asarray(x_m, float)
    order = np.argsort(x[:, 0])
    xs = x[order, 0]
    dx = float(np.median(np.diff(xs))) if len(xs) > 1 else 0.02
    y = np.asarray(y_m, float)[0]
    if dy_row_m is None:
        dy = np.diff(y).mean() * np.ones(len(y)) if len(y) > 1 else np.array([dx])
    else:
        dy = np.asarray(dy_row_m, float)
    rep = np.maximum(1, np.round(dy / dx).astype(int))
    rows = np.repeat(np.arange(len(y))[::-1], rep[::-1])  # +y (left) at the top
    height = float(dy.sum())
    px = (dx, height / len(rows))
    gap = 0.25 * height if gap_m is None else gap_m
    out = []
    fields = [("u_x", np.asarray(ux_m, float)), ("u_y", np.asarray(uy_m, float))]
    if is_roundoff(fields[1][1], _symmetric(fields[0][1]), rel=1e-6):
        fields = fields[:1]
    for i, (name, u) in enumerate(fields):
        img = 1e3 * u[order].T[rows]
        lo, hi = float(np.min(img)), float(np.max(img))
        if hi - lo < 1e-9 * max(abs(hi), 1e-12):
            lo, hi = lo - 0.5, hi + 0.5
        # A fixed origin (the columns' x shift by less than a pixel as the tire rolls): the
        # placement is logged once, not per snapshot.
        origin = (-0.5 * len(xs) * dx, float(-(y.max() + 0.5 * dy[-1])) + i * (height + gap))
        out.append(Picture(name, colormap(img, lo, hi), origin, px, lo, hi, "mm", "viridis"))
    return out


def nice_ceil(x: float) -> float:
    """The smallest of 1, 2, 2.5, 5 times a power of ten that is >= x (x > 0)."""
    if not x > 0:
        return 1.0
    e = 10.0 ** math.floor(math.log10(x))
    return next(m * e for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * e >= x * (1 - 1e-12))


def footprint_pictures(snap: dict, pitch_m: float, row_y_m, half_window_m: float, row_width_m: float | None = None,
                       sliding_mps: float = 0.02, gap_m: float | None = None,
                       hi_kPa: float | None = None) -> tuple[list[Picture], np.ndarray]:
    """The footprint's normal pressure and friction stress magnitude |sigma| (kPa) as
    images at the footprint's real aspect (pressure, stress, side by side), then the state of
    each column in contact (orange: sliding, sliding speed > sliding_mps; dark blue:
    gripping), and the screen positions of the sliding columns.

    snap: `Tire.tread_snapshot()`; pitch_m: the tread columns' pitch;
    row_y_m: the tread rows' lateral positions (m); half_window_m: the image
    spans footprint x in [-half_window_m, half_window_m] (fixed over a run, so
    that frames line up); hi_kPa: the top of both colour scales (one scale,
    so that |sigma| reads against p; default each image's own largest value).
    Columns out of contact are transparent.
    """
    ry = np.asarray(row_y_m, float)
    ny = len(ry)
    wrow = float(np.median(np.diff(ry))) if ny > 1 and row_width_m is None else (row_width_m or 0.03)
    ncol = max(int(math.ceil(2 * half_window_m / pitch_m)), 1)
    x0 = -0.5 * ncol * pitch_m
    xs, rows = np.asarray(snap["x_m"], float), np.asarray(snap["row"], int)
    cols = np.floor((xs - x0) / pitch_m).astype(int)
    inside = (cols >= 0) & (cols < ncol)
    r_img = ny - 1 - rows[inside]
    c_img = cols[inside]
    width = ncol * pitch_m
    gap = 0.5 * width if gap_m is None else gap_m  # room for the colour bar
    top = -(float(ry.max()) + 0.5 * wrow)
    out = []
    fields = (("pressure", np.asarray(snap["pressure_Pa"], float)),
              ("shear", np.hypot(np.asarray(snap["stress_x_Pa"], float), np.asarray(snap["stress_y_Pa"], float))))
    for i, (name, v) in enumerate(fields):
        img = np.full((ny, ncol), np.nan)
        img[r_img, c_img] = 1e-3 * v[inside]
        hi = float(np.nanmax(img)) if np.any(np.isfinite(img)) else 0.0
        hi = hi_kPa if hi_kPa is not None else (hi if hi > 0 else 1.0)
        out.append(Picture(name, colormap(img, 0.0, hi), (x0 + i * (width + gap), top), (pitch_m, wrow), 0.0, hi,
                           "kPa", "viridis"))
    nu = np.asarray(snap.get("sliding_speed_mps", np.zeros(len(xs))), float)
    slide = inside & (nu > sliding_mps)
    state = np.zeros((ny, ncol, 4), np.uint8)
    state[r_img, c_img] = np.where((nu[inside] > sliding_mps)[:, None], [[255, 127, 14, 255]], [[40, 50, 110, 255]])
    out.append(Picture("sliding", state, (x0 + 2 * (width + gap), top), (pitch_m, wrow), 0.0, 1.0, "", "state"))
    sx = x0 + 2 * (width + gap) + (cols[slide] + 0.5) * pitch_m
    sy = top + (ny - 1 - rows[slide] + 0.5) * wrow
    return out, np.c_[sx, sy]
