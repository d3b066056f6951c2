"""Scripted stand-ins for the executor and the perceiver, for tick-by-tick tests.

``FakeWorld`` holds a few trusses, each hidden by a stack of leaves (each leaf hides
a share of the cut point). ``FakeExecutor`` performs primitives in a fixed number of
control steps and changes the world the way the real one would (a lifted leaf stops
hiding its share; a cut truss is held, then binned); what each primitive ends with is
scripted per action. ``FakePerceiver`` answers from the world, and ``FakeWorld.observe``
draws a tiny image in which the hiding leaves are green, so the re-evaluation's image
comparison sees real pixel changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.observation import Intrinsics, Observation
from primitives.exceptions import HarvestBTError

W, H = 120, 60


class FakeExecutorError(HarvestBTError):
    """The fake executor refuses a primitive (arm busy)."""


@dataclass
class FakeTruss:
    id: str
    position: tuple[float, float, float]
    box: tuple[int, int, int, int]
    leaves: list[float] = field(default_factory=list)  # share each leaf hides, top first
    lifted: set[int] = field(default_factory=set)
    state: str = "hanging"  # hanging, held, binned, dropped

    @property
    def ratio(self) -> float:
        return min(1.0, sum(s for i, s in enumerate(self.leaves) if i not in self.lifted))

    def top_leaf(self) -> int | None:
        for i in range(len(self.leaves)):
            if i not in self.lifted:
                return i
        return None

    def leaf_point(self, i: int) -> tuple[float, float, float]:
        x, y, z = self.position
        return (x - 0.03, y + 0.01 * i, z + 0.10)

    @property
    def cut_point(self) -> tuple[float, float, float]:
        x, y, z = self.position
        return (x, y, z + 0.08)


class FakeWorld:
    """Trusses hidden by leaves, seen through a tiny synthetic camera."""

    def __init__(self, leaves_per_truss: list[list[float]], y0: float = -0.15, dy: float = 0.15):
        self.trusses = []
        for i, leaves in enumerate(leaves_per_truss):
            u0 = 10 + 35 * i
            self.trusses.append(
                FakeTruss(
                    id=f"truss{i}",
                    position=(0.55, y0 + dy * i, 1.10),
                    box=(u0, 35, u0 + 20, 55),
                    leaves=list(leaves),
                )
            )
        self.sim_time = 0.0
        self.rail = 0.0

    def nearest(self, point: Any) -> FakeTruss:
        return min(self.trusses, key=lambda t: math.dist(t.position[:2], tuple(point)[:2]))

    def observe(self) -> Observation:
        rgb = np.full((H, W, 3), 90, dtype=np.uint8)
        for t in self.trusses:
            u0, v0, u1, v1 = t.box
            if t.state == "hanging":
                rgb[v0:v1, u0:u1] = (200, 30, 30)
            rows = int(round(t.ratio * 25))
            if rows:
                rgb[v0 - rows : v0, max(0, u0 - 4) : u1 + 4] = (40, 160, 40)
        depth = np.full((H, W), 0.6, dtype=np.float32)
        k = Intrinsics(fx=100.0, fy=100.0, cx=W / 2, cy=H / 2, width=W, height=H)
        return Observation(
            rgb=rgb, depth=depth, intrinsics=k, cam_to_world=np.eye(4), sim_time=self.sim_time
        )


@dataclass(frozen=True)
class FakeResult:
    status: str
    reason: str = "ok"
    final_error_mm: float = float("nan")
    orientation_error_deg: float = float("nan")
    sim_duration_s: float = 0.0
    path_length_m: float = 0.0
    contacts: Any = field(
        default_factory=lambda: MappingProxyType({"arm_arm": 0, "arm_plant": 0, "arm_fruit": 0})
    )
    held: str | None = None
    arm: str = ""
    action: str = ""
    detail: str = ""


@dataclass
class _Job:
    handle: int
    primitive: dict[str, Any]
    steps_left: int
    outcome: str
    started: float
    status: str = "running"
    reason: str = "ok"
    cancel_in: int | None = None
    contacts: dict[str, int] = field(
        default_factory=lambda: {"arm_arm": 0, "arm_plant": 0, "arm_fruit": 0}
    )
    held: str | None = None


class FakeExecutor:
    """Performs primitives in ``steps[action]`` control steps; outcomes scripted.

    Args:
        world: The world the primitives act on.
        script: action -> outcomes to use in order (then ``ok``). Outcomes are the
            executor's reason codes, plus ``slip`` (a lift that reports ok but moves
            no leaf) and ``arm_arm`` (arm-arm contact while it runs, then ok).
        steps: Control steps each action takes.
    """

    control_dt = 0.01

    def __init__(
        self,
        world: FakeWorld,
        script: dict[str, list[str]] | None = None,
        steps: dict[str, int] | None = None,
    ):
        self.world = world
        self.script = {k: list(v) for k, v in (script or {}).items()}
        self.steps = {
            "grasp": 30,
            "lift": 20,
            "release": 5,
            "cut_and_grip": 40,
            "place": 50,
            "home": 30,
            "move": 20,
            "base": 60,
        }
        self.steps.update(steps or {})
        self.jobs: dict[int, _Job] = {}
        self.submitted: list[dict[str, Any]] = []
        self.held: dict[str, str | None] = {"left": None, "right": None}
        self._next = 1
        self.cancelled: list[int] = []

    @property
    def sim_time(self) -> float:
        return self.world.sim_time

    def submit(self, primitive: dict[str, Any]) -> int:
        arm = primitive["arm"]
        action = primitive["action"]
        for job in self.jobs.values():
            if job.status != "running":
                continue
            other = job.primitive
            # as the real executor: a move_base needs both arms idle and occupies both
            if other["action"] == "move_base" or action == "move_base" or other["arm"] == arm:
                raise FakeExecutorError(f"{other['arm']} arm busy with {other['action']}")
        queue = self.script.get(action, [])
        outcome = queue.pop(0) if queue else "ok"
        handle = self._next
        self._next += 1
        self.submitted.append(primitive)
        steps = self.steps["base" if action == "move_base" else action]
        self.jobs[handle] = _Job(handle, primitive, steps, outcome, self.sim_time)
        return handle

    def rail_position(self) -> float:
        return self.world.rail

    def cancel(self, handle: int) -> None:
        job = self.jobs[handle]
        if job.status == "running" and job.cancel_in is None:
            job.cancel_in = 3  # decelerates over a few steps
            self.cancelled.append(handle)

    def poll(self, handle: int) -> FakeResult:
        job = self.jobs[handle]
        return FakeResult(
            status=job.status,
            reason=job.reason,
            final_error_mm=0.5 if "target" in job.primitive else float("nan"),
            sim_duration_s=self.sim_time - job.started,
            contacts=MappingProxyType(dict(job.contacts)),
            held=job.held,
            arm=str(job.primitive["arm"]),
            action=str(job.primitive["action"]),
        )

    def step(self) -> None:
        self.world.sim_time = round(self.world.sim_time + self.control_dt, 10)
        for job in self.jobs.values():
            if job.status != "running":
                continue
            if job.cancel_in is not None:
                job.cancel_in -= 1
                if job.cancel_in <= 0:
                    job.status, job.reason = "cancelled", "cancelled"
                    job.held = self.held.get(job.primitive.get("arm", ""), None)
                continue
            job.steps_left -= 1
            if (
                job.outcome == "arm_arm"
                and job.steps_left == self.steps.get(job.primitive["action"], 0) // 2
            ):
                job.contacts["arm_arm"] += 1
            if job.steps_left <= 0:
                self._finish(job)

    def _finish(self, job: _Job) -> None:
        p = job.primitive
        arm, action, outcome = p["arm"], p["action"], job.outcome
        if action == "move_base":
            if outcome == "ok":
                self.world.rail = p["rail"]
                job.status = "succeeded"
            elif outcome == "short":  # stopped 1 cm short of the goal (leaves in the way)
                start = self.world.rail
                self.world.rail = p["rail"] - 0.01 * (1 if p["rail"] > start else -1)
                job.status, job.reason = "failed", "timeout"
            else:
                job.status, job.reason = "failed", outcome
            job.held = self.held.get(arm)
            return
        ok = outcome in ("ok", "slip", "arm_arm")
        if not ok:
            job.status, job.reason = "failed", outcome
            if action in ("lift", "grasp"):
                self.held["right"] = None
            if action == "cut_and_grip" and outcome == "dropped":
                self.world.nearest(p["target"]).state = "dropped"
            if action == "place" and outcome == "dropped" and self.held[arm]:
                self._truss(self.held[arm]).state = "dropped"
                self.held[arm] = None
            job.held = self.held.get(arm)
            return
        job.status = "succeeded"
        if action == "grasp":
            truss = self.world.nearest(p["target"])
            leaf = truss.top_leaf()
            self.held[arm] = f"{truss.id}/leaf{leaf}" if leaf is not None else None
            if self.held[arm] is None:
                job.status, job.reason = "failed", "missed"
        elif action == "lift" and outcome == "ok" and self.held[arm]:
            tid, leaf = self.held[arm].split("/leaf")
            self._truss(tid).lifted.add(int(leaf))
        elif action == "release":
            self.held[arm] = None
        elif action == "cut_and_grip":
            truss = self.world.nearest(p["target"])
            truss.state = "held"
            self.held[arm] = truss.id
        elif action == "place":
            if self.held[arm]:
                self._truss(self.held[arm]).state = "binned"
            self.held[arm] = None
        job.held = self.held.get(arm)

    def _truss(self, tid: str) -> FakeTruss:
        return next(t for t in self.world.trusses if t.id == tid)


class FakePerceiver:
    """Answers the four questions from the fake world (what a perfect eye would see)."""

    name = "fake"
    upper_bound = False

    def __init__(self, world: FakeWorld, threshold: float = 0.1, fail: set[str] | None = None):
        self.world = world
        self.threshold = threshold
        self.fail = set(fail or ())
        self.asked: list[str] = []

    def _t(self, truss: TrussRef) -> FakeTruss:
        return next(t for t in self.world.trusses if t.id == truss.id)

    def _check(self, question: str) -> None:
        self.asked.append(question)
        if question in self.fail:
            raise PerceptionError(self.name, question, "scripted failure")

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        self._check("find_trusses")
        refs = tuple(
            TrussRef(id=t.id, box=t.box, position=t.position)
            for t in self.world.trusses
            if t.state == "hanging"
        )
        return TrussesAnswer(latency_ms=0.1, trusses=refs)

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        self._check("occlusion")
        ratio = self._t(truss).ratio
        return OcclusionAnswer(latency_ms=0.2, occluded=ratio > self.threshold, ratio=ratio)

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        self._check("leaf_grasp_point")
        t = self._t(truss)
        leaf = t.top_leaf()
        if leaf is None:
            raise PerceptionError(self.name, "leaf_grasp_point", "no occluding leaf")
        return PointAnswer(latency_ms=0.3, pixel=(t.box[0], t.box[1] - 5), point=t.leaf_point(leaf))

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        self._check("cut_point")
        t = self._t(truss)
        return CutPointAnswer(
            latency_ms=0.4, pixel=(t.box[0] + 10, t.box[1] - 3), point=t.cut_point
        )


def fake_runtime(
    leaves: list[list[float]],
    script: dict[str, list[str]] | None = None,
    tree: str = "copick",
    max_leaf_attempts: int = 4,
    working_positions: list[float] | None = None,
    root: Any = None,
    dy: float = 0.15,
    **kwargs: Any,
) -> tuple[Any, FakeWorld, FakeExecutor, FakePerceiver]:
    """A TreeRuntime over a fake world (trusses ``dy`` apart), executor and perceiver."""
    from harvest_bt.behaviours.runtime import TreeRuntime
    from harvest_bt.behaviours.trees import build_tree

    world = FakeWorld(leaves, dy=dy)
    executor = FakeExecutor(world, script)
    perceiver = FakePerceiver(world)
    if root is None:
        root = build_tree(tree, max_leaf_attempts=max_leaf_attempts)
    rt = TreeRuntime(
        root,
        executor,
        perceiver,
        world.observe,
        steps_per_tick=kwargs.pop("steps_per_tick", 5),
        working_positions=working_positions,
        **kwargs,
    )
    return rt, world, executor, perceiver


class FakeSimWorld:
    """A :class:`harvest_bt.episode.SimWorld` over the fake world, for episode tests."""

    def __init__(self, leaves: list[list[float]], script: dict[str, list[str]] | None = None):
        from harvest_bt.episode import GroundTruss

        self.world = FakeWorld(leaves)
        self.executor = FakeExecutor(self.world, script)
        self.working_positions = [0.0]
        self.trusses = [
            GroundTruss(
                id=f"plant0/{t.id}",
                difficulty="easy" if not t.leaves else "hard",
                occlusion_ratio=t.ratio,
                cut_point=t.cut_point,
                position=t.position,
            )
            for t in self.world.trusses
        ]

    def observe(self) -> Observation:
        return self.world.observe()

    def truss_state(self, truss_id: str) -> str:
        return next(t.state for t in self.world.trusses if f"plant0/{t.id}" == truss_id)

    def make_perceiver(self, name: str) -> FakePerceiver:
        return FakePerceiver(self.world)
