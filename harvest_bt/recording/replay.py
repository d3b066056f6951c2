"""Re-run a recorded episode from its recorded perceiver answers and seed.

The scene, the executor and the tree are rebuilt from the report's ``seed``,
``difficulty`` and ``tree``; the perceiver is replaced by :class:`ReplayPerceiver`,
which answers each question with the next recorded answer (the report's
``decisions``), so the tree sees exactly what it saw. Node statuses of the re-run are
compared tick by tick with the original's (the ``tree/status/<node>`` lanes of its
.rrd); the primitives sent (tick, arm, JSON) are compared with the report's. A
deterministic run gives no difference.
"""

from __future__ import annotations

import json
from collections import deque
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from harvest_bt.recording import entities as ep
from harvest_bt.recording.readback import Recording, read_recording
from harvest_bt.recording.tree_graph import STATUS_CODES, TreeSnapshot
from primitives.exceptions import RecordingError

#: The status lane values back to names.
STATUS_NAMES = {code: status.value for status, code in STATUS_CODES.items()}


@dataclass(frozen=True)
class Difference:
    """One place where the re-run differs from the original.

    Attributes:
        tick: Tree tick.
        what: ``status``, ``primitive`` or ``decision``.
        where: The node key, or the primitive / decision index.
        original: What the original run had.
        replayed: What the re-run had.
    """

    tick: int
    what: str
    where: str
    original: Any
    replayed: Any

    def __str__(self) -> str:
        return (
            f"tick {self.tick}: {self.what} {self.where}: original {self.original!r}, "
            f"replay {self.replayed!r}"
        )


@dataclass
class ReplayPerceiver:
    """Answers every question with the next recorded answer to that question.

    Args:
        decisions: The report's ``decisions`` (dicts with ``question``, ``answer``,
            ``latency_ms``, ``tick``).
        name: Name reported (the original perceiver's).
        upper_bound: Whether the original perceiver was the oracle.
    """

    decisions: list[dict[str, Any]]
    name: str = "replay"
    upper_bound: bool = False
    asked: list[tuple[str, int | None]] = field(default_factory=list)
    _queues: dict[str, deque[dict[str, Any]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for d in self.decisions:
            self._queues.setdefault(str(d["question"]), deque()).append(d)

    def _next(self, question: str) -> dict[str, Any]:
        from harvest_bt.perception.errors import PerceptionError

        queue = self._queues.get(question)
        if not queue:
            self.asked.append((question, None))
            raise PerceptionError(self.name, question, "replay: no recorded answer left")
        d = queue.popleft()
        self.asked.append((question, int(d.get("tick", -1))))
        if "error" in d["answer"]:
            message = str(d["answer"]["error"])
            prefix = f"{self.name} perceiver, {question}: "
            raise PerceptionError(self.name, question, message.removeprefix(prefix))
        return d

    def find_trusses(self, obs: Any) -> Any:
        """The next recorded ``find_trusses`` answer."""
        from harvest_bt.perception.answers import TrussesAnswer, TrussRef

        d = self._next("find_trusses")
        refs = tuple(
            TrussRef(id=t["id"], box=tuple(t["box"]), position=tuple(t["position"]))
            for t in d["answer"].get("trusses", [])
        )
        return _build(TrussesAnswer, d, trusses=refs)

    def occlusion(self, obs: Any, truss: Any) -> Any:
        """The next recorded ``occlusion`` answer."""
        from harvest_bt.perception.answers import OcclusionAnswer

        return _build(OcclusionAnswer, self._next("occlusion"))

    def leaf_grasp_point(self, obs: Any, truss: Any) -> Any:
        """The next recorded ``leaf_grasp_point`` answer."""
        from harvest_bt.perception.answers import PointAnswer

        return _build(PointAnswer, self._next("leaf_grasp_point"))

    def cut_point(self, obs: Any, truss: Any) -> Any:
        """The next recorded ``cut_point`` answer."""
        from harvest_bt.perception.answers import CutPointAnswer

        return _build(CutPointAnswer, self._next("cut_point"))


def _build(cls: type, decision: dict[str, Any], **override: Any) -> Any:
    names = {f.name for f in fields(cls)} - {"images"}
    kwargs = {k: v for k, v in decision["answer"].items() if k in names}
    for key in ("pixel", "point", "axis", "box", "position"):
        if isinstance(kwargs.get(key), list):
            kwargs[key] = tuple(kwargs[key])
    kwargs["latency_ms"] = float(decision.get("latency_ms", 0.0))
    kwargs.update(override)
    return cls(**kwargs)


@dataclass
class ReplayResult:
    """What a replay found.

    Attributes:
        differences: Every difference, in tick order.
        ticks: Ticks re-run.
        compared_statuses: Whether node statuses were compared (an .rrd was given).
    """

    differences: list[Difference]
    ticks: int
    compared_statuses: bool


def load_inputs(path: str | Path, rrd: str | Path | None = None) -> tuple[dict, Recording | None]:
    """The report (JSON file, or the one logged in an .rrd) and the recording, if any.

    Raises:
        RecordingError: The file is neither, or an .rrd holds no report.
    """
    p = Path(path)
    recording = read_recording(rrd) if rrd is not None else None
    if p.suffix == ".rrd":
        recording = read_recording(p)
        rows = recording.component(REPORT_ENTITY, "TextDocument:text")
        if not rows:
            raise RecordingError(
                f"{p}: the recording holds no report ({REPORT_ENTITY}); give the report "
                "JSON instead, with --rrd for the statuses",
                where=str(p),
            )
        return json.loads(rows[-1].value), recording
    try:
        return json.loads(p.read_text()), recording
    except (OSError, json.JSONDecodeError) as exc:
        raise RecordingError(f"{p}: not a readable report: {exc}", where=str(p)) from exc


#: Where :meth:`Recorder.log_report` puts the report (static JSON document).
REPORT_ENTITY = ep.REPORT


def replay(report: dict[str, Any], recording: Recording | None = None) -> ReplayResult:
    """Re-run the episode of ``report`` with its recorded answers and compare.

    Raises:
        RecordingError: The report lacks the keys a replay needs.
    """
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    missing = [k for k in ("seed", "difficulty", "tree", "decisions") if k not in report]
    if missing:
        raise RecordingError(f"report: missing {missing} needed to replay", where="report")
    world = MujocoWorld(int(report["seed"]), str(report["difficulty"]))
    perceiver = ReplayPerceiver(
        list(report["decisions"]),
        name=str(report.get("perceiver", "replay")),
        upper_bound=bool(report.get("upper_bound", False)),
    )
    world.make_perceiver = lambda name: perceiver  # type: ignore[method-assign]
    extra = {}
    if "max_sim_time_s" in report:
        extra["max_sim_time_s"] = float(report["max_sim_time_s"])
    config = EpisodeConfig(
        seed=int(report["seed"]),
        difficulty=str(report["difficulty"]),
        perceiver=str(report.get("perceiver", "color")),
        tree=str(report["tree"]),
        **extra,
    )
    statuses: list[dict[str, str]] = []
    snap: list[TreeSnapshot] = []

    def on_tick(runtime: Any) -> None:
        root = runtime.tree.root
        if not snap or not snap[0].matches(root):
            snap[:] = [TreeSnapshot.of(root)]
        s = snap[0]
        statuses.append({k: st.value for k, st in zip(s.keys, s.statuses(root), strict=True)})

    result = run_episode(world, config, on_tick=on_tick)
    diffs: list[Difference] = []
    if recording is not None:
        diffs += _status_differences(recording, statuses)
    diffs += _primitive_differences(report.get("primitives", []), result.report.primitives)
    for question, tick in perceiver.asked:
        if tick is None:
            diffs.append(Difference(-1, "decision", question, "no more answers", "asked again"))
    left = sum(len(q) for q in perceiver._queues.values())
    if left:
        diffs.append(Difference(-1, "decision", "unasked", f"{left} recorded answers", 0))
    diffs.sort(key=lambda d: d.tick)
    return ReplayResult(diffs, len(statuses), recording is not None)


def _status_differences(recording: Recording, statuses: list[dict[str, str]]) -> list[Difference]:
    out = []
    for tick, now in enumerate(statuses):
        for key, status in now.items():
            lane = recording.latest_at(ep.status_path(key), "Scalars:scalars", tick=tick)
            original = STATUS_NAMES.get(int(lane[0])) if lane else "absent"
            if original != status:
                out.append(Difference(tick, "status", key, original, status))
    return out


def _primitive_differences(original: list[Any], replayed: list[Any]) -> list[Difference]:
    def key(p: Any) -> tuple[int, str]:
        d = p if isinstance(p, dict) else p.model_dump(mode="json", by_alias=True)
        return int(d["tick"]), json.dumps(d["json"], sort_keys=True)

    a, b = [key(p) for p in original], [key(p) for p in replayed]
    out = []
    for i in range(max(len(a), len(b))):
        ka = a[i] if i < len(a) else None
        kb = b[i] if i < len(b) else None
        if ka != kb:
            tick = (ka or kb or (-1, ""))[0]
            out.append(Difference(tick, "primitive", f"#{i}", ka, kb))
    return out
