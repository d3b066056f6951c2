"""Wires one episode into a Rerun recorder: robot, tree, primitives, perception, metrics.

:func:`attach_recording` hooks a :class:`~harvest_bt.recording.Recorder` into a
:class:`~harvest_bt.behaviours.runtime.TreeRuntime` without the nodes knowing:

- ``world/``: the scene's geoms once, moving bodies' poses after every control step
  (the recorder keeps them to ~25 Hz of simulated time); markers for every leaf grasp
  point and estimated cut point the perceiver gave, and each truss's true cut point,
  labelled ``ground truth (scoring only)``;
- ``camera/``: the frame each time a node renders the head camera (only then);
- ``tree/``: the graph once, every node's status after each tick (a post-tick handler);
- ``primitives/<arm>``: every primitive exactly as the channel sent it to the
  executor, and its result when it ends;
- ``perception/<question>``: every decision of the decision log;
- ``metrics/``: ``trusses_harvested`` (so far) and ``real_time_factor``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from harvest_bt.behaviours import blackboard

#: Label of markers that show ground truth (never used by the tree).
GROUND_TRUTH_LABEL = "ground truth (scoring only)"

#: Colours of the markers (RGB).
LEAF_COLOR = (40, 200, 255)
CUT_COLOR = (255, 200, 0)
TRUE_COLOR = (255, 0, 255)


def recording_observe(observe: Callable[[], Any], recorder: Any) -> Callable[[], Any]:
    """``observe`` that also logs each rendered frame to ``camera/``."""

    def wrapped() -> Any:
        obs = observe()
        recorder.log_camera(obs)
        return obs

    return wrapped


def log_ground_truth(recorder: Any, trusses: list[Any]) -> None:
    """True cut points as markers, labelled :data:`GROUND_TRUTH_LABEL`."""
    for t in trusses:
        recorder.log_marker(
            f"cut_point_true/{t.id}",
            list(t.cut_point),
            label=f"{t.id} cut point: {GROUND_TRUTH_LABEL}",
            color=TRUE_COLOR,
            radius=0.006,
        )


def attach_recording(runtime: Any, recorder: Any, model: Any = None, data: Any = None) -> None:
    """Hook ``recorder`` into ``runtime`` (call before the first tick).

    Args:
        runtime: A :class:`~harvest_bt.behaviours.runtime.TreeRuntime`.
        recorder: A recorder (``Recorder`` or ``NullRecorder``).
        model: MuJoCo model whose bodies are logged, or None (no ``world/`` poses).
        data: Its data.
    """
    clock = runtime.clock
    wall0 = time.perf_counter()
    sim0 = clock.now()

    def stamp() -> None:
        recorder.set_time(tick=clock.tick, sim_time=clock.now())

    if model is not None and data is not None:
        recorder.set_time(tick=0, sim_time=float(data.time))
        recorder.log_model(model, data)
        recorder.log_body_poses(model, data, force=True)
        runtime.step_hooks.append(lambda: recorder.log_body_poses(model, data))
    recorder.log_tree(runtime.tree.root)
    runtime.tree.add_post_tick_handler(
        recorder.tree_post_tick_handler(
            tick_counter=lambda: clock.tick, sim_time=clock.now, blackboard=False
        )
    )

    def sent(record: Any) -> None:
        stamp()
        recorder.log_primitive(record.arm, record.json)

    def finished(record: Any) -> None:
        stamp()
        result = record.result
        recorder.log_result(record.arm, result.to_json() if hasattr(result, "to_json") else result)

    runtime.channel.on_sent.append(sent)
    runtime.channel.on_finished.append(finished)

    def decided(decision: Any) -> None:
        stamp()
        answer = decision.raw if decision.raw is not None else decision.answer
        recorder.log_perception(decision.question, answer, truss=decision.truss or None)
        point = decision.answer.get("point") if isinstance(decision.answer, dict) else None
        if point is None:
            return
        if decision.question == "leaf_grasp_point":
            recorder.log_marker(
                "leaf_grasp_point", point, label=f"{decision.truss} leaf grasp", color=LEAF_COLOR
            )
        elif decision.question == "cut_point":
            recorder.log_marker(
                "cut_point_estimated",
                point,
                label=f"{decision.truss} cut point (estimated)",
                color=CUT_COLOR,
            )

    runtime.decisions.listeners.append(decided)

    def metrics(_tree: Any) -> None:
        outcomes = blackboard.read("outcomes") or {}
        harvested = sum(getattr(o, "outcome", "") == "harvested" for o in outcomes.values())
        recorder.log_scalar("trusses_harvested", float(harvested))
        wall = time.perf_counter() - wall0
        if wall > 0:
            recorder.log_scalar("real_time_factor", (clock.now() - sim0) / wall)

    runtime.tree.add_post_tick_handler(metrics)
