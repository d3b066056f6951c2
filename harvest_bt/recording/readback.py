"""Read a harvest-bt .rrd back: entity paths, text logs and scalars, in log order.

Uses Rerun's own reader (``rerun.chunk.RrdReader``). Tests and the replay tool use it
to check what a run recorded::

    rec = read_recording("run.rrd")
    rec.entity_paths                   # {"/world/bodies/base", "/primitives/right", ...}
    rec.texts("primitives/right")      # [LoggedRow(tick=12, sim_time=1.2, value="{...}")]
    rec.latest_at("tree/status/Root", "Scalars:scalars", tick=7)
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rerun.chunk import RrdReader

from primitives.exceptions import RecordingError

_ROW_ID = "rerun.controls.RowId"
_TIMELINES = ("tick", "sim_time", "log_time", "log_tick")
#: Components that hold one value per row: read back unwrapped (a str, not [str]).
_MONO = ("TextLog:text", "TextLog:level", "TextDocument:text", "TextDocument:media_type")


@dataclass(frozen=True)
class LoggedRow:
    """One logged value of one component.

    Attributes:
        tick: Tree tick, or None when not on the tick timeline (or static).
        sim_time: Simulated time in [s], or None.
        value: The component's value: a list (one item per instance), except text-log
            and text-document fields, read back as one str.
        row_id: Rerun's row id (orders rows as they were logged).
    """

    tick: int | None
    sim_time: float | None
    value: Any
    row_id: bytes


@dataclass
class Recording:
    """What an .rrd holds, per entity and component, rows sorted in log order.

    Attributes:
        path: The file read.
        entity_paths: Every entity path with data (leading ``/``).
        static_paths: The entities with static data.
        blueprints: Number of blueprint stores in the file.
        rows: ``(entity path, component) -> rows``.
    """

    path: Path
    entity_paths: set[str] = field(default_factory=set)
    static_paths: set[str] = field(default_factory=set)
    blueprints: int = 0
    rows: dict[tuple[str, str], list[LoggedRow]] = field(default_factory=dict)

    def component(self, entity: str, component: str) -> list[LoggedRow]:
        """Rows of one component of one entity (``/`` prefix optional)."""
        return self.rows.get((_norm(entity), component), [])

    def texts(self, entity: str) -> list[LoggedRow]:
        """Text-log rows of an entity, values as str."""
        return self.component(entity, "TextLog:text")

    def scalars(self, entity: str) -> list[LoggedRow]:
        """Scalar rows of an entity, values as lists of floats."""
        return self.component(entity, "Scalars:scalars")

    def components_of(self, entity: str) -> set[str]:
        """Names of the components logged on an entity."""
        e = _norm(entity)
        return {c for (p, c) in self.rows if p == e}

    def latest_at(self, entity: str, component: str, *, tick: int) -> Any | None:
        """Value of a component as the viewer shows it at ``tick`` (latest at or before)."""
        best: LoggedRow | None = None
        for row in self.component(entity, component):
            if (
                row.tick is not None
                and row.tick <= tick
                and (best is None or row.tick >= best.tick)
            ):
                best = row
        return None if best is None else best.value


def read_recording(path: str | Path) -> Recording:
    """Read every chunk of the first recording store of an .rrd file.

    Raises:
        RecordingError: The file is missing or not a readable .rrd.
    """
    p = Path(path)
    if not p.is_file():
        raise RecordingError(f"{p}: no such recording file", where=str(p))
    try:
        reader = RrdReader(p)
        blueprints = len(reader.blueprints())
        chunks = reader.stream().to_chunks()
    except Exception as exc:  # the reader raises plain ValueError/OSError
        raise RecordingError(f"{p}: not a readable .rrd: {exc}", where=str(p)) from exc
    out = Recording(path=p, blueprints=blueprints)
    grouped: dict[tuple[str, str], list[LoggedRow]] = defaultdict(list)
    for chunk in chunks:
        entity = str(chunk.entity_path)
        if entity.startswith("/__"):
            continue
        out.entity_paths.add(entity)
        if chunk.is_static:
            out.static_paths.add(entity)
        batch = chunk.to_record_batch()
        names = batch.schema.names
        ticks = batch.column("tick").to_pylist() if "tick" in names else None
        sims = (
            [
                None if v is None else v / 1e9
                for v in batch.column("sim_time").cast("int64").to_pylist()
            ]
            if "sim_time" in names
            else None
        )
        row_ids = batch.column(_ROW_ID).to_pylist()
        for name in names:
            if name == _ROW_ID or name in _TIMELINES:
                continue
            values = batch.column(name).to_pylist()
            for i, value in enumerate(values):
                if value is None:
                    continue
                if name in _MONO and isinstance(value, list) and len(value) == 1:
                    value = value[0]
                grouped[(entity, name)].append(
                    LoggedRow(
                        tick=ticks[i] if ticks is not None else None,
                        sim_time=sims[i] if sims is not None else None,
                        value=value,
                        row_id=row_ids[i],
                    )
                )
    out.rows = {k: sorted(v, key=lambda r: r.row_id) for k, v in grouped.items()}
    return out


def _norm(entity: str) -> str:
    return entity if entity.startswith("/") else f"/{entity}"
