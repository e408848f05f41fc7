"""Check a recording's blueprint against its contents, as a person opening it would.

    from mjtire.recording_check import check_recording
    problems = check_recording("run.rrd")     # [] when every view shows data

Reads the .rrd back with rerun's own reader (`rerun.chunk.RrdReader`, no
viewer, no browser): the blueprint's views (class, origin, the entity query)
and the recording's entities with the components and time lines they hold.
A problem is a view with no entity holding data ("No data available." in
the viewer), an entity a view names that holds no data, a time series view
whose entities hold no scalars on the time panel's time line (an empty
plot), a plotted series that is zero to round-off (noise drawn as a
signal), curves drawn in a 2D view (no axes, y down: upside down), or a
recording without exactly one blueprint.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["View", "blueprint_views", "entity_contents", "view_entities", "scalar_max_abs", "check_recording"]

# Components that style or describe an entity without being data a view draws.
_STYLE = ("SeriesLines:", "SeriesPoints:", "ViewCoordinates:")
_VISUAL = ("Image:buffer", "Points2D:positions", "Points3D:positions", "Boxes3D:half_sizes", "Cylinders3D:radii",
           "Arrows3D:vectors", "LineStrips2D:strips", "LineStrips3D:strips")


@dataclass(frozen=True)
class View:
    """One view of a blueprint: its class ("TimeSeries", "2D", "3D", ...), name, origin
    and entity query (rerun's "+ /path/**" lines, $origin substituted)."""

    kind: str
    name: str
    origin: str
    query: tuple[str, ...]


@dataclass
class Contents:
    """What one entity holds: its components and the time lines they are on ("" = static)."""

    components: set[str] = field(default_factory=set)
    on: dict[str, set[str]] = field(default_factory=dict)  # component -> time lines

    @property
    def data(self) -> set[str]:
        return {c for c in self.components if ":" in c and not c.startswith(_STYLE)}


def _reader(path):
    from rerun.chunk import RrdReader

    return RrdReader(str(path))


def blueprint_views(path: str | Path) -> tuple[list[View], str | None, int]:
    """(views, time panel's time line, number of blueprints) of the last blueprint in the file."""
    r = _reader(path)
    bps = r.blueprints()
    if not bps:
        return [], None, 0
    rows: dict[str, dict] = {}
    for ch in r.stream(store=bps[-1]):
        rb = ch.to_record_batch()
        e = rb.schema.metadata.get(b"rerun:entity_path", b"").decode()
        d = rows.setdefault(e, {})
        for n in rb.schema.names:
            if ":" in n:
                d[n] = rb.column(n).to_pylist()[-1]
    views = []
    for e, d in rows.items():
        if re.fullmatch(r"/view/[0-9a-f-]+", e):
            kind = (d.get("ViewBlueprint:class_identifier") or ["?"])[0]
            origin = (d.get("ViewBlueprint:space_origin") or ["/"])[0]
            name = (d.get("ViewBlueprint:display_name") or [""])[0]
            q = (rows.get(e + "/ViewContents", {}).get("ViewContents:query") or ["$origin/**"])
            q = tuple(x.replace("$origin", origin.rstrip("/") or "") for x in q)
            views.append(View(kind, name, origin, q))
    tl = (rows.get("/time_panel", {}).get("TimePanelBlueprint:timeline") or [None])[0]
    return views, tl, len(bps)


def entity_contents(path: str | Path) -> dict[str, Contents]:
    """{entity: Contents} of the recording (its first recording store)."""
    out: dict[str, Contents] = {}
    for line in _reader(path).store().summary().splitlines():
        m = re.match(r"(\S+) rows=(\d+) static=(\w+) timelines=\[(.*?)\] cols=\[(.*)\]", line)
        if not m or int(m.group(2)) == 0:
            continue
        e, static = m.group(1), m.group(3) == "True"
        tls = [t.strip(" '") for t in m.group(4).split(",") if t.strip()]
        cols = [c.strip(" '") for c in m.group(5).split(",") if c.strip()]
        c = out.setdefault(e, Contents())
        for col in cols:
            if col in tls:
                continue
            c.components.add(col)
            c.on.setdefault(col, set()).update([""] if static else tls)
    return out


def _matches(entity: str, pattern: str) -> bool:
    if pattern.endswith("/**"):
        base = pattern[:-3].rstrip("/")
        return base == "" or entity == base or entity.startswith(base + "/")
    return entity == pattern


def view_entities(view: View, contents: dict[str, Contents]) -> list[str]:
    """The recording's entities that the view's query takes in."""
    inc = [q.removeprefix("+ ").strip() for q in view.query if not q.startswith("- ")]
    exc = [q.removeprefix("- ").strip() for q in view.query if q.startswith("- ")]
    return sorted(e for e in contents if any(_matches(e, p) for p in inc) and not any(_matches(e, p) for p in exc))


def scalar_max_abs(path: str | Path) -> dict[str, float]:
    """{entity: largest |value| of its Scalars} over the whole recording."""
    import numpy as np

    out: dict[str, float] = {}
    for ch in _reader(path).stream():
        rb = ch.to_record_batch()
        if "Scalars:scalars" not in rb.schema.names:
            continue
        e = rb.schema.metadata.get(b"rerun:entity_path", b"").decode()
        vals = rb.column("Scalars:scalars").flatten().to_numpy(zero_copy_only=False)
        vals = np.abs(vals[np.isfinite(vals)])
        out[e] = max(out.get(e, 0.0), float(vals.max()) if len(vals) else 0.0)
    return out


def check_recording(path: str | Path, noise_abs: float = 1e-9) -> list[str]:
    """Problems a person would see opening the recording (module docstring); [] if none.
    A plotted series whose every |value| <= noise_abs (SI units) is numerical noise."""
    views, timeline, n_bp = blueprint_views(path)
    contents = entity_contents(path)
    peaks = scalar_max_abs(path)
    problems = []
    if n_bp != 1:
        problems.append(f"{n_bp} blueprints in the file (expected 1)")
    if not views:
        problems.append("the blueprint has no views")
    for v in views:
        ents = view_entities(v, contents)
        with_data = [e for e in ents if contents[e].data]
        if not with_data:
            problems.append(f"view {v.name!r} ({v.kind}, {v.origin}) is empty")
            continue
        for q in v.query:
            p = q.removeprefix("+ ").strip()
            if not q.startswith("- ") and not p.endswith("**") and not (p in contents and contents[p].data):
                problems.append(f"view {v.name!r} names {p}, which holds no data")
        if v.kind == "TimeSeries":
            on_tl = [e for e in with_data if timeline in contents[e].on.get("Scalars:scalars", set())]
            if not on_tl:
                problems.append(f"view {v.name!r} has no scalars on the time line {timeline!r}")
            for e in with_data:
                if e in peaks and peaks[e] <= noise_abs:
                    problems.append(f"view {v.name!r} plots {e}, zero to round-off (max |value| {peaks[e]:.3g})")
        elif v.kind in ("2D", "3D"):
            if not any(c in contents[e].components for e in with_data for c in _VISUAL):
                problems.append(f"view {v.name!r} ({v.kind}) has nothing to draw")
            comps = {c for e in with_data for c in contents[e].components}
            if v.kind == "2D" and "LineStrips2D:strips" in comps and "Image:buffer" not in comps:
                problems.append(f"view {v.name!r} draws curves in a 2D view (no axes, y pointing down)")
    return problems
