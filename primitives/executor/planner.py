"""Joint-space transit to a pre-grasp pose: where to go first, found by IK on a scratch copy.

A straight Cartesian line from where the tool is (home is low and close to the body) to
a pre-grasp pose in front of the plant drags the arm through the truss or into the torso,
and the differential IK, a local method, then stalls against its collision limit
(measured: leaf grasps on generated moderate scenes ended ``collision``, ``ik_stalled``
or ``unreachable`` 7 of 8 times). The same IK run *offline* — the real step of
:meth:`~primitives.executor.ik.DualArmIK.solve`, with its joint, velocity and collision
limits, integrated on a scratch configuration and never on the simulated state — from a
few starting postures finds a collision-free arm configuration at the pre-grasp pose
for most of them. :func:`plan_transit` returns the one nearest the arm's current
posture; the arm then moves there in joint space through its actuators (minimum-jerk,
under the same collision limit), and only the last straight stretch is Cartesian.

Planning is deterministic: the starting postures are fixed offsets from the current and
home postures (no random numbers).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from primitives.executor.trajectory import quat_angle

if TYPE_CHECKING:  # pragma: no cover
    from primitives.executor.executor import Executor
    from primitives.executor.ik import ArmIndex

#: Offline IK iterations per starting posture (each one control period of the IK).
PLAN_ITERATIONS: int = 220
#: A plan counts as reaching the pose within this distance [m] ...
PLAN_POSITION_TOLERANCE_M: float = 0.002
#: ... and this angle [deg].
PLAN_ORIENTATION_TOLERANCE_DEG: float = 2.0
#: A watched pair must keep this much more than its minimum distance at the plan [m].
PLAN_CLEARANCE_M: float = 0.003
#: A plan keeps every arm joint this far inside its range [rad].
PLAN_LIMIT_CLEARANCE_RAD: float = 0.15
#: Sub-targets and IK iterations per sub-target of the offline straight approach.
APPROACH_SAMPLES: int = 4
APPROACH_ITERATIONS: int = 15
#: Largest joint travel [rad] the straight approach may need (more is a wrist flip).
APPROACH_MAX_JOINT_TRAVEL_RAD: float = 1.2
#: Starts often converge to the same posture (measured on hard scenes: five of seven
#: starts to within 1e-9 rad). A posture within this of one whose straight approach
#: already failed [rad, every arm joint] is not followed again: it would fail the same
#: way (its tool starts within ~1e-7 m of the failed one's).
APPROACH_SAME_POSTURE_RAD: float = 1e-7
#: Via poses tried when no straight joint path is clear: (world x [m], height above
#: the pre-grasp pose [m]), pulled back towards the robot out of the hanging trusses,
VIA_POSES: tuple[tuple[float, float], ...] = ((0.22, 0.0), (0.22, 0.10), (0.30, 0.10))
#: ... each reached within this distance [m] (it need not be exact).
VIA_TOLERANCE_M: float = 0.04
#: Joint-space samples checked along the straight joint path to the plan.
PATH_SAMPLES: int = 12
#: Starting postures beyond the current and home ones: offsets [rad] of the six arm
#: joints (shoulder pan, shoulder lift, elbow, wrist 1, wrist 2, wrist 3) from home.
START_OFFSETS: tuple[tuple[float, ...], ...] = (
    (0.0, -0.8, 0.8, 0.0, 0.0, 0.0),
    (0.0, -1.2, 1.4, -0.6, 0.0, 0.0),
    (0.4, -0.8, 0.8, 0.0, 0.8, 0.0),
    (-0.4, -0.8, 0.8, 0.0, -0.8, 0.0),
    (0.0, -0.5, 0.3, 0.6, 1.2, 1.5),
    (0.0, -0.5, 0.3, 0.6, -1.2, -1.5),
)


@dataclass(frozen=True)
class TransitPlan:
    """An arm configuration at a pose, and how it was found.

    Attributes:
        q: The arm's six joint positions there [rad].
        start: Which starting posture led there (``current``, ``home`` or ``start{k}``).
        position_error_m: Tool position error of the plan [m].
        path_clear: Whether the joint path from the current posture (through ``via``
            when given) keeps every watched pair beyond its minimum distance and the arm
            out of the fruit (sampled).
        via: Joint positions [rad] to pass through first, or None (straight there).
    """

    q: np.ndarray
    start: str
    position_error_m: float
    path_clear: bool
    via: np.ndarray | None = None


def _clear(ex: Executor, data: mujoco.MjData, arm: str, margin: float) -> bool:
    """Whether every watched pair of ``arm`` in ``data`` is beyond its minimum + margin."""
    return not ex.pairs_within(data, arm, margin)


def _near_limit(idx: ArmIndex, q: np.ndarray) -> bool:
    """Whether an arm joint of ``q`` is within :data:`PLAN_LIMIT_CLEARANCE_RAD` of its limit.

    Such a plan leaves no room for the servos' overshoot or a contact's push (measured:
    wrist_1 planned 0.05 rad inside pi ended 0.017 rad past it).
    """
    return bool(
        np.any(q < idx.lower + PLAN_LIMIT_CLEARANCE_RAD)
        or np.any(q > idx.upper - PLAN_LIMIT_CLEARANCE_RAD)
    )


def _converge(
    ex: Executor, arm: str, q: np.ndarray, target: np.ndarray, quat: np.ndarray, iterations: int
) -> bool:
    """Run the IK step offline on the full configuration ``q`` (in place).

    Returns whether it stopped before ``iterations`` ran out (no solution, or a step
    below 1e-5 rad): then more iterations would not move ``q``.
    """
    qadr = ex.ik.arms[arm].qadr
    # The arm's qpos addresses as a slice when contiguous (an in-place add on a view).
    joints = (
        slice(int(qadr[0]), int(qadr[-1]) + 1)
        if np.array_equal(qadr, np.arange(qadr[0], qadr[-1] + 1))
        else qadr
    )
    solve = ex.ik.driven_velocity
    dt = ex.ik.dt
    targets = {arm: (target, quat)}  # read, never written, by the IK
    for _ in range(iterations):
        v = solve(q, targets)
        if v is None:  # no solution: solve() gives zeros, a step of nothing
            return True
        step = v * dt
        q[joints] += step
        # Every |step| below 1e-5 (the same test as max(|step|) < 1e-5, NaN included:
        # a NaN compares false either way), on the 6 floats without numpy's overhead.
        if all(abs(s) < 1e-5 for s in step.tolist()):
            return True
    return False


def _pose_error(
    ex: Executor, arm: str, q: np.ndarray, target: np.ndarray, quat: np.ndarray
) -> tuple[float, float]:
    """Tool position [m] and orientation [deg] error of configuration ``q``."""
    scratch = ex.planner_data
    s = ex.ik.arms[arm].site
    scratch.qpos[:] = q
    mujoco.mj_kinematics(ex.model, scratch)
    rot = np.empty(4)
    mujoco.mju_mat2Quat(rot, scratch.site_xmat[s])
    err = float(np.linalg.norm(scratch.site_xpos[s] - target))
    return err, float(np.degrees(quat_angle(rot, np.asarray(quat, dtype=float))))


def _fruit_clear(ex: Executor, data: mujoco.MjData, arm: str) -> bool:
    """Whether no collision geom of ``arm`` overlaps a fruit or rachis in ``data``.

    Fruits are not in the IK's collision limit (a tool works among them), but the arm
    sweeping through a truss on its way drags it and is dragged (bounding spheres
    first, then exact distances for the pairs that may touch).
    """
    arm_g = ex.planner_arm_geoms[arm]
    soft = ex.planner_soft_geoms
    if not len(soft):
        return True
    gap = np.linalg.norm(
        data.geom_xpos[arm_g][:, None, :] - data.geom_xpos[soft][None, :, :], axis=2
    ) - (ex.model.geom_rbound[arm_g][:, None] + ex.model.geom_rbound[soft][None, :])
    fromto = np.empty(6)
    for i, j in zip(*np.nonzero(gap < 0.0), strict=True):
        if mujoco.mj_geomDistance(ex.model, data, int(arm_g[i]), int(soft[j]), 0.01, fromto) < 0:
            return False
    return True


def plan_transit(
    ex: Executor,
    arm: str,
    position: np.ndarray,
    quat: np.ndarray,
    approach_to: np.ndarray | None = None,
) -> TransitPlan | None:
    """An arm configuration with the tool at ``(position, quat)``, or None if none found.

    Runs the executor's IK step offline on a scratch copy of the current state (the
    other arm, the base and the plant stay where they are) from the current posture,
    the home posture and :data:`START_OFFSETS`; keeps the results that reach the pose
    and clear every watched pair; returns the nearest to the current posture whose
    straight joint path is clear, else one reached through a via pose
    (:data:`VIA_POSES`) with a clear path, else None.

    Args:
        ex: The executor (its IK, model and current state are used read-only).
        arm: ``left`` or ``right``.
        position: Tool position [m], world frame.
        quat: Tool orientation (w, x, y, z).
        approach_to: The target of the straight approach that follows, or None: a
            plan counts only if that approach converges from it without a wrist flip.
    """
    idx = ex.ik.arms[arm]
    qa = idx.qadr
    base_q = ex.data.qpos.copy()
    for a in ex.q_cmd:
        base_q[ex.ik.arms[a].qadr] = ex.q_cmd[a]
    q_now = base_q[qa].copy()
    starts = [("current", q_now), ("home", ex.home_q[arm].copy())]
    starts += [
        (f"start{k}", ex.home_q[arm] + np.asarray(off)) for k, off in enumerate(START_OFFSETS)
    ]
    scratch = ex.planner_data
    target = np.asarray(position, dtype=float)
    found: list[TransitPlan] = []
    # The offline IK is a pure function of its start (same bits in, same bits out): a
    # start equal to an earlier one, or equal to it after the first iteration (the
    # current posture is often home itself, or home to within 1e-23 rad, which the
    # first step absorbs), would repeat its plan, which sorts after the earlier one and
    # is never the one returned; such a start is skipped.
    tried: set[bytes] = set()
    approach_failed: list[np.ndarray] = []  # postures whose straight approach failed
    for name, q0 in starts:
        q = base_q.copy()
        q[qa] = np.clip(q0, idx.lower, idx.upper)
        key = q[qa].tobytes()
        if key in tried:
            continue
        tried.add(key)
        stopped = _converge(ex, arm, q, target, quat, 1)
        key = q[qa].tobytes() + bytes([stopped])
        if key in tried:
            continue
        tried.add(key)
        if not stopped:
            _converge(ex, arm, q, target, quat, PLAN_ITERATIONS - 1)
        err, ang = _pose_error(ex, arm, q, target, quat)
        if err > PLAN_POSITION_TOLERANCE_M or ang > PLAN_ORIENTATION_TOLERANCE_DEG:
            continue
        if not _clear(ex, scratch, arm, PLAN_CLEARANCE_M) or _near_limit(idx, q[qa]):
            continue
        if approach_to is not None:
            if any(
                float(np.max(np.abs(q[qa] - f))) <= APPROACH_SAME_POSTURE_RAD
                for f in approach_failed
            ):
                continue
            # The straight approach from here must converge too (no wrist flip, no
            # joint limit on the way): follow it offline in short steps.
            qf = q.copy()
            end = np.asarray(approach_to, dtype=float)
            for lam in np.linspace(0.0, 1.0, APPROACH_SAMPLES + 1)[1:]:
                _converge(ex, arm, qf, target + lam * (end - target), quat, APPROACH_ITERATIONS)
            err, ang = _pose_error(ex, arm, qf, end, quat)
            moved = float(np.max(np.abs(qf[qa] - q[qa])))
            if (
                err > PLAN_POSITION_TOLERANCE_M
                or ang > PLAN_ORIENTATION_TOLERANCE_DEG
                or moved > APPROACH_MAX_JOINT_TRAVEL_RAD
                or _near_limit(idx, qf[qa])
            ):
                approach_failed.append(q[qa].copy())
                continue
        path_clear = _path_clear(ex, arm, base_q, q_now, q[qa])
        found.append(TransitPlan(q[qa].copy(), name, err, path_clear))
        if path_clear and name in ("current", "home"):
            break
    if not found:
        return None
    found.sort(key=lambda p: (not p.path_clear, float(np.max(np.abs(p.q - q_now)))))
    if found[0].path_clear:
        return found[0]
    # No straight joint path is clear: try through a via pose pulled back towards the
    # robot at the pre-grasp height (out of the trusses hanging in front of the plant).
    for via_x, dz in VIA_POSES:
        via_target = np.array([via_x, target[1], target[2] + dz])
        qv = base_q.copy()
        _converge(ex, arm, qv, via_target, quat, PLAN_ITERATIONS)
        err, _ = _pose_error(ex, arm, qv, via_target, quat)
        if err > VIA_TOLERANCE_M or not _clear(ex, scratch, arm, 0.0):
            continue
        if not _path_clear(ex, arm, base_q, q_now, qv[qa]):
            continue
        for plan in found:
            if _path_clear(ex, arm, base_q, qv[qa], plan.q):
                return TransitPlan(plan.q, plan.start, plan.position_error_m, True, qv[qa])
    return None  # no clear path: the caller reaches in Cartesian space instead


def _path_clear(
    ex: Executor, arm: str, base_q: np.ndarray, q_from: np.ndarray, q_to: np.ndarray
) -> bool:
    """Whether the straight joint path keeps the watched pairs and the fruit clear (sampled)."""
    scratch = ex.planner_data
    qa = ex.ik.arms[arm].qadr
    for lam in np.linspace(0.0, 1.0, PATH_SAMPLES)[1:]:
        scratch.qpos[:] = base_q
        scratch.qpos[qa] = q_from + lam * (q_to - q_from)
        mujoco.mj_kinematics(ex.model, scratch)
        if not _clear(ex, scratch, arm, 0.0) or not _fruit_clear(ex, scratch, arm):
            return False
    return True


def tool_path_steps(
    ex: Executor, arm: str, q1: np.ndarray, samples: int = PATH_SAMPLES
) -> list[float]:
    """Tool displacements [m] along the straight joint path to ``q1``.

    Between ``samples`` evenly spaced points of the path from the commanded joints
    (sampled forward kinematics on the planner's scratch data).
    """
    idx = ex.ik.arms[arm]
    scratch = ex.planner_data
    scratch.qpos[:] = ex.data.qpos
    q0 = ex.q_cmd[arm].copy()
    last = None
    steps: list[float] = []
    for lam in np.linspace(0.0, 1.0, samples):
        scratch.qpos[idx.qadr] = q0 + lam * (np.asarray(q1) - q0)
        mujoco.mj_kinematics(ex.model, scratch)
        p = scratch.site_xpos[idx.site].copy()
        if last is not None:
            steps.append(float(np.linalg.norm(p - last)))
        last = p
    return steps


def tool_path_length(ex: Executor, arm: str, q1: np.ndarray, samples: int = PATH_SAMPLES) -> float:
    """Length of the tool's path [m] along the straight joint path to ``q1`` (sampled FK)."""
    length = 0.0
    for step in tool_path_steps(ex, arm, q1, samples):
        length += step
    return length
