"""Wires one episode into a Rerun recorder: robot, tree, primitives, perception, metrics.

:func:`attach_recording` hooks a :class:`~harvest_bt.recording.Recorder` into a
:class:`~harvest_bt.behaviours.runtime.TreeRuntime` without the nodes knowing:

- ``world/``: the scene's geoms once, moving bodies' poses after every control step
  (the recorder keeps them to ~25 Hz of simulated time); markers for every leaf grasp
  point and estimated cut point the perceiver gave, and each truss's true cut point,
  labelled ``ground truth (scoring only)``;
- ``camera/``: the frame each time a node renders the head camera (only then), with the
  paper's leaf mask (HSV rule, computed from the image for display) and the trusses
  ``find_trusses`` detected drawn on it;
- ``tree/``: the graph once, every node's status after each tick (a post-tick handler),
  and the blackboard keys that changed (sampled every :data:`ARM_METRICS_EVERY` ticks);
- ``primitives/<arm>``: every primitive exactly as the channel sent it to the
  executor, and its result when it ends;
- ``perception/<question>``: every decision of the decision log;
- ``metrics/``: ``trusses_harvested`` (so far), ``real_time_factor``, per arm the tool
  error (IK target against the reached tool position, [mm]) and the joint positions;
  ``world/markers/ik_target/<arm>`` and ``world/markers/tool/<arm>`` show the two.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import py_trees

from harvest_bt.behaviours import blackboard
from harvest_bt.recording.base import blackboard_changes

#: Label of markers that show ground truth (never used by the tree).
GROUND_TRUTH_LABEL = "ground truth (scoring only)"

#: Arm metrics (tool error, joint positions, IK-target and tool markers) and blackboard
#: changes every this many
#: ticks (5 ticks = 0.25 s of simulated time at the default 5 control steps per tick).
ARM_METRICS_EVERY = 5

#: Colours of the markers (RGB).
LEAF_COLOR = (40, 200, 255)
CUT_COLOR = (255, 200, 0)
TRUE_COLOR = (255, 0, 255)


def leaf_mask(rgb: Any) -> Any:
    """The paper's leaf rule on an RGB image (for display): hue 17-42, S and V > 40."""
    from harvest_bt.perception.segmentation import LEAF_BAND, to_hsv

    return LEAF_BAND.mask(to_hsv(rgb))


def recording_observe(
    observe: Callable[[], Any], recorder: Any, last: dict[str, Any] | None = None
) -> Callable[[], Any]:
    """``observe`` that also logs each rendered frame (and its leaf mask) to ``camera/``.

    Args:
        observe: Renders the head camera.
        recorder: The recorder.
        last: If given, ``last["obs"]`` is set to the latest frame (for the detections).
    """
    frames = last if last is not None else {}

    def wrapped() -> Any:
        obs = observe()
        recorder.log_camera(obs, leaf_mask=leaf_mask(obs.rgb))
        frames["obs"] = obs
        return obs

    wrapped.last_frame = frames  # type: ignore[attr-defined]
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


def _dist(a: Any, b: Any) -> float:
    return math.dist(tuple(a), tuple(b))


def _arm_joints(executor: Any) -> dict[str, tuple[Any, list[str], int]]:
    """Per arm: qpos addresses, joint names and tool site id (empty for a fake executor)."""
    ik = getattr(executor, "ik", None)
    model = getattr(executor, "model", None)
    if ik is None or model is None or not hasattr(executor, "commanded_tool_pose"):
        return {}
    out = {}
    for arm in ("left", "right"):
        side = ik.arms[arm]
        names = [
            model.joint(j).name
            for j in range(model.njnt)
            if model.jnt_qposadr[j] in set(int(a) for a in side.qadr)
        ]
        out[arm] = (side.qadr, names, int(side.site))
    return out


def attach_recording(
    runtime: Any,
    recorder: Any,
    model: Any = None,
    data: Any = None,
    last_frame: dict[str, Any] | None = None,
) -> None:
    """Hook ``recorder`` into ``runtime`` (call before the first tick).

    Args:
        runtime: A :class:`~harvest_bt.behaviours.runtime.TreeRuntime`.
        recorder: A recorder (``Recorder`` or ``NullRecorder``).
        model: MuJoCo model whose bodies are logged, or None (no ``world/`` poses).
        data: Its data.
        last_frame: The ``last_frame`` dict of :func:`recording_observe` (its latest
            frame gets the ``find_trusses`` detections drawn on it), or None.
    """
    clock = runtime.clock
    last_frame = last_frame if last_frame is not None else {}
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
    log_statuses = recorder.tree_post_tick_handler(
        tick_counter=lambda: clock.tick, sim_time=clock.now, blackboard=False
    )

    def statuses(tree: Any) -> None:
        # The runtime's own post-tick handler (added first, so run first) compares every
        # node's status with the last tick's: on a tick where none changed, the recorder
        # would compare the same statuses again and log nothing, so only the time is set.
        if getattr(runtime, "status_changed", True):
            log_statuses(tree)
        else:
            stamp()

    runtime.tree.add_post_tick_handler(statuses)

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
        trusses = getattr(decision.raw, "trusses", None)
        if decision.question == "find_trusses" and trusses and "obs" in last_frame:
            recorder.log_camera(last_frame["obs"], detections=list(trusses))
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

    executor = runtime.channel.executor
    arm_joints = _arm_joints(executor)

    # Per arm, the names it logs under (built once, not on every sample).
    arm_series = {
        arm: (
            f"tool_error_mm/{arm}",
            [f"joints/{n}" for n in names],
            f"ik_target/{arm}",
            f"{arm} IK target",
            f"tool/{arm}",
            f"{arm} tool (reached)",
        )
        for arm, (_, names, _) in arm_joints.items()
    }

    def log_arms() -> None:
        qpos, site_xpos = executor.data.qpos, executor.data.site_xpos
        for arm, (qadr, _, site) in arm_joints.items():
            error_name, joint_names, target_name, target_label, tool_name, tool_label = arm_series[
                arm
            ]
            target, _ = executor.commanded_tool_pose(arm)
            reached = site_xpos[site]
            recorder.log_scalar(error_name, 1000.0 * float(_dist(target, reached)))
            for name, q in zip(joint_names, qpos[qadr].tolist(), strict=True):
                recorder.log_scalar(name, q)
            recorder.log_marker(target_name, list(target), label=target_label, buffered=True)
            recorder.log_marker(tool_name, list(reached), label=tool_label, buffered=True)

    board: dict[str, Any] = {}

    def metrics(_tree: Any) -> None:
        if clock.tick % ARM_METRICS_EVERY == 0:
            log_arms()
            # Blackboard changes since the last sample (comparing every key every tick
            # cost ~18 % of the episode's wall time).
            recorder.log_blackboard(
                blackboard_changes(board, py_trees.blackboard.Blackboard.storage)
            )
        outcomes = blackboard.read("outcomes") or {}
        harvested = sum(getattr(o, "outcome", "") == "harvested" for o in outcomes.values())
        recorder.log_scalar("trusses_harvested", float(harvested))
        wall = time.perf_counter() - wall0
        if wall > 0:
            recorder.log_scalar("real_time_factor", (clock.now() - sim0) / wall)

    runtime.tree.add_post_tick_handler(metrics)
