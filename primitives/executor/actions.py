"""State machines of the primitives, one generator per action.

Each ``run_<action>(ctx, p)`` is a generator: it yields once per control period and
returns ``(reason, detail)``. The physical gates (stated here as constants) decide
whether a grasp holds, a cut detaches a truss, the claws catch it and a placed body
lands in the bin; they read the simulated state (the executor is the physics), never
a ground-truth manifest.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np

from primitives.executor.arm import (
    BLADE_ACTUATOR,
    DEFAULT_APPROACH,
    GRIP_ACTUATOR,
    TRANSIT_TOOL_SPEED_FRACTION,
    ArmContext,
    quat_from_approach,
    quat_from_matrix,
)
from primitives.executor.geometry import point_body_distance, point_geom_distance
from primitives.executor.ik import TARGET_FRUIT_ARMS
from primitives.executor.planner import tool_path_steps
from primitives.executor.result import Reason
from primitives.executor.trajectory import MIN_JERK_PEAK, CartesianPlan, make_segment, min_jerk

Outcome = tuple[Reason, str]
Action = Generator[None, None, Outcome]

#: A grasp holds a body only if the pinch point is this close to its surface [m].
GRASP_TOLERANCE_M: float = 0.010
#: ``home`` first backs the tool out along its axis by this much [m] ...
HOME_BACK_OUT_M: float = 0.10
#: ... when the tool is farther out than this world x [m] (in the plants).
HOME_BACK_OUT_FROM_X_M: float = 0.35
#: ``home`` arrives when every arm joint is this close to the keyframe [rad].
HOME_TOLERANCE_RAD: float = 0.01
#: A joint-space sweep home that stopped short (a collision limit held the arm) backs
#: the tool out by this world offset [m] (towards the robot, up) and sweeps again, at
#: most HOME_DETOURS times; still short, ``home`` fails (``collision``, ``ik_stalled``).
HOME_DETOUR_M = np.array([-0.15, 0.0, 0.05])
HOME_DETOURS: int = 2
#: A grasp or cut whose reach ended within its gate's distance goes on to the gate when
#: the tool is also within this angle of the asked orientation [deg].
GATE_ORIENTATION_TOLERANCE_DEG: float = 10.0
#: ... and the fingers closed to within this of the requested width [m].
GRIP_WIDTH_TOLERANCE_M: float = 0.004
#: Longest time the tool may take to open or close [s].
TOOL_TIMEOUT_S: float = 0.8
#: A closing tool stopped by what it holds counts as closed once its opening changed
#: less than this [m] ...
TOOL_STOPPED_M: float = 0.0003
#: ... over this long [s] (the claws settle on a peduncle 0.2-0.35 s after the command;
#: waiting out TOOL_TIMEOUT_S cost 0.5 s per cut).
TOOL_STOPPED_WINDOW_S: float = 0.1
#: A cut detaches the truss only if the blade crossing point is this close to the
#: peduncle's cut point [m] ...
CUT_TOLERANCE_M: float = 0.008
#: ... and the peduncle crosses the blade plane (tool x-z) steeply: the cosine between
#: the peduncle axis and the tool's y axis (the plane's normal) is at least this.
CUT_ACROSS_COS: float = 0.7
#: Least norm of the approach's part perpendicular to a given cut axis before another
#: approach is tried [1].
MIN_ACROSS_APPROACH: float = 0.3
#: A leaf geom this close [m] to the blades' closing path blocks the cut.
LEAF_BLOCK_M: float = 0.003
#: The claws catch the cut truss if its part of the peduncle (cut point to end) passes
#: between the open claw pads: within this of the claw centre across the pads (tool x)
#: [m] ...
CLAW_REACH_M: float = 0.012
#: ... and within the pads' half-width plus the peduncle radius along tool y [m].
CLAW_HALF_WIDTH_M: float = 0.010
#: Depth range of the pads along the tool axis, relative to the claw centre [m].
CLAW_DEPTH_M: tuple[float, float] = (-0.027, 0.008)
#: The claws hold the peduncle only if they close to within this of its thickness [m].
CLAW_HOLD_SLACK_M: float = 0.004
#: Claw opening when they close on a peduncle, unless the primitive gives one [m].
CLAW_CLOSED_M: float = 0.006
#: The base's rail actuator, nominal speed [m/s] (half its joint speed limit; at 0.4,
#: colour 16 seeds per class, moderate seed 10 and hard seed 11 were lost), the
#: tolerance of a base move [m], its shortest duration and its settling time [s].
BASE_ACTUATOR: str = "base/rail"
BASE_NOMINAL_SPEED_M_S: float = 0.25
BASE_TOLERANCE_M: float = 0.002
MIN_BASE_MOVE_S: float = 0.3
BASE_SETTLE_S: float = 2.0
#: Height of the tool above a place's position when it lets go [m].
PLACE_HEIGHT_M: float = 0.15
#: Clearance of a carried body's lowest point over the place's rim [m].
PLACE_CLEARANCE_M: float = 0.03
#: How far the tool backs off upwards after letting go [m].
RETREAT_M: float = 0.08
#: Longest time a released body is given to land [s] ...
SETTLE_AFTER_RELEASE_S: float = 1.0
#: ... it has landed once its centre of mass is inside the place and moves slower
#: than this [m/s].
LANDED_SPEED_M_S: float = 0.05
#: Time the tool waits, open, before backing off from a released body [s] (0.15 s
#: lifted a truss still between the claws out of the bin, easy seed 5).
RELEASE_CLEAR_S: float = 0.3
#: Largest turn of a held leaf about its hinge per chord of a lift [rad].
ARC_STEP_RAD: float = 0.35
#: A leaf hinge this far past its range [rad] counts as overstretched ...
LEAF_OVERSTRETCH_RAD: float = 0.05
#: ... as does the held leaf lagging this far behind the hand's weld [m].
WELD_STRETCH_M: float = 0.02


def _reach_failed(status: Any, gate_tolerance: float = 0.0) -> Outcome | None:
    """The outcome of a failed reach, or None to go on.

    A grasp or cut whose reach ended short of the reach tolerance (held back, stalled,
    or a joint at its limit) but within its gate's tolerance of the target and within
    :data:`GATE_ORIENTATION_TOLERANCE_DEG` of its orientation goes on: the gate then
    judges, from where the tool really is, whether it holds or cuts.
    """
    if status.reason is Reason.OK:
        return None
    if (
        status.position_error_m <= gate_tolerance
        and status.orientation_error_deg <= GATE_ORIENTATION_TOLERANCE_DEG
    ):
        return None
    return status.reason, (
        f"reach ended {status.position_error_m * 1000:.1f} mm from the target "
        f"({status.orientation_error_deg:.1f} deg)"
    )


def _target_quat(ctx: ArmContext, p: Any) -> tuple[np.ndarray, np.ndarray | None]:
    """Orientation of a reach and its approach direction (None: no pre-grasp pose)."""
    orientation = getattr(p, "orientation", None)
    approach = getattr(p, "approach", None)
    cut_axis = getattr(p, "cut_axis", None)
    if cut_axis is not None:
        return _across_peduncle(np.asarray(cut_axis, float), approach)
    closing = getattr(p, "closing_axis", None)
    if closing is not None:
        a = np.asarray(approach if approach is not None else DEFAULT_APPROACH, dtype=float)
        return _closing_along(np.asarray(closing, float), a), a / np.linalg.norm(a)
    if orientation is not None:
        return np.asarray(orientation, dtype=float), None
    if approach is not None:
        a = np.asarray(approach, dtype=float)
        return quat_from_approach(a, ctx.arm), a
    if p.action in ("grasp", "cut_and_grip"):
        a = np.asarray(DEFAULT_APPROACH)
        return quat_from_approach(a, ctx.arm), a
    return ctx.command_pose()[1], None


def _across_peduncle(axis: np.ndarray, approach: Any | None) -> tuple[np.ndarray, np.ndarray]:
    """Cutter orientation with the blades across ``axis`` and the claws on its far side.

    Tool y is ``-axis`` (the claws sit at -y of the blades, so they end up on the
    truss's side); tool z (the approach) is the given approach, or +x, made
    perpendicular to the axis (or straight down when that leaves too little).
    """
    a = axis / np.linalg.norm(axis)
    for candidate in (approach, DEFAULT_APPROACH, (0.0, 0.0, -1.0)):
        if candidate is None:
            continue
        z = np.asarray(candidate, float)
        z = z - (z @ a) * a
        if np.linalg.norm(z) > MIN_ACROSS_APPROACH:
            break
    z = z / np.linalg.norm(z)
    y = -a
    x = np.cross(y, z)
    return quat_from_matrix(np.column_stack([x, y, z])), z


def _closing_along(closing: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """Tool orientation with +z along ``approach`` and +x (the closing axis) along ``closing``.

    ``closing`` loses its component along the approach; when nearly parallel to it the
    executor's default roll is kept instead.
    """
    z = approach / np.linalg.norm(approach)
    x = closing - (closing @ z) * z
    if np.linalg.norm(x) < MIN_ACROSS_APPROACH:
        return quat_from_approach(z, "right")
    x = x / np.linalg.norm(x)
    return quat_from_matrix(np.column_stack([x, np.cross(z, x), z]))


def _close_tool(ctx: ArmContext, actuator: str, width: float) -> Generator[None, None, bool]:
    """Close a tool to ``width`` [m]; done when there, or stopped (by what it holds).

    Returns True when within 1 mm of ``width``; a tool that stopped short (the change
    of its opening under :data:`TOOL_STOPPED_M` over :data:`TOOL_STOPPED_WINDOW_S`) or
    ran out of :data:`TOOL_TIMEOUT_S` returns False. The callers' gates then judge the
    opening it stopped at.
    """
    ctx.set_tool(actuator, width)
    window = max(int(round(TOOL_STOPPED_WINDOW_S / ctx.ex.control_dt)), 2)
    history: list[float] = []

    def closed_or_stopped() -> bool:
        opening = ctx.tool_width(actuator)
        history.append(opening)
        if abs(opening - width) < 1e-3:
            return True
        recent = history[-(window + 1) :]
        return len(recent) > window and max(recent) - min(recent) < TOOL_STOPPED_M

    yield from ctx.wait(TOOL_TIMEOUT_S, until=closed_or_stopped)
    return abs(ctx.tool_width(actuator) - width) < 1e-3


def run_move(ctx: ArmContext, p: Any) -> Action:
    """Reach ``target`` with the given orientation, approach, or the current one."""
    quat, approach = _target_quat(ctx, p)
    status = yield from ctx.reach_to(ctx.world_point(p.target, p.frame), quat, p.speed, approach)
    return _reach_failed(status) or (Reason.OK, "")


def run_home(ctx: ArmContext, p: Any) -> Action:
    """Joint-space move to the ``home`` keyframe (the tool keeps what it holds).

    A tool out in the plant first backs out along its own axis by
    :data:`HOME_BACK_OUT_M` (the way it came in), so that the joint-space sweep home
    does not drag it through the leaf it just let go. A tool that holds nothing and is
    open wider than at the keyframe then closes to the keyframe's opening for the
    sweep (the hand's fingers open 80 mm for a grasp and 40 mm at home: after a grasp
    that stopped on its way in, a finger open 40 mm off the centre line pressed a
    hanging fruit at 56 N on the way home, colour moderate seed 11); it never opens
    wider on the way.
    """
    tcp, _ = ctx.tool_pose()
    if float(tcp[0]) > HOME_BACK_OUT_FROM_X_M:
        back = tcp - HOME_BACK_OUT_M * ctx.tool_axes()[:, 2]
        yield from ctx.reach_to(back, ctx.command_pose()[1], p.speed, check_orientation=False)
    _narrow_empty_tool(ctx)
    home = ctx.ex.home_q[ctx.arm]

    def off_home() -> float:
        return float(np.max(np.abs(ctx.ex.data.qpos[ctx.index.qadr] - home)))

    # The tool's peak speed on the way stays under the transit's share of the cap.
    cap = ctx.ex.speed_profile(ctx.arm, p.speed).cap * TRANSIT_TOOL_SPEED_FRACTION
    for detour in range(HOME_DETOURS + 1):
        rate = _tool_path_peak_rate(ctx, home)
        yield from ctx.move_joints(home, p.speed, min_duration=MIN_JERK_PEAK * rate / cap)
        if off_home() > HOME_TOLERANCE_RAD:
            yield from ctx.wait(0.5, until=lambda: off_home() < HOME_TOLERANCE_RAD)
        if off_home() <= HOME_TOLERANCE_RAD or detour == HOME_DETOURS:
            break
        # The sweep stuck (a collision limit held the arm: a hanging truss in the
        # way): back the tool out towards the robot and up, then sweep again from there.
        tcp, quat = ctx.command_pose()
        yield from ctx.reach_to(tcp + HOME_DETOUR_M, quat, p.speed, check_orientation=False)
    if ctx.arm in TARGET_FRUIT_ARMS:
        ctx.ex.watch_cut_target(None)
    err = off_home()
    if err > HOME_TOLERANCE_RAD:
        reason = Reason.COLLISION if ctx.ex.arm_blocked(ctx.arm) else Reason.IK_STALLED
        return reason, (
            f"the arm stopped {err:.2f} rad from home (tolerance {HOME_TOLERANCE_RAD} rad) "
            f"after {HOME_DETOURS} detours"
        )
    return Reason.OK, ""


def _narrow_empty_tool(ctx: ArmContext) -> None:
    """Close an empty tool open wider than at the keyframe to the keyframe's opening."""
    ex = ctx.ex
    width = ex.home_tool_width[ctx.arm]
    if width is None or ex.holds.held[ctx.arm] is not None:
        return
    actuator = GRIP_ACTUATOR[ctx.arm]
    if float(ex.data.ctrl[ex.actuator_id(actuator)]) > width:
        ctx.set_tool(actuator, width)


def _tool_path_peak_rate(ctx: ArmContext, q1: np.ndarray, samples: int = 25) -> float:
    """Largest rate [m per unit path fraction] of the tool along the joint path to ``q1``.

    A minimum-jerk joint move of duration T moves the tool at most this times
    ``MIN_JERK_PEAK / T`` [m/s] (sampled forward kinematics on the planner's scratch data).
    """
    peak = 0.0
    for step in tool_path_steps(ctx.ex, ctx.arm, q1, samples):
        peak = max(peak, step * (samples - 1))
    return peak


def _planned_transit(ctx: ArmContext, p: Any) -> bool:
    """Whether a grasp's or a cut's way to its pre-grasp pose is planned (``transit``).

    The primitive's ``transit`` when given, else the executor's default for the arm
    (:attr:`Executor.transit_planning`: the right hand's grasps).
    """
    choice = getattr(p, "transit", None)
    if choice is None:
        return ctx.arm in ctx.ex.transit_planning
    return choice == "planned"


def run_grasp(ctx: ArmContext, p: Any) -> Action:
    """Open, reach the grasp point, close to ``grip_width``; hold only within tolerance.

    The hold needs the pinch point (``{arm}/tcp``) within :data:`GRASP_TOLERANCE_M`
    of a holdable body's surface and the fingers closed to within
    :data:`GRIP_WIDTH_TOLERANCE_M` of ``grip_width``, or stopped wider than it with
    every finger touching that body (clamped on it); otherwise ``missed``.
    """
    ex = ctx.ex
    actuator = GRIP_ACTUATOR[ctx.arm]
    if ex.holds.held[ctx.arm] is not None:
        return Reason.INVALID, f"the {ctx.arm} tool already holds {ex.holds.held_name(ctx.arm)}"
    ctx.set_tool(actuator, ex.tool_range(actuator)[1])
    quat, approach = _target_quat(ctx, p)
    target = ctx.world_point(p.target, p.frame)
    alternatives: tuple[np.ndarray, ...] = ()
    if getattr(p, "closing_axis", None) is not None:
        # Two fingers closing along +x or -x pinch alike: the hand rolled half a turn.
        w, x, y, z = quat
        alternatives = (np.array([-z, y, -x, w]),)
    status = yield from ctx.reach_to(
        target,
        quat,
        p.speed,
        approach,
        transit=_planned_transit(ctx, p),
        alternatives=alternatives,
    )
    failed = _reach_failed(status, GRASP_TOLERANCE_M)
    if failed:
        return failed
    yield from _close_tool(ctx, actuator, p.grip_width)
    width = ctx.tool_width(actuator)
    tcp, _ = ctx.tool_pose()
    best, best_d = None, float("inf")
    for body in ex.holds.holdable(ctx.arm):
        d, _ = point_body_distance(ex.model, ex.data, body, tcp)
        if d < best_d:
            best, best_d = body, d
    if best is None or best_d > GRASP_TOLERANCE_M:
        return Reason.MISSED, (
            f"pinch point {best_d * 1000:.1f} mm from the nearest holdable body "
            f"(tolerance {GRASP_TOLERANCE_M * 1000:.0f} mm)"
        )
    closed = abs(width - p.grip_width) <= GRIP_WIDTH_TOLERANCE_M
    clamped = width > p.grip_width and _fingers_touch(ctx, best)
    if not (closed or clamped):
        return Reason.MISSED, (
            f"fingers stopped at {width * 1000:.1f} mm, asked {p.grip_width * 1000:.1f} mm, "
            "and do not both touch the body"
        )
    ex.holds.attach(ctx.arm, best, tcp)
    ex.contacts.set_ignored(ctx.arm, [best])
    return Reason.OK, ""


def _fingers_touch(ctx: ArmContext, body: int) -> bool:
    """Whether every finger of the arm's tool is in contact with ``body`` (clamped)."""
    ex = ctx.ex
    fingers = ex.finger_bodies[ctx.arm]
    touching: set[int] = set()
    for i in range(ex.data.ncon):
        c = ex.data.contact[i]
        if c.dist > 0.0:
            continue
        b1, b2 = int(ex.model.geom_bodyid[c.geom1]), int(ex.model.geom_bodyid[c.geom2])
        if b1 == body and b2 in fingers:
            touching.add(b2)
        elif b2 == body and b1 in fingers:
            touching.add(b1)
    return bool(fingers) and touching == set(fingers)


def _leaf_overstretched(ctx: ArmContext) -> bool:
    ex = ctx.ex
    body = ex.holds.held[ctx.arm]
    if body is None:
        return False
    if ex.holds.weld_error(ctx.arm) > WELD_STRETCH_M:
        return True
    for j in ex.hinges_of(body):
        lo, hi = ex.model.jnt_range[j]
        q = ex.data.qpos[ex.model.jnt_qposadr[j]]
        if q < lo - LEAF_OVERSTRETCH_RAD or q > hi + LEAF_OVERSTRETCH_RAD:
            return True
    return False


def run_lift(ctx: ArmContext, p: Any) -> Action:
    """Move the tool (and what it holds) by ``offset`` or to ``target``.

    A held leaf bends on its hinge, and the hand yields to it (as a compliant
    wrist would): the tool follows the circle the pinch point can move on about the
    hinge, to the angle of the asked end point (:func:`_leaf_arc`), in chords of at
    most :data:`ARC_STEP_RAD`. Pulled past the hinge range by more than
    :data:`LEAF_OVERSTRETCH_RAD` (or lagging the hold by :data:`WELD_STRETCH_M`) it
    tears: the hand lets go, the arm stops and the result is ``leaf_overstretched``.
    """
    p0, q0 = ctx.command_pose()
    if p.offset is not None:
        target = ctx.tool_pose()[0] + np.asarray(p.offset, dtype=float)
    else:
        target = ctx.world_point(p.target, p.frame)
    arc = _leaf_arc(ctx, p0, target)
    if arc is not None:
        reach = ctx.follow(_arc_plan(ctx, arc, q0, p.speed))
    else:
        reach = ctx.reach_to(target, q0, p.speed)
    try:
        while True:
            next(reach)
            if _leaf_overstretched(ctx):
                reach.close()
                ctx.hold()
                ctx.ex.stop_arm(ctx.arm)
                ctx.ex.let_go(ctx.arm)
                ctx.set_tool(GRIP_ACTUATOR[ctx.arm], ctx.ex.tool_range(GRIP_ACTUATOR[ctx.arm])[1])
                return Reason.LEAF_OVERSTRETCHED, "the held leaf was pulled past its hinge range"
            yield
    except StopIteration as stop:
        status = stop.value
    return _reach_failed(status) or (Reason.OK, "")


def _leaf_arc(ctx: ArmContext, start: np.ndarray, target: np.ndarray) -> list[np.ndarray] | None:
    """Points on the held leaf's hinge circle from ``start`` to ``target``'s angle.

    None when the arm holds no hinged body. The circle is about the hinge axis
    through the pinch point; the angle is that of ``target`` projected on the circle's
    plane, so an offset straight up turns the leaf up by the angle it subtends.
    """
    ex = ctx.ex
    body = ex.holds.held[ctx.arm]
    hinges = ex.hinges_of(body) if body is not None else []
    if not hinges:
        return None
    j = hinges[0]
    anchor = ex.data.xanchor[j].copy()
    axis = ex.data.xaxis[j] / np.linalg.norm(ex.data.xaxis[j])
    r0 = np.asarray(start, float) - anchor
    along = float(r0 @ axis)
    u = r0 - along * axis
    radius = float(np.linalg.norm(u))
    d = np.asarray(target, float) - anchor
    w = d - float(d @ axis) * axis
    if radius < 1e-3 or float(np.linalg.norm(w)) < 1e-6:
        return None
    phi = float(np.arctan2(axis @ np.cross(u, w), u @ w))
    n = max(int(np.ceil(abs(phi) / ARC_STEP_RAD)), 1)
    points = []
    for k in range(1, n + 1):
        a = phi * k / n
        rot = u * np.cos(a) + np.cross(axis, u) * np.sin(a)
        points.append(anchor + along * axis + rot)
    return points


def _arc_plan(ctx: ArmContext, points: list[np.ndarray], quat: np.ndarray, speed: float) -> Any:
    """A plan through ``points`` (chords) holding the tool orientation ``quat``."""
    profile = ctx.ex.speed_profile(ctx.arm, speed)
    start, _ = ctx.command_pose()
    segments = []
    for a, b in zip([start, *points[:-1]], points, strict=True):
        segments.append(make_segment(a, b, quat, quat, points[-1], profile))
    return CartesianPlan(segments)


def run_release(ctx: ArmContext, p: Any) -> Action:
    """Open the tool (to ``grip_width`` or fully) and let go of what it holds.

    The opening stops short of the other arm (:meth:`ArmContext.open_tool`).
    """
    ex = ctx.ex
    actuator = GRIP_ACTUATOR[ctx.arm]
    width = p.grip_width if p.grip_width is not None else ex.tool_range(actuator)[1]
    ex.let_go(ctx.arm)
    if ctx.arm == "left":
        ctx.set_tool(BLADE_ACTUATOR, 0.0)
    return (yield from ctx.open_tool(actuator, width, TOOL_TIMEOUT_S))


def run_cut_and_grip(ctx: ArmContext, p: Any) -> Action:
    """Reach the cut point, close blades and claws: cut only within tolerance.

    The truss detaches (its peduncle weld switched off) only if the blade crossing
    point (``left/tcp``) is within :data:`CUT_TOLERANCE_M` of the peduncle's axis in
    its cuttable span (away from the stem and the rachis, see
    :meth:`WorldIndex.distance_to_cuttable`),
    the peduncle crosses the blades (:data:`CUT_ACROSS_COS`) and no leaf geom is
    within :data:`LEAF_BLOCK_M` of the blades' closing path; else ``cut_blocked``.
    The claws then hold the truss if its side of the peduncle passes between the claw
    pads (:data:`CLAW_REACH_M`, :data:`CLAW_HALF_WIDTH_M`, :data:`CLAW_DEPTH_M` in the
    tool frame) and clamp it (they close to within :data:`CLAW_HOLD_SLACK_M` of its
    thickness, or the truss stops them earlier); else it falls: ``dropped``.
    """
    ex = ctx.ex
    if ctx.arm != "left":
        return Reason.INVALID, "cut_and_grip needs the cutter-gripper (arm 'left')"
    if ex.holds.held[ctx.arm] is not None:
        return Reason.INVALID, f"the claws already hold {ex.holds.held_name(ctx.arm)}"
    ctx.set_tool(BLADE_ACTUATOR, 0.0)
    ctx.set_tool(GRIP_ACTUATOR["left"], ex.tool_range(GRIP_ACTUATOR["left"])[1])
    quat, approach = _target_quat(ctx, p)
    target = ctx.world_point(p.target, p.frame)
    # The arm keeps off the fruit of the truss it cuts (not its neighbours'), until
    # the truss is cut or the arm is home.
    cuts = ex.cut_points()
    if cuts:
        ex.watch_cut_target(min(cuts, key=lambda t: float(np.linalg.norm(cuts[t] - target))))
    status = yield from ctx.reach_to(
        target, quat, p.speed, approach, transit=_planned_transit(ctx, p)
    )
    failed = _reach_failed(status, CUT_TOLERANCE_M)
    if failed:
        return failed
    tcp, _ = ctx.tool_pose()
    axes = ctx.tool_axes()
    truss, why = _cut_gate(ctx, tcp, axes)
    # Close blades and claws either way: the tool does what it was told.
    width = p.grip_width if p.grip_width is not None else CLAW_CLOSED_M
    ctx.set_tool(BLADE_ACTUATOR, 1.0)
    yield from _close_tool(ctx, GRIP_ACTUATOR["left"], width)
    if truss is None:
        return Reason.CUT_BLOCKED, why
    caught = _claws_around(ctx, truss, tcp_at_cut=tcp, axes=axes)
    opening = ctx.tool_width(GRIP_ACTUATOR["left"])
    thickness = 2.0 * float(ex.model.geom_size[ex.peduncle_geoms(truss)[0], 0])
    ex.detach_truss(truss, carrier=ctx.arm)
    if not caught:
        ex.unwatch_body(truss)
        yield from ctx.wait(0.3)
        return Reason.DROPPED, "the truss's peduncle was not between the claws: the truss fell"
    # Clamped: closed down to the peduncle, or stopped early by the truss between them.
    clamped = opening <= thickness + CLAW_HOLD_SLACK_M or opening > width + CLAW_HOLD_SLACK_M
    if not clamped:
        ex.unwatch_body(truss)
        yield from ctx.wait(0.3)
        return Reason.DROPPED, (
            f"the claws closed to {opening * 1000:.1f} mm without clamping the peduncle "
            f"({thickness * 1000:.1f} mm thick): the truss fell"
        )
    ex.holds.attach("left", truss)
    ex.contacts.set_ignored("left", [truss])
    ex.watch_held("left", truss)
    return Reason.OK, ""


def _claws_around(ctx: ArmContext, truss: int, tcp_at_cut: np.ndarray, axes: np.ndarray) -> bool:
    """Whether the truss's side of the peduncle (cut point to end) passes the claws."""
    ex = ctx.ex
    a, b = ex.world.peduncle_segment(ex.data, truss)
    origin = ex.data.xpos[truss]  # the truss body's origin is where it hangs on the stem
    far = a if np.linalg.norm(a - origin) > np.linalg.norm(b - origin) else b
    cut = tcp_at_cut
    claw = ex.data.site_xpos[ex.claw_site]
    for s in np.linspace(0.0, 1.0, 41):
        local = axes.T @ (cut + s * (far - cut) - claw)
        if (
            abs(local[0]) <= CLAW_REACH_M
            and abs(local[1]) <= CLAW_HALF_WIDTH_M
            and CLAW_DEPTH_M[0] <= local[2] <= CLAW_DEPTH_M[1]
        ):
            return True
    return False


def _cut_gate(ctx: ArmContext, tcp: np.ndarray, axes: np.ndarray) -> tuple[int | None, str]:
    """The truss whose peduncle the blades would cut here, or None and why not."""
    ex = ctx.ex
    best, best_d = None, float("inf")
    for truss in ex.cut_points():
        d = ex.world.distance_to_cuttable(ex.data, truss, tcp)
        if d < best_d:
            best, best_d = truss, d
    if best is None:
        return None, "no truss in the scene"
    if best_d > CUT_TOLERANCE_M:
        return None, (
            f"blades {best_d * 1000:.1f} mm from the nearest peduncle's cuttable span "
            f"(tolerance {CUT_TOLERANCE_M * 1000:.0f} mm)"
        )
    axis = ex.peduncle_axis(best)
    closing = axes[:, 0]
    if abs(float(axis @ axes[:, 1])) < CUT_ACROSS_COS:
        return None, "the peduncle does not cross the blades (it lies in their plane)"
    # Leaf geoms near the blades' closing path (tool x through the crossing point).
    path = [
        tcp + s * closing + h * axes[:, 2]
        for s in np.linspace(-0.02, 0.02, 9)
        for h in (-0.01, 0.0, 0.01)
    ]
    for g in ex.leaf_geoms():
        for pt in path:
            if point_geom_distance(ex.model, ex.data, g, pt) < LEAF_BLOCK_M:
                name = ex.model.geom(g).name
                return None, f"leaf geom '{name}' is between the blades"
    return best, ""


def run_place(ctx: ArmContext, p: Any) -> Action:
    """Carry what the arm holds above the named place, let go, check that it landed.

    The tool goes where the held body's centre of mass is above the place and its
    lowest point clears the place's rim by :data:`PLACE_CLEARANCE_M` (at least
    :data:`PLACE_HEIGHT_M` above the place); it lets go, opens, backs off upwards by
    :data:`RETREAT_M` so the body does not rest on the tool, and waits for it to land.
    """
    ex = ctx.ex
    body = ex.holds.held[ctx.arm]
    if body is None:
        return Reason.INVALID, f"the {ctx.arm} tool holds nothing to place"
    place = np.asarray(ex.profile.places[p.place], dtype=float)
    tcp, q0 = ctx.command_pose()
    com = ex.data.xipos[body]
    lowest = ex.lowest_point(body)
    rim = ex.place_rim(p.place)
    above = np.array(
        [
            place[0] + tcp[0] - com[0],
            place[1] + tcp[1] - com[1],
            max(place[2] + PLACE_HEIGHT_M, rim + (tcp[2] - lowest) + PLACE_CLEARANCE_M),
        ]
    )
    status = yield from ctx.reach_to(above, q0, p.speed, check_orientation=False)
    if status.reason is not Reason.OK and status.position_error_m > 0.05:
        return _reach_failed(status) or (Reason.OK, "")
    ex.let_go(ctx.arm)
    actuator = GRIP_ACTUATOR[ctx.arm]
    ctx.set_tool(actuator, ex.tool_range(actuator)[1])
    if ctx.arm == "left":
        ctx.set_tool(BLADE_ACTUATOR, 0.0)
    yield from ctx.wait(RELEASE_CLEAR_S)
    _, q1 = ctx.command_pose()
    yield from ctx.reach_to(ctx.tool_pose()[0] + [0.0, 0.0, RETREAT_M], q1, p.speed)
    yield from ctx.wait(SETTLE_AFTER_RELEASE_S, until=_landed(ctx, p.place, body))
    if not ex.in_place(p.place, body):
        pos = ex.data.xipos[body]
        return Reason.DROPPED, (
            f"released body's centre of mass came to rest at {np.round(pos, 3).tolist()}"
        )
    return Reason.OK, ""


def _landed(ctx: ArmContext, place: str, body: int) -> Any:
    """A check, called once per period: ``body`` rests in ``place`` (:data:`LANDED_SPEED_M_S`)."""
    ex = ctx.ex
    last = [ex.data.xipos[body].copy()]

    def check() -> bool:
        pos = ex.data.xipos[body].copy()
        speed = float(np.linalg.norm(pos - last[0])) / ex.control_dt
        last[0] = pos
        return speed < LANDED_SPEED_M_S and ex.in_place(place, body)

    return check


def run_move_base(ctx: ArmContext, p: Any) -> Action:
    """Slide the base to the rail position of ``p`` on a minimum-jerk profile.

    The base's position actuator ``base/rail`` follows the profile; both arms hold
    their commanded joint posture (they ride along). Before it moves, the swept path
    is checked (:meth:`Executor.base_path_blocked`): if the arms, held as they are,
    would come closer than their minimum distance to a rigid part (the bin), nothing
    moves and the result is ``collision``. Succeeds once the base is within
    :data:`BASE_TOLERANCE_M` of the goal and nearly still.
    """
    from primitives.validation import rail_position_of

    ex = ctx.ex
    start = ex.rail_position()
    goal = rail_position_of(p, ex.profile, start)
    ex.base_goal = goal
    blocked = ex.base_path_blocked(start, goal)
    if blocked:
        return Reason.COLLISION, blocked
    speed = BASE_NOMINAL_SPEED_M_S * p.speed
    duration = max(MIN_BASE_MOVE_S, 1.875 * abs(goal - start) / speed)
    t0 = ctx.now
    while ctx.now < t0 + duration:
        tau = min((ctx.now + ex.control_dt - t0) / duration, 1.0)
        ex.set_tool(BASE_ACTUATOR, start + min_jerk(tau) * (goal - start))
        yield
    ex.set_tool(BASE_ACTUATOR, goal)
    settled = yield from ctx.wait(
        BASE_SETTLE_S,
        until=lambda: (
            abs(ex.rail_position() - goal) < BASE_TOLERANCE_M and abs(ex.rail_velocity()) < 0.01
        ),
    )
    if not settled:
        return Reason.TIMEOUT, (
            f"the base stopped {abs(ex.rail_position() - goal) * 1000:.1f} mm from rail "
            f"{goal:.3f} m (tolerance {BASE_TOLERANCE_M * 1000:.0f} mm)"
        )
    return Reason.OK, ""


RUNNERS = {
    "move_base": run_move_base,
    "move": run_move,
    "home": run_home,
    "grasp": run_grasp,
    "lift": run_lift,
    "release": run_release,
    "cut_and_grip": run_cut_and_grip,
    "place": run_place,
}
