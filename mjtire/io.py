"""Atomic result files: write to a temporary file beside the target, then rename."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json_atomic(path: str | os.PathLike, data) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False, default=_jsonable) + "\n")


def write_csv_atomic(path: str | os.PathLike, columns: list[str], rows) -> None:
    lines = [",".join(columns)]
    lines += [",".join(_fmt(v) for v in row) for row in rows]
    write_text_atomic(path, "\n".join(lines) + "\n")


def _fmt(v) -> str:
    return f"{v:.9g}" if isinstance(v, float) else str(v)


def _jsonable(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def read_numeric_columns(path: str | os.PathLike, n_columns: int, what: str):
    """The first n_columns of a comma or whitespace separated numeric table.

    '#' starts a comment; one header line before the data is skipped.  Any
    other row that is not n_columns numbers raises ValueError naming `what`,
    the file and the line.
    """
    import numpy as np

    rows: list[list[float]] = []
    header_seen = False
    with open(path) as fh:
        for n, line in enumerate(fh, start=1):
            s = line.split("#", 1)[0].strip()
            if not s:
                continue
            parts = s.replace(",", " ").split()
            try:
                if len(parts) < n_columns:
                    raise ValueError
                rows.append([float(x) for x in parts[:n_columns]])
            except ValueError:
                if rows or header_seen:
                    raise ValueError(f"{what}: {path}:{n}: expected {n_columns} numbers, got {s!r}") from None
                header_seen = True
    if not rows:
        raise ValueError(f"{what}: {path}: no data rows")
    return np.asarray(rows, float)
