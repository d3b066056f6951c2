"""One episode: scene -> executor -> perceiver -> tree ticks until done -> report.

:func:`run_episode` takes a :class:`SimWorld` (what the tree needs from a simulated
scene: the executor, a camera, the ground truth for scoring) and runs a named tree on
it until the row is done or a simulated-time limit, then scores every ripe truss
against the ground truth and returns the :class:`~harvest_bt.report.Report`.

Scoring uses ground truth only after the run: a truss counts as ``harvested`` only
when the tree says so, the simulator has it in the bin *and* no fruit of it was
crushed (:data:`CRUSH_FORCE_N`); a ripe truss the tree never chose is ``missed``
(``not detected``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.runtime import TreeRuntime
from harvest_bt.behaviours.trees import TREES, build_tree
from harvest_bt.report import Report

DIFFICULTIES = ("easy", "moderate", "hard", "mixed")
PERCEIVERS = ("color", "oracle", "vlm")
APPROACHES = ("normal", "candidates", "templates")

#: A perceived truss within this distance of a true one is that truss [m].
MATCH_DISTANCE_M = 0.12
#: ... or, for a true truss left unmatched, one whose last cut point sent lies within
#: this of the true cut point [m]: a truss at the image's edge can be placed 25 cm off
#: and still be cut at (near) its own peduncle (mixed seed 9: plant 2's hard truss, seen
#: at x = 0.25 m, was cut at 2-7 cm from its cut point seven times, failed and scored
#: "not detected"). Cut points of neighbouring plants lie about 0.2 m apart.
MATCH_CUT_DISTANCE_M = 0.06


@dataclass(frozen=True)
class GroundTruss:
    """Ground truth of one ripe truss, for scoring only.

    Attributes:
        id: ``plant{i}/truss{j}``.
        difficulty: ``easy``, ``moderate`` or ``hard``.
        occlusion_ratio: Measured occluded share of its cut-point region.
        cut_point: True cut point [m].
        position: Centre of its fruits [m].
    """

    id: str
    difficulty: str
    occlusion_ratio: float
    cut_point: tuple[float, float, float]
    position: tuple[float, float, float]


class SimWorld(Protocol):
    """What an episode needs from a simulated scene."""

    executor: Any
    trusses: list[GroundTruss]
    working_positions: list[float]

    def observe(self) -> Any:
        """Render the head camera now (an ``Observation``)."""
        ...

    def truss_state(self, truss_id: str) -> str:
        """``hanging``, ``held``, ``binned`` or ``dropped`` (from simulator state)."""
        ...

    def make_perceiver(self, name: str) -> Any:
        """The perceiver named ``name`` for this scene."""
        ...


#: A truss's fruit count as crushed when the robot kept more than this force on one of
#: them [N] (``primitives.executor.contacts.FruitPressMonitor``: over 50 ms, not a
#: brush or an impact's spike): ripe tomatoes bruise and split under some tens of
#: newtons of compression. Reported per truss (``fruit_force_n``, ``fruit_crushed``);
#: a truss in the bin with a fruit crushed is not ``harvested`` (the contract's
#: outcome: detached, held, placed in the bin, no fruit crushed) but ``failed``
#: (``fruit crushed``).
CRUSH_FORCE_N = 50.0


@dataclass
class EpisodeConfig:
    """Options of one episode (the ``demo`` command's options).

    Attributes:
        seed: Scene seed.
        difficulty: ``easy``, ``moderate``, ``hard`` or ``mixed``.
        perceiver: ``color``, ``oracle`` or ``vlm``.
        tree: A name in :data:`harvest_bt.behaviours.trees.TREES`.
        max_leaf_attempts: Leaf attempts per truss (>= 1).
        approach: ``normal``, ``candidates`` or ``templates`` (grasp and cut approach).
        max_sim_time_s: Simulated-time limit [s].
        steps_per_tick: Executor control periods per tree tick.
    """

    seed: int = 0
    difficulty: Literal["easy", "moderate", "hard", "mixed"] = "mixed"
    perceiver: str = "color"
    tree: str = "copick"
    max_leaf_attempts: int = 4
    approach: str = "normal"
    max_sim_time_s: float = 600.0
    steps_per_tick: int = 5
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for label, value, valid in (
            ("difficulty", self.difficulty, DIFFICULTIES),
            ("perceiver", self.perceiver, PERCEIVERS),
            ("tree", self.tree, tuple(TREES)),
            ("approach", self.approach, APPROACHES),
        ):
            if value not in valid:
                raise SetupError(f"{label} {value!r} is not valid; valid: {list(valid)}")
        if not (isinstance(self.max_leaf_attempts, int) and self.max_leaf_attempts >= 1):
            raise SetupError(
                f"max_leaf_attempts must be an integer >= 1, got {self.max_leaf_attempts!r}"
            )


@dataclass
class EpisodeResult:
    """A finished episode: its report and the runtime (for tests and the recorder)."""

    report: Report
    runtime: TreeRuntime
    finished: bool


def _match(outcomes: dict[str, Any], truth: list[GroundTruss]) -> dict[str, tuple[str, Any]]:
    """Pair tree outcomes with true trusses by nearest position (greedy, unique).

    A second pass pairs the true trusses left over with the outcomes left over whose
    cut point sent lies within :data:`MATCH_CUT_DISTANCE_M` of the true cut point; the
    first pass's pairs stand.
    """
    pairs = []
    for key, out in outcomes.items():
        for t in truth:
            d = math.dist(out.position, t.position)
            if d <= MATCH_DISTANCE_M:
                pairs.append((d, key, t.id))
    used_keys: set[str] = set()
    matched: dict[str, tuple[str, Any]] = {}

    def take(candidates: list[tuple[float, str, str]]) -> None:
        for _, key, tid in sorted(candidates):
            if key in used_keys or tid in matched:
                continue
            used_keys.add(key)
            matched[tid] = (key, outcomes[key])

    take(pairs)
    by_cut = []
    for key, out in outcomes.items():
        est = getattr(out, "cut_point_estimated", None)
        if key in used_keys or est is None:
            continue
        for t in truth:
            if t.id not in matched:
                d = math.dist(est, t.cut_point)
                if d <= MATCH_CUT_DISTANCE_M:
                    by_cut.append((d, key, t.id))
    take(by_cut)
    return matched


def score_trusses(
    world: SimWorld, outcomes: dict[str, Any]
) -> tuple[list[dict[str, Any]], list[str]]:
    """The report's ``trusses`` list, checked against the simulator; and unmatched ids."""
    matched = _match(outcomes, world.trusses)
    rows = []
    for t in world.trusses:
        row: dict[str, Any] = {
            "id": t.id,
            "difficulty": t.difficulty,
            "occlusion_ratio": round(float(t.occlusion_ratio), 4),
            "cut_point_true": [round(float(c), 5) for c in t.cut_point],
            "cut_point_estimated": None,
            "outcome": "missed",
            "reason": "not detected",
            "leaf_attempts": 0,
            "cycle_time_s": None,
        }
        if t.id in matched:
            key, out = matched[t.id]
            state = world.truss_state(t.id)
            outcome, reason = out.outcome, out.reason
            if outcome == "harvested" and state != "binned":
                outcome, reason = (
                    ("dropped", "not in bin") if state == "dropped" else ("failed", "not in bin")
                )
            est = out.cut_point_estimated
            row.update(
                outcome=outcome,
                reason=reason,
                leaf_attempts=int(out.leaf_attempts),
                cycle_time_s=round(float(out.cycle_time_s), 4),
                cut_point_estimated=None if est is None else [round(float(c), 5) for c in est],
                perceived_id=key,
                sim_state=state,
            )
            if est is not None:
                row["cut_error_mm"] = round(1000.0 * math.dist(est, t.cut_point), 2)
        force = getattr(world, "fruit_force", None)
        if force is not None:
            peak = float(force(t.id))
            row["fruit_force_n"] = round(peak, 1)
            row["fruit_crushed"] = peak > CRUSH_FORCE_N
            if row["fruit_crushed"] and row["outcome"] == "harvested":
                row.update(outcome="failed", reason="fruit crushed")
        rows.append(row)
    used = {key for key, _ in matched.values()}
    return rows, [k for k in outcomes if k not in used]


def run_episode(
    world: SimWorld,
    config: EpisodeConfig,
    recorder: Any = None,
    on_tick: Callable[[TreeRuntime], None] | None = None,
) -> EpisodeResult:
    """Run one episode to the end and build its report.

    Args:
        world: The simulated scene.
        config: Episode options.
        recorder: Rerun recorder handed to the nodes, or None.
        on_tick: Called after every tick (e.g. to log the robot's pose).
    """
    t0 = time.perf_counter()
    perceiver = world.make_perceiver(config.perceiver)
    root = build_tree(
        config.tree, max_leaf_attempts=config.max_leaf_attempts, approach=config.approach
    )
    recording = recorder is not None and bool(getattr(recorder, "enabled", False))
    observe = world.observe
    if recording:
        from harvest_bt.episode_recording import recording_observe

        observe = recording_observe(world.observe, recorder)
    runtime = TreeRuntime(
        root,
        world.executor,
        perceiver,
        observe,
        recorder=recorder,
        steps_per_tick=config.steps_per_tick,
        working_positions=list(world.working_positions),
        joint_limits=getattr(world, "joint_limits", None),
        profile=getattr(world, "profile", None),
    )
    if recording:
        from harvest_bt.episode_recording import attach_recording, log_ground_truth

        attach_recording(
            runtime,
            recorder,
            getattr(world, "model", None),
            getattr(world, "data", None),
            last_frame=getattr(observe, "last_frame", None),
        )
        log_ground_truth(recorder, list(world.trusses))
    finished = False
    while True:
        if runtime.done:
            finished = True
            break
        if runtime.clock.now() >= config.max_sim_time_s:
            break
        runtime.tick()
        if on_tick is not None:
            on_tick(runtime)
    if recording:
        # The rows the recorder still buffers are part of the episode's cost: send them
        # before the wall time is taken (a file-only recorder flushes every 10 s).
        recorder.flush()
    wall = time.perf_counter() - t0
    rows, unmatched = score_trusses(world, blackboard.read("outcomes"))
    guard = runtime.tree.root.children[0] if runtime.tree.root.children else None
    report = Report.model_validate(
        {
            "seed": config.seed,
            "difficulty": config.difficulty,
            "perceiver": config.perceiver,
            "tree": config.tree,
            "upper_bound": bool(getattr(perceiver, "upper_bound", False)),
            "finished": finished,
            "trusses": rows,
            "primitives": runtime.channel.report(),
            "decisions": runtime.decisions.report(),
            "totals": {
                "sim_time_s": round(runtime.clock.now(), 4),
                "wall_time_s": round(wall, 4),
                "harvested": sum(r["outcome"] == "harvested" for r in rows),
                "trusses": len(rows),
                "collisions": runtime.channel.contacts(),
                "ticks": runtime.clock.tick,
                "perception_wall_s": round(runtime.decisions.perception_wall_s, 4),
            },
            "faults": list(getattr(guard, "faults", [])),
            "base_moves": runtime.channel.base_moves,
            "refused": [
                {"tick": r.tick, "node": r.node, "problems": r.problems}
                for r in runtime.channel.refused
            ],
            "unmatched": unmatched,
        }
    )
    return EpisodeResult(report=report, runtime=runtime, finished=finished)


class MujocoWorld:
    """A generated greenhouse row, the MuJoCo + mink executor and the noisy head camera.

    The perceivers see only rendered frames (the oracle, the labelled upper bound,
    reads the manifest). Ground truth is used here only by :meth:`truss_state`, for
    scoring after the run.

    Args:
        seed: Scene and sensor-noise seed.
        difficulty: One class for every truss, or ``mixed`` (one easy, one moderate
            and one hard truss, one per plant).
        n_plants: Plants in the row (for a single class); ``mixed`` uses three.
        plant_spacing: Distance between plants [m]; 0.2 keeps every plant within
            reach of both arms from rail 0.
        noise: Sensor noise on (the default) or off.
    """

    def __init__(
        self,
        seed: int,
        difficulty: str = "mixed",
        n_plants: int = 1,
        plant_spacing: float = 0.2,
        noise: bool = True,
    ) -> None:
        import numpy as np

        from harvest_bt.behaviours.safety import joint_limit_monitor
        from harvest_bt.scene import generate
        from harvest_bt.scene.sensors import HeadCamera
        from primitives.executor import Executor

        if difficulty == "mixed":
            classes: Any = ["easy", "moderate", "hard"]
            n_plants = 3
        else:
            classes = difficulty
        self.scene = generate(
            seed, classes, n_plants=n_plants, trusses_per_plant=1, plant_spacing=plant_spacing
        )
        self.model = self.scene.model
        self.data = self.scene.make_data()
        self.executor = Executor(self.model, self.data)
        self.profile = self.executor.profile
        self.camera = HeadCamera(self.model, noise, np.random.default_rng(seed))
        self.joint_limits = joint_limit_monitor(self.model, self.data)
        self.working_positions = [0.0]
        self.manifest = self.scene.manifest
        self.trusses = [
            GroundTruss(
                id=t.id,
                difficulty=str(t.difficulty),
                occlusion_ratio=float(t.cut_occlusion),
                cut_point=tuple(float(c) for c in t.cut_point),
                position=tuple(float(c) for c in np.mean(np.asarray(t.fruit_centres), axis=0)),
            )
            for t in self.manifest.trusses
            if t.ripeness == "ripe"
        ]

    def observe(self) -> Any:
        """Render the head camera now."""
        return self.camera.observe(self.data)

    def truss_state(self, truss_id: str) -> str:
        """``binned``, ``hanging``, ``dropped`` or ``held``, from the simulator."""
        import mujoco

        truth = self.manifest.truss(truss_id)
        body = self.model.body(truss_id).id
        if self.executor.in_place("bin", body):
            return "binned"
        weld = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_EQUALITY, truth.weld)
        if weld >= 0 and self.data.eq_active[weld]:
            return "hanging"
        return "dropped" if self.data.xpos[body][2] < 0.5 else "held"

    def fruit_force(self, truss_id: str) -> float:
        """Largest force the robot kept on any of the truss's fruit [N] (scoring only)."""
        return self.executor.fruit_press.peak(self.model.body(truss_id).id)

    def make_perceiver(self, name: str) -> Any:
        """``color`` (images only), ``oracle`` (ground truth, upper bound) or ``vlm``."""
        from harvest_bt import perception

        if name == "color":
            return perception.ColorPerceiver()
        if name == "oracle":
            from harvest_bt.perception.oracle import OraclePerceiver

            return OraclePerceiver(self.manifest, self.model, self.data)
        if name == "vlm":
            return perception.VLMPerceiver(perception.VLMConfig.from_env())
        raise SetupError(f"perceiver {name!r} is not valid; valid: {list(PERCEIVERS)}")
