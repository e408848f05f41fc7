"""Magic Formula property files (`.tir`, TNO/MF-Tyre and Adams layout): read and write.

A `.tir` file is a list of sections (`[NAME]`) of `KEY = value` lines; `$`
starts a comment (to the end of the line), `!` a comment line, and a
section such as `[SHAPE]` may hold a bare table (`{radial width}` and rows
of numbers), which is kept as text.  Values are numbers or quoted strings.

    tir = read_tir("tire.tir")          # TirFile
    tir.get("FNOMIN")                   # 4000.0 (keys are case-insensitive)
    tir.coefficients()                  # {KEY: number} over all sections
    write_tir("out.tir", tir)           # atomic

`TirFile.sections` keeps the order of sections and keys, so a file written
back parses to the same values.  A file that does not parse raises
`TirError` naming the file and line; `TirError` is a `ParameterError`, so
the CLI prints one line and exits 2.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from .io import write_text_atomic
from .params import ParameterError

_SECTION = re.compile(r"^\[([A-Za-z0-9_]+)\]$")
_KEY = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.*)$")


class TirError(ParameterError):
    """A .tir file is missing, does not parse, or lacks a coefficient the caller needs."""


@dataclass
class TirFile:
    """The sections of a .tir file: {SECTION: {KEY: float | str}} in file order (names upper case)."""

    sections: dict[str, dict[str, float | str]] = field(default_factory=dict)
    tables: dict[str, list[str]] = field(default_factory=dict)
    """Bare rows of table sections such as [SHAPE], as text."""
    comments: dict[tuple[str, str], str] = field(default_factory=dict)
    """(SECTION, KEY) -> the comment after the value (written back after `$`)."""
    path: str = ""

    def get(self, key: str, default=None):
        key = key.upper()
        for sec in self.sections.values():
            if key in sec:
                return sec[key]
        return default

    def number(self, key: str, default: float | None = None) -> float:
        """A numeric entry; TirError when it is missing (without default) or not a number."""
        v = self.get(key, default)
        if v is None:
            raise TirError(f"{self.path or 'tir'}: {key.upper()}", "missing")
        if isinstance(v, str):
            raise TirError(f"{self.path or 'tir'}: {key.upper()}", f"must be a number, got {v!r}")
        return float(v)

    def coefficients(self) -> dict[str, float]:
        """Every numeric entry over all sections ({KEY: value}; the first wins on a repeat)."""
        out: dict[str, float] = {}
        for sec in self.sections.values():
            for k, v in sec.items():
                if not isinstance(v, str) and k not in out:
                    out[k] = float(v)
        return out

    def set(self, section: str, key: str, value: float | str, comment: str = "") -> None:
        section, key = section.upper(), key.upper()
        self.sections.setdefault(section, {})[key] = value
        if comment:
            self.comments[(section, key)] = comment


def _value(text: str, where: str):
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        return text[1:-1]
    try:
        v = float(text)
    except ValueError:
        raise TirError(where, f"expected a number or a quoted string, got {text!r}") from None
    if not math.isfinite(v):
        raise TirError(where, f"must be finite, got {text!r}")
    return v


def parse_tir(text: str, path: str = "tir") -> TirFile:
    tir = TirFile(path=str(path))
    section = None
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("!") or line.startswith("$"):
            continue
        body, _, comment = line.partition("$")
        body = body.strip()
        if not body:
            continue
        m = _SECTION.match(body)
        if m:
            section = m.group(1).upper()
            tir.sections.setdefault(section, {})
            continue
        m = _KEY.match(body)
        if m:
            if section is None:
                raise TirError(f"{path}:{n}", f"{m.group(1)} comes before any [SECTION]")
            key = m.group(1).upper()
            tir.sections[section][key] = _value(m.group(2), f"{path}:{n}: {key}")
            if comment.strip():
                tir.comments[(section, key)] = comment.strip()
            continue
        if section is not None and (body.startswith("{") or _is_numbers(body)):
            tir.tables.setdefault(section, []).append(body)
            continue
        raise TirError(f"{path}:{n}", f"not a [SECTION], KEY = value or table row: {body[:60]!r}")
    if not tir.sections:
        raise TirError(str(path), "no [SECTION] found; not a .tir file")
    return tir


def _is_numbers(text: str) -> bool:
    try:
        [float(x) for x in text.split()]
        return True
    except ValueError:
        return False


def read_tir(path: str | Path) -> TirFile:
    path = Path(path)
    if not path.is_file():
        raise TirError(str(path), "no such file")
    try:
        text = path.read_text(errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise TirError(str(path), f"cannot read ({exc})") from None
    return parse_tir(text, str(path))


def _fmt(v) -> str:
    if isinstance(v, str):
        return f"'{v}'"
    v = float(v)
    if v == int(v) and abs(v) < 1e12:
        return str(int(v))
    return repr(v)  # shortest text that reads back to the same float


def format_tir(tir: TirFile, header: list[str] = ()) -> str:
    lines = []
    for name, entries in tir.sections.items():
        lines.append(f"${'-' * (72 - len(name))}{name.lower()}")
        lines.append(f"[{name}]")
        if name == "MDI_HEADER":
            for k, v in entries.items():
                lines.append(f"{k:<25}= {_fmt(v)}")
            lines += [f"! : COMMENT : {h}" for h in header]
            continue
        for k, v in entries.items():
            c = tir.comments.get((name, k), "")
            lines.append((f"{k:<25}= {_fmt(v):<24}" + (f" ${c}" if c else "")).rstrip())
        lines += tir.tables.get(name, [])
    return "\n".join(lines) + "\n"


def write_tir(path: str | Path, tir: TirFile, header: list[str] = ()) -> None:
    """Write atomically; `header` lines go into [MDI_HEADER] as `! : COMMENT :` lines."""
    write_text_atomic(path, format_tir(tir, header))
