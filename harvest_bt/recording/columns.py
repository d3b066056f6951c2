"""Rows kept in memory and sent as columns, for what is logged at every step.

Body poses (~30 bodies at 25 Hz), tree statuses (every node, every tick) and the arms'
markers (IK target and tool, every few ticks) would
cost one ``RecordingStream.log`` call each, about 50-100 us apiece; buffering them
and sending each entity's rows with one ``send_columns`` call costs a list append per
row, and gives fewer, larger chunks (smaller files). The recorder flushes every
second (a live viewer) or ten seconds (a file only) of wall time, before anything that
must come after them, and on close.

Body poses are kept as one row of arrays per logged instant (every moving body's pose
and whether it moved, :meth:`ColumnBuffer.add_poses`) and split per body only at
:meth:`ColumnBuffer.flush`: a pose instant costs a few array copies instead of one
append per body. Each ``send_columns`` costs ~0.3 ms whatever its length, so fewer
flushes cost less.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import rerun as rr

from harvest_bt.recording.entities import SIM_TIME, TICK


@dataclass
class _Series:
    kind: str
    ticks: list[int | None] = field(default_factory=list)
    sims: list[float | None] = field(default_factory=list)
    values: list[Any] = field(default_factory=list)


@dataclass
class _PoseRows:
    """Poses of one list of bodies, one row per logged instant (see ``add_pose_block``).

    ``poses`` holds one (n, 7) float64 array per instant: position [m], then the
    quaternion (w, x, y, z); converted to float32 and x, y, z, w order at flush.
    """

    paths: list[str]
    ticks: list[int] = field(default_factory=list)
    sims: list[float] = field(default_factory=list)
    poses: list[np.ndarray] = field(default_factory=list)
    changed: list[np.ndarray] = field(default_factory=list)


class ColumnBuffer:
    """Buffered rows per entity path, sent with ``send_columns`` on :meth:`flush`.

    Args:
        stream: Where the columns go.
        max_rows: Flush by itself once this many rows are buffered.
    """

    def __init__(self, stream: rr.RecordingStream, max_rows: int = 20_000) -> None:
        self._stream = stream
        self._series: dict[str, _Series] = {}
        self._poses: dict[int, _PoseRows] = {}
        self._rows = 0
        self._max_rows = max_rows

    def __len__(self) -> int:
        return self._rows

    def _add(self, path: str, kind: str, tick: int | None, sim: float | None, value: Any) -> None:
        s = self._series.get(path)
        if s is None or s.kind != kind:
            if s is not None:
                self.flush()
            s = self._series[path] = _Series(kind)
        s.ticks.append(tick)
        s.sims.append(sim)
        s.values.append(value)
        self._rows += 1
        if self._rows >= self._max_rows:
            self.flush()

    def add_pose(
        self, path: str, tick: int | None, sim: float | None, translation: Any, quat_xyzw: Any
    ) -> None:
        """A body pose row (translation [m], quaternion x, y, z, w)."""
        self._add(path, "pose", tick, sim, (translation, quat_xyzw))

    def add_poses(
        self,
        paths: list[str],
        tick: int,
        sim: float,
        translations: np.ndarray,
        quats_xyzw: np.ndarray,
        changed: np.ndarray,
    ) -> None:
        """One instant of many bodies' poses: a row for body ``i`` where ``changed[i]``.

        Body ``i`` is the entity ``paths[i]``.

        Args:
            paths: Entity path per body; pass the same list object every time (rows are
                grouped by it).
            tick: Tick of the instant.
            sim: Sim time of the instant [s].
            translations: (n, 3) positions [m] (copied; sent as float32).
            quats_xyzw: (n, 4) quaternions x, y, z, w (copied; sent as float32).
            changed: (n,) bool: which bodies get a row.
        """
        q = np.asarray(quats_xyzw, dtype=np.float64)
        pose = np.concatenate((np.asarray(translations, dtype=np.float64), q[:, 3:], q[:, :3]), 1)
        self.add_pose_block(paths, tick, sim, pose, np.array(changed, dtype=bool))

    def add_pose_block(
        self, paths: list[str], tick: int, sim: float, pose: np.ndarray, changed: np.ndarray
    ) -> None:
        """As :meth:`add_poses`, from one (n, 7) array: position, quaternion (w, x, y, z).

        ``pose`` and ``changed`` (bool) are kept, not copied: the caller must not write
        to them afterwards (the recorder passes fresh arrays, or the same unchanged one
        again).
        """
        block = self._poses.get(id(paths))
        if block is None or block.paths is not paths:
            block = self._poses[id(paths)] = _PoseRows(paths)
        block.ticks.append(int(tick))
        block.sims.append(float(sim))
        block.poses.append(pose)
        block.changed.append(changed)
        self._rows += int(np.count_nonzero(changed))
        if self._rows >= self._max_rows:
            self.flush()

    def add_scalar(self, path: str, tick: int | None, sim: float | None, value: Any) -> None:
        """A scalar row: one number, or one number per series."""
        self._add(path, "scalar", tick, sim, value)

    def add_point(
        self,
        path: str,
        tick: int | None,
        sim: float | None,
        point: Any,
        radius: float,
        color: Any | None,
        label: str,
    ) -> None:
        """A marker row: one labelled point (position [m], radius [m], RGB or None).

        Rows with and without a colour or a label are different kinds (a change flushes
        first), so that each sent column has its components on every row.
        """
        kind = f"points:{int(color is not None)}{int(bool(label))}"
        self._add(path, kind, tick, sim, (point, radius, color, label))

    def add_colors(self, path: str, tick: int | None, sim: float | None, colors: list[Any]) -> None:
        """A row of graph-node colours (one RGBA per node)."""
        self._add(path, "colors", tick, sim, colors)

    def flush(self) -> None:
        """Send every buffered row; the buffer is empty afterwards."""
        series, self._series, self._rows = self._series, {}, 0
        poses, self._poses = self._poses, {}
        for block in poses.values():
            self._send_poses(block)
        for path, s in series.items():
            indexes = []
            if all(t is not None for t in s.ticks):
                indexes.append(rr.TimeColumn(TICK, sequence=np.asarray(s.ticks, dtype=np.int64)))
            if all(t is not None for t in s.sims):
                indexes.append(rr.TimeColumn(SIM_TIME, duration=np.asarray(s.sims, dtype=float)))
            if not indexes:  # nothing to index the rows by: keep the last one only
                indexes.append(rr.TimeColumn(TICK, sequence=[0]))
                s.values = s.values[-1:]
            self._stream.send_columns(path, indexes=indexes, columns=_columns(s))

    def _send_poses(self, block: _PoseRows) -> None:
        """Each body's rows of a pose block, one ``send_columns`` per body that moved."""
        if not block.ticks:
            return
        changed = np.stack(block.changed)  # (instants, bodies)
        poses = np.stack(block.poses)  # (instants, bodies, 7)
        translations = poses[:, :, :3].astype(np.float32)  # (instants, bodies, 3)
        quats = poses[:, :, [4, 5, 6, 3]].astype(np.float32)  # (instants, bodies, 4) xyzw
        ticks = np.asarray(block.ticks, dtype=np.int64)
        sims = np.asarray(block.sims, dtype=float)
        for i in np.flatnonzero(changed.any(axis=0)).tolist():
            rows = changed[:, i]
            self._stream.send_columns(
                block.paths[i],
                indexes=[
                    rr.TimeColumn(TICK, sequence=ticks[rows]),
                    rr.TimeColumn(SIM_TIME, duration=sims[rows]),
                ],
                columns=rr.Transform3D.columns(
                    translation=translations[rows, i], quaternion=quats[rows, i]
                ),
            )


def _columns(s: _Series) -> Any:
    if s.kind == "pose":
        return rr.Transform3D.columns(
            translation=np.asarray([v[0] for v in s.values], dtype=np.float32),
            quaternion=np.asarray([v[1] for v in s.values], dtype=np.float32),
        )
    if s.kind == "scalar":
        if all(type(v) is float for v in s.values):  # one number per row (most series)
            flat = np.asarray(s.values, dtype=np.float64)
            return rr.Scalars.columns(scalars=flat).partition([1] * len(flat))
        rows = [np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in s.values]
        flat = np.concatenate(rows) if rows else np.zeros(0)
        return rr.Scalars.columns(scalars=flat).partition([len(r) for r in rows])
    if s.kind.startswith("points:"):  # one point per row, as Recorder.log_marker logs it
        has_color, has_label = s.kind[-2] == "1", s.kind[-1] == "1"
        return rr.Points3D.columns(
            positions=np.asarray([v[0] for v in s.values], dtype=np.float32),
            radii=np.asarray([v[1] for v in s.values], dtype=np.float32),
            colors=[v[2] for v in s.values] if has_color else None,
            labels=[v[3] for v in s.values] if has_label else None,
            show_labels=[has_label] * len(s.values),
        ).partition([1] * len(s.values))
    if s.kind == "colors":
        flat = np.asarray([c for row in s.values for c in row], dtype=np.uint8)
        return rr.GraphNodes.columns(colors=flat).partition([len(row) for row in s.values])
    raise ValueError(f"unknown column kind {s.kind!r}")  # pragma: no cover - internal
