"""Progress bars for long runs and sweeps (tqdm), quiet unless stderr is a terminal.

    with progress_bar(n_points, "sweep") as bar:
        for ...:
            bar.update()            # one more point done

    with progress_bar(None, "ABS run", unit="s") as bar:   # a fraction of the run
        bar.set(t / t_end)

`progress_bar(total, desc)` returns a `ProgressBar`: `update(n=1)` adds n
units of `total`; `set(fraction)` moves to fraction * total (total 1 when
None, so a fraction of the run is shown in per cent); `close()` ends the
bar.  It draws on stderr only when stderr is a terminal (`enabled=None`,
the default), or when ``MJTIRE_PROGRESS=1``; ``MJTIRE_PROGRESS=0`` silences
it.  When silent, or when tqdm is missing, every method is a cheap no-op.
"""

from __future__ import annotations

import os
import sys

__all__ = ["ProgressBar", "progress_bar", "progress_enabled"]


def progress_enabled(stream=None) -> bool:
    """Whether a bar would draw: MJTIRE_PROGRESS=1/0 forces it, else stderr must be a TTY."""
    env = os.environ.get("MJTIRE_PROGRESS", "").strip().lower()
    if env in ("1", "true", "yes", "on"):
        return True
    if env in ("0", "false", "no", "off"):
        return False
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class ProgressBar:
    """A tqdm bar, or nothing when disabled; see the module docstring."""

    def __init__(self, total: float | None = None, desc: str = "", unit: str = "it", enabled: bool | None = None,
                 stream=None):
        self.total = 1.0 if total is None else total
        self.fraction_mode = total is None
        self.n = 0.0
        self._bar = None
        stream = sys.stderr if stream is None else stream
        if enabled is None:
            enabled = progress_enabled(stream)
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                fmt = "{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]" if self.fraction_mode else None
                self._bar = tqdm(total=self.total, desc=desc, unit=unit, file=stream, dynamic_ncols=True,
                                 leave=True, bar_format=fmt, mininterval=0.2)

    @property
    def enabled(self) -> bool:
        return self._bar is not None

    def update(self, n: float = 1) -> None:
        """n more units done."""
        self.n += n
        if self._bar is not None:
            self._bar.update(n)

    def set(self, fraction: float) -> None:
        """Move to fraction (0..1) of the total; never backwards."""
        target = min(max(float(fraction), 0.0), 1.0) * self.total
        if target > self.n:
            self.update(target - self.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


def progress_bar(total: float | None = None, desc: str = "", unit: str = "it", enabled: bool | None = None,
                 stream=None) -> ProgressBar:
    """A `ProgressBar` over `total` units (None: a fraction of the run)."""
    return ProgressBar(total, desc, unit, enabled, stream)
