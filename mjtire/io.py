"""Result files and user files: atomic writes (a temporary file beside the
target, then rename), text reads with a one-line error for binary or
mis-encoded content, and output paths checked before any work starts."""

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
    try:
        text = read_text_file(path, what)
    except _user_error() as exc:
        raise ValueError(f"{what}: {exc.problem}") from None
    for n, line in enumerate(text.splitlines(), start=1):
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


def _user_error():
    from .params import ParameterError

    return ParameterError


def read_text_file(path: str | os.PathLike, field: str) -> str:
    """A user's text file (UTF-8); ParameterError(field, ...) if it is missing, a
    directory, binary (NUL bytes) or not UTF-8 (UTF-16 included)."""
    from .params import ParameterError

    path = Path(path)
    if path.is_dir():
        raise ParameterError(field, f"{path} is a directory, not a file")
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ParameterError(field, f"no such file: {path}") from None
    except OSError as exc:
        raise ParameterError(field, f"{path}: cannot read ({exc.strerror or exc})") from None
    if b"\0" in raw:
        raise ParameterError(field, f"{path} is not a text file (binary content)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(field, f"{path} is not UTF-8 text (byte {exc.start})") from None


_VIRTUAL_FS = ("/proc", "/sys", "/dev")


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _probe_writable(directory: Path, field: str, target: Path) -> None:
    from .params import ParameterError

    try:
        fd, tmp = tempfile.mkstemp(prefix=".mjtire-probe.", dir=directory)
    except OSError as exc:
        raise ParameterError(field, f"{target}: cannot write in {directory} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(tmp)


def _check_place(path: Path, field: str) -> Path:
    """The absolute path, after refusing kernel virtual filesystems and paths under a file."""
    from .params import ParameterError

    if not str(path):
        raise ParameterError(field, "must be a path")
    path = Path(os.path.abspath(path))
    real = Path(os.path.realpath(_nearest_existing(path)))
    if any(real == Path(v) or Path(v) in real.parents for v in _VIRTUAL_FS):
        raise ParameterError(field, f"{path} is in a kernel virtual filesystem ({real})")
    return path


def check_output_dir(path: str | os.PathLike, field: str = "--out") -> None:
    """A result directory that can be created or written: not a file, not under a
    file, not in /proc, /sys or /dev.  Creates nothing (a probe file is removed)."""
    from .params import ParameterError

    path = _check_place(Path(path), field)
    if path.exists() and not path.is_dir():
        raise ParameterError(field, f"{path} is a file, not a directory")
    base = _nearest_existing(path)
    if not base.is_dir():
        raise ParameterError(field, f"{path}: {base} is a file, not a directory")
    _probe_writable(base, field, path)


def check_output_file(path: str | os.PathLike, field: str) -> None:
    """A result file that can be written: not a directory, its directory creatable and writable."""
    from .params import ParameterError

    path = _check_place(Path(path), field)
    if path.is_dir():
        raise ParameterError(field, f"{path} is a directory, not a file")
    base = _nearest_existing(path.parent)
    if not base.is_dir():
        raise ParameterError(field, f"{path}: {base} is a file, not a directory")
    _probe_writable(base, field, path)
