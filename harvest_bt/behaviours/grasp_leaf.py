"""GraspLeaf: Q2, then the right hand grasps the occluding leaf and lifts it.

The hand comes in edge-on, within the leaf's plane, along the midrib towards the
hinge and inwards (:func:`harvest_bt.behaviours.work_pose.leaf_approach`), so it does
not push the free-hinged leaf away; the lift turns the leaf about its hinge, tip up
(:func:`~harvest_bt.behaviours.work_pose.leaf_lift_target`). The hinge is estimated
from the perceiver's ``attachment`` pixel (where the leaf meets the stem) on the
frame's depth; without one, straight ahead of the grasp point.

When the last question found no truss because the hand holding the leaf up stood in
the camera's way (:data:`~harvest_bt.behaviours.clear_view.HAND_IN_VIEW`), the node
does not ask Q2 through the hand: it turns the held leaf further about its hinge
(hand up and out of the line of sight) while there is room, else it lets go, sends the
hand home and asks Q2 on the frame it then sees.

Shortcuts measured on colour hard seeds (``docs/integration_notes.md`` section 14): a
lift that stops within :data:`LIFT_SHORT_OK_M` of its target with the leaf held is taken
as done (the attempt looks again); Q2 on the held leaf after such a lift, or after the
full :data:`MAX_LIFT_RAD`, ends the leaf loop with the leaf held up
(:data:`LEAF_AT_LIMIT`); a grasp that stops on its way in (:data:`RETREAT_REASONS`)
backs off along its approach and the next attempt comes in another way from there, on
the same Q2 answer, instead of a retraction home and a new look.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from py_trees import common

from harvest_bt.approach.primitive_fields import approach_fields
from harvest_bt.approach.strategy import STRATEGIES, ApproachChoice
from harvest_bt.behaviours.clear_view import hand_blocked_view
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.perceiving import PerceivingNode
from harvest_bt.behaviours.primitive_action import NodeFailure, PrimitiveAction
from harvest_bt.behaviours.work_pose import (
    LEAF_LIFT_RAD,
    assumed_hinge,
    leaf_approach,
    leaf_lift_target,
    rounded,
    surface_normal,
)
from primitives.exceptions import HarvestBTError

#: Lift of a grasped leaf [m] when ``lift`` is ``offset``: up and back towards the robot.
DEFAULT_LIFT_OFFSET = (-0.06, 0.0, 0.12)

#: Default finger width to close to on a leaflet [m].
DEFAULT_LEAF_GRIP_WIDTH = 0.005


#: Rows either side of the attachment searched for the stem's depth [px].
STEM_ROWS_PX = 15
#: A further lift of a leaf still held after an attempt that did not uncover enough
#: [rad], up to MAX_LIFT_RAD about its hinge in all (the hinge's range ends at 1.6).
LIFT_STEP_RAD = 0.35
MAX_LIFT_RAD = 1.2
#: A leaf point this close to the held leaf's lifted grasp point is that leaf [m]. At
#: 0.06 m, colour hard seeds 2, 7 and 10 (of 0-31) took Q2's point 6.5-11 cm from the
#: hand (on the held, lifted leaf) for another leaf: the hand let go, the leaf fell back
#: and the grasp at that point ended ``missed``.
SAME_LEAF_M = 0.12
#: A ``lift`` that stopped (``ik_stalled``, ``collision``) this close to its target with
#: the leaf still in the hand did its work: the attempt goes on to look again instead of
#: letting go [m]. Measured on colour hard seeds 0-31: 11 of 54 lifts ended
#: ``ik_stalled`` 1.7-8.3 mm short (the leaf's hinge pulls the hand back), and each
#: cost a release, a retraction home and a new grasp.
LIFT_SHORT_OK_M = 0.012
#: Reasons of a stopped lift that :data:`LIFT_SHORT_OK_M` covers.
LIFT_SHORT_REASONS = ("ik_stalled", "collision")
#: Failure reason of an attempt whose Q2 points at the leaf the hand holds after a lift
#: that stopped short, or lifted to :data:`MAX_LIFT_RAD`: it turns no further, so the
#: leaf loop ends and the cutter goes in with the leaf held as it is (a further lift of
#: such a leaf stopped 12.5-13 mm short in 5 of 5 tries, hard seeds 0-31; letting a fully
#: lifted leaf go and grasping again ended ``missed`` in 3 of 3 hard seeds of 32, the
#: leaf falling back over the truss).
LEAF_AT_LIMIT = "leaf at its limit"
#: Grasp failures after which the hand backs off along its approach to the pre-grasp
#: pose and keeps the arm there (the next attempt comes in another way from there)
#: instead of retracting home: a reach that stopped on its way in.
RETREAT_REASONS = ("ik_stalled", "collision")
#: The back-off: this far from the grasp point against the approach [m] (the hand's
#: pre-grasp distance in the executor).
RETREAT_M = 0.14
#: Turn of the approach within the leaf's plane per consecutive failed attempt [rad],
#: from "along the midrib towards the hinge and inwards" (about 45 deg from +x towards
#: +y): the first grasp comes in turned by 1 rad, mostly along +y, from the right hand's
#: own side. Measured, colour hard seeds 0-31 (world yaw of the approach): 90-120 deg
#: held 33 of 47 grasps, 60-90 deg 45 of 96, 30-60 deg 32 of 80; the first grasp held
#: 27 / 32 with this order, 15 / 32 with (0, 0.5, -0.5, 1), 17 / 32 with (0.5, 0, 1, -0.5).
RETRY_TURNS_RAD = (1.0, 0.5, 0.0, -0.5)


@dataclass(frozen=True)
class GraspBasis:
    """What a grasp was planned on: a retry after a back-off plans on it again.

    Attributes:
        target: Key of the truss (id, rounded position).
        answer: Q2's answer (grasp point, pixel, leaf id).
        hinge: Estimated hinge [m].
        normal: Leaf normal from depth, or None.
    """

    target: tuple[Any, ...]
    answer: Any
    hinge: tuple[float, ...]
    normal: np.ndarray | None


@dataclass(frozen=True)
class HeldLeaf:
    """A leaf GraspLeaf lifted and the hand still holds.

    Attributes:
        target: Key of the truss it was lifted for (id, rounded position).
        point: Grasp point [m].
        hinge: Estimated hinge [m].
        angle: Lift about the hinge so far [rad].
        leaf_id: The perceiver's id of the leaf, or None.
        lifted_to: Where the last lift took the grasp point [m].
        at_limit: The last lift stopped short (:data:`LIFT_SHORT_OK_M`): the leaf turns
            no further (its hinge's range, or the hand's reach).
    """

    target: tuple[Any, ...]
    point: tuple[float, ...]
    hinge: tuple[float, ...]
    angle: float
    leaf_id: str | None
    lifted_to: tuple[float, ...]
    at_limit: bool = False


def _turn_about(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``v`` turned by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    return (
        v * np.cos(angle)
        + np.cross(axis, v) * np.sin(angle)
        + axis * float(axis @ v) * (1.0 - np.cos(angle))
    )


def hinge_estimate(
    obs: Any, answer: Any, stem_u: float | None = None
) -> tuple[float, float, float] | None:
    """The leaf's hinge from the answer's ``attachment`` pixel and the frame's depth.

    With the stem's image column ``stem_u`` (the occlusion answer's evidence), x and y
    come from the stem's depth behind the attachment (measured on colour moderate seeds
    0-11: 10-68 mm from the true hinge instead of 10-82 mm).
    Returns None when the perceiver gave no attachment or the depth there is invalid.
    """
    evidence = getattr(answer, "evidence", None) or {}
    att = evidence.get("attachment") if isinstance(evidence, dict) else None
    if att is None or obs is None or getattr(obs, "depth", None) is None:
        return None
    u, v = float(att[0]), float(att[1])
    h, w = obs.depth.shape[:2]
    if not (0 <= round(v) < h and 0 <= round(u) < w):
        return None
    depth = float(obs.depth[int(round(v)), int(round(u))])
    if not (depth > 0.05 and depth < 5.0):
        return None
    leaf_point = obs.pixel_to_world(u, v, depth)
    if stem_u is not None and 0 <= round(stem_u) < w:
        # The petiole meets the stem behind the leaf: the stem's own depth in its image
        # column, near the attachment's row and 1-25 cm behind the leaf there, gives the
        # hinge's x and y (the leaf pixel nearest the stem lies in front of it).
        cu, rv = int(round(stem_u)), int(round(v))
        column = obs.depth[max(rv - STEM_ROWS_PX, 0) : rv + STEM_ROWS_PX, max(cu - 2, 0) : cu + 3]
        behind = column[(column > depth + 0.01) & (column < depth + 0.25)]
        if behind.size:
            stem = obs.pixel_to_world(float(cu), v, float(np.median(behind)))
            return (float(stem[0]), float(stem[1]), float(leaf_point[2]))
    return tuple(float(c) for c in leaf_point)


class GraspLeaf(PrimitiveAction, PerceivingNode):
    """Ask where to grasp the occluding leaf (Q2), then ``grasp`` and ``lift`` it.

    If the hand still holds a leaf from an earlier attempt, it lets go first.

    Args:
        name: Node name.
        arm: The arm with the hand (``right``).
        owner: Branch owning the arm; the same owner as :class:`ReleaseLeaf`.
        lift_offset: Lift offset [m] (world frame), used when ``lift`` is ``offset``.
        lift: ``hinge`` (turn the leaf about its estimated hinge by ``lift_angle``) or
            ``offset`` (move the hand by ``lift_offset``).
        lift_angle: Turn about the hinge [rad].
        grip_width: Finger width to close to [m].
        speed: Tool speed as a fraction of nominal, in (0, 1.25].
        approach: Approach strategy, ``normal`` (the executor's default, along the
            plant-wall normal), ``candidates`` or ``templates``
            (:func:`harvest_bt.approach.choose_approach`).
    """

    SERVICES = ("clock", "channel", "arms", "perceiver", "observe", "decisions")

    def __init__(
        self,
        name: str | None = None,
        arm: str = "right",
        owner: str = "leaf",
        lift_offset: tuple[float, float, float] = DEFAULT_LIFT_OFFSET,
        lift: str = "hinge",
        lift_angle: float = LEAF_LIFT_RAD,
        grip_width: float = DEFAULT_LEAF_GRIP_WIDTH,
        speed: float = 1.0,
        approach: str = "normal",
    ) -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=True)
        if approach not in STRATEGIES:
            raise SetupError(f"{self.name}: approach {approach!r}; valid: {list(STRATEGIES)}")
        self.approach = approach
        self.last_approach: ApproachChoice | None = None
        if len(lift_offset) != 3:
            raise SetupError(f"{self.name}: lift_offset needs 3 components [m], got {lift_offset}")
        self.lift_offset = tuple(float(c) for c in lift_offset)
        if lift not in ("hinge", "offset"):
            raise SetupError(f"{self.name}: lift {lift!r}; valid: ['hinge', 'offset']")
        self.lift = lift
        self.lift_angle = float(lift_angle)
        self.grip_width = float(grip_width)
        self.speed = float(speed)
        #: The leaf this node lifted while the hand holds it, else None.
        self._held: HeldLeaf | None = None
        #: The hand let go and goes home to clear the view: plan (ask Q2) again after.
        self._look_again = False
        #: What the current grasp was planned on.
        self._basis: GraspBasis | None = None
        #: The grasp that failed and the failure, while the hand backs off.
        self._retreat: tuple[str, str] | None = None
        #: After a back-off: the basis the next attempt grasps on again, else None.
        self._retreated: GraspBasis | None = None
        #: The node fails with the hand holding the leaf up: the arm stays this branch's.
        self._keep_arm_on_failure = False

    def initialise(self) -> None:
        """Start afresh: no second look or back-off under way."""
        self._look_again = False
        self._retreat = None
        self._keep_arm_on_failure = False
        super().initialise()

    def update(self) -> common.Status:
        """Poll; once the hand is out of the camera's way, plan again (Q2 on a new frame).

        After a back-off (:meth:`retry`) the node fails with the grasp's reason, the
        hand at its pre-grasp pose and the arm still this branch's.
        """
        status = super().update()
        if status == common.Status.FAILURE:
            self._retreat = None  # the back-off itself failed: retract as after any failure
        if status == common.Status.SUCCESS and self._retreat is not None:
            reason, message = self._retreat
            self._retreated = self._basis
            return self.fail(self.outcome_for(reason), reason, message + "; backed off")
        if status == common.Status.SUCCESS and self._look_again:
            self._look_again = False
            self._planned = False  # the arm stays ours (keep_arm): the next tick asks Q2
            return common.Status.RUNNING
        return status

    def _can_lift_on(self, key: tuple[Any, ...]) -> bool:
        """Whether the hand holds this target's leaf with room to turn it further."""
        held = self._held
        return (
            held is not None
            and held.target == key
            and not held.at_limit
            and held.angle + LIFT_STEP_RAD <= MAX_LIFT_RAD + 1e-9
        )

    def _lift_on(self, why: str) -> list[dict[str, Any]]:
        """Turn the held leaf :data:`LIFT_STEP_RAD` further about its hinge (a ``lift``)."""
        held = self._held
        angle = held.angle + LIFT_STEP_RAD
        end = leaf_lift_target(held.point, held.hinge, angle)
        self._held = replace(held, angle=angle, lifted_to=tuple(float(c) for c in end))
        self.feedback_message = f"{why}: lift on to {angle:.2f} rad"
        return [{"arm": self.arm, "action": "lift", "speed": self.speed, "target": rounded(end)}]

    def _clear_the_view(self, key: tuple[Any, ...]) -> list[dict[str, Any]] | None:
        """The hand's answer to a view it blocked, or None when it did not block one.

        Lift the held leaf on by :data:`LIFT_STEP_RAD` while there is room; else let it
        go and send the hand home, and ask Q2 after (:meth:`update`).
        """
        if not hand_blocked_view(self.bb):
            return None
        self.bb.failure = None  # answered here: the next failure is the next question's
        if self._can_lift_on(key):
            return self._lift_on("the hand hid the truss")
        self._look_again = True
        self.feedback_message = "the hand hid the truss: let go and look again from home"
        return [
            {"arm": self.arm, "action": "release"},
            {"arm": self.arm, "action": "home", "speed": self.speed},
        ]

    def plan(self) -> list[dict[str, Any]]:
        """Q2 on a fresh frame; release a held leaf; grasp; lift (or clear the view first)."""
        target = self.bb.target
        if target is None:
            raise NodeFailure("failed", "no target")
        key = (str(target.id), tuple(round(float(c), 3) for c in target.position))
        aside = self._clear_the_view(key)
        if aside is not None:
            return aside
        basis, self._retreated = self._retreated, None
        if basis is not None and basis.target == key and not self.bb.holding_leaf:
            # The last grasp stopped short and the hand backed off to its pre-grasp pose,
            # in front of the leaf: the camera would see the hand, so grasp the leaf Q2
            # found then, coming in another way (the turn follows the failed attempts).
            obs, answer = None, basis.answer
            hinge, hinge_source, normal = basis.hinge, "kept", basis.normal
            point = [round(float(c), 5) for c in answer.point]
        else:
            obs = self.observe()
            try:
                answer = self.ask("leaf_grasp_point", obs, target)
            except HarvestBTError as exc:
                raise NodeFailure("failed", "perception", f"{self.name}: {exc}") from exc
            held = self._held
            if (
                self.bb.holding_leaf
                and held is not None
                and held.target == key
                and (held.at_limit or held.angle + LIFT_STEP_RAD > MAX_LIFT_RAD + 1e-9)
                and self._same_leaf(answer, held)
            ):
                self._keep_arm_on_failure = True
                raise NodeFailure(
                    "skipped", LEAF_AT_LIMIT, f"{self.name}: the held leaf turns no further"
                )
            if self.bb.holding_leaf and self._can_lift_on(key) and self._same_leaf(answer, held):
                # Q2 points at the leaf the hand still holds from the last attempt: it
                # uncovered some of the cut region but not enough, so turn it further
                # about its hinge instead of letting go and grasping it again (a cut
                # point next to the stem, where the leaf moves least, needs more).
                return self._lift_on("holding the leaf")
            point = [round(float(c), 5) for c in answer.point]
            occ = self.bb.occlusion
            evidence = (getattr(occ, "evidence", None) or {}) if occ is not None else {}
            hinge = hinge_estimate(obs, answer, evidence.get("stem_u"))
            hinge_source = "attachment" if hinge is not None else "assumed"
            if hinge is None:
                hinge = tuple(float(c) for c in assumed_hinge(point))
            normal = surface_normal(obs, answer.pixel)
        self._held = None
        self.bb.leaf_point = answer
        self._basis = GraspBasis(key, answer, tuple(float(c) for c in hinge), normal)
        plan: list[dict[str, Any]] = []
        if self.bb.holding_leaf:
            plan.append({"arm": self.arm, "action": "release"})
        grasp: dict[str, Any] = {
            "arm": self.arm,
            "action": "grasp",
            "target": point,
            "grip_width": self.grip_width,
            "speed": self.speed,
        }
        if self.approach == "normal":
            approach = leaf_approach(point, hinge)
            if normal is not None:
                # Edge-on: within the leaf's plane, the fingers closing across it; a
                # retry after failed attempts turns the approach within that plane
                # (the same grasp again would fail the same way).
                in_plane = approach - (approach @ normal) * normal
                if np.linalg.norm(in_plane) > 0.5:
                    turn = RETRY_TURNS_RAD[int(self.bb.failed_attempts) % len(RETRY_TURNS_RAD)]
                    approach = _turn_about(in_plane / np.linalg.norm(in_plane), normal, turn)
                    grasp["closing_axis"] = rounded(normal)
            grasp["approach"] = rounded(approach)
        else:
            try:
                fields, self.last_approach = approach_fields(
                    self.approach,
                    obs,
                    point,
                    self.arm,
                    self.service("channel").executor,
                    getattr(target, "box", None),
                )
            except HarvestBTError as exc:
                raise NodeFailure("failed", "approach", f"{self.name}: {exc}") from exc
            grasp.update(fields)
        plan.append(grasp)
        lift: dict[str, Any] = {"arm": self.arm, "action": "lift", "speed": self.speed}
        if self.lift == "hinge":
            end = leaf_lift_target(point, hinge, self.lift_angle)
            lift["target"] = rounded(end)
            self._held = HeldLeaf(
                key,
                tuple(point),
                tuple(hinge),
                self.lift_angle,
                answer.leaf_id,
                tuple(float(c) for c in end),
            )
        else:
            lift["offset"] = list(self.lift_offset)
        plan.append(lift)
        self.feedback_message = f"hinge {hinge_source} at {rounded(hinge, 3)}"
        return plan

    @staticmethod
    def _same_leaf(answer: Any, held: HeldLeaf) -> bool:
        """Whether Q2's answer is the leaf held up (same id, or near where the hand is).

        Without ids: within :data:`SAME_LEAF_M` of where the last lift took the grasp
        point, and nearer there than to where the leaf was grasped (a point where the
        held leaf lay before it was lifted is another leaf).
        """
        if answer.leaf_id is not None and held.leaf_id is not None:
            return bool(answer.leaf_id == held.leaf_id)
        p = np.asarray(answer.point, dtype=float)
        gap = float(np.linalg.norm(p - np.asarray(held.lifted_to)))
        return gap < SAME_LEAF_M and gap < float(np.linalg.norm(p - np.asarray(held.point)))

    def retry(self, primitive: dict[str, Any], result: Any) -> list[dict[str, Any]]:
        """A grasp that stopped on its way in: back off along the approach (a ``move``).

        Only for :data:`RETREAT_REASONS` and a grasp with an ``approach`` in the world
        frame; the rest of the plan (the lift) is dropped and the node then fails
        (:meth:`update`) without retracting the arm.
        """
        approach = primitive.get("approach")
        target = primitive.get("target")
        if (
            self._retreat is not None
            or self.approach != "normal"
            or primitive.get("action") != "grasp"
            or str(getattr(result, "reason", "")) not in RETREAT_REASONS
            or getattr(result, "held", None) is not None
            or not isinstance(approach, list)
            or not isinstance(target, list)
            or primitive.get("frame", "world") != "world"
            or self._basis is None
        ):
            return []
        a = np.asarray(approach, dtype=float)
        back = np.asarray(target, dtype=float) - RETREAT_M * a / np.linalg.norm(a)
        detail = getattr(result, "detail", "") or ""
        self._retreat = (
            str(result.reason),
            f"{self.arm} grasp: {result.reason}" + (f" ({detail})" if detail else ""),
        )
        self._queue.clear()  # no lift: the hand holds nothing
        self.feedback_message = f"grasp {result.reason}: backing off {RETREAT_M} m"
        return [
            {"arm": self.arm, "action": "move", "target": rounded(back, 5), "speed": self.speed}
        ]

    def terminate(self, new_status: common.Status) -> None:
        """As :class:`PrimitiveAction`, but a failure after a back-off keeps the arm.

        A retraction (the node failed or was preempted) opens the hand: the leaf it held
        is gone, so the next attempt neither lifts on from home nor counts on it.
        """
        keep = new_status == common.Status.FAILURE and (
            self._retreat is not None or self._keep_arm_on_failure
        )
        self._retreat = None
        self._keep_arm_on_failure = False
        if keep:
            return  # the hand waits at its pre-grasp pose, or holds the leaf up
        if new_status == common.Status.INVALID and self.status == common.Status.RUNNING:
            self._retreated = None  # preempted (not a composite resetting a finished node)
        super().terminate(new_status)
        arms = self.services.get("arms")
        if (
            new_status != common.Status.SUCCESS
            and arms is not None
            and arms.phase(self.arm) in ("stopping", "retracting")
        ):
            self._held = None
            self.bb.holding_leaf = False

    def accept(self, primitive: dict[str, Any], result: Any) -> bool:
        """A lift that stopped within :data:`LIFT_SHORT_OK_M`, leaf held: go on and look."""
        error_mm = float(getattr(result, "final_error_mm", float("nan")))
        accepted = (
            primitive.get("action") == "lift"
            and str(getattr(result, "reason", "")) in LIFT_SHORT_REASONS
            and getattr(result, "held", None) is not None
            and error_mm <= LIFT_SHORT_OK_M * 1000.0
        )
        if accepted:
            self.feedback_message = f"lift stopped {error_mm:.1f} mm short, leaf held: look again"
            if self._held is not None:
                self._held = replace(self._held, at_limit=True)
        return accepted

    def on_result(self, primitive: dict[str, Any], result: Any) -> None:
        """Track whether the hand holds the leaf."""
        action = primitive.get("action")
        if action == "release":
            self.bb.holding_leaf = False
            self._held = None
        elif action in ("grasp", "lift"):
            self.bb.holding_leaf = getattr(result, "held", None) is not None or action == "grasp"

    def outcome_for(self, reason: str) -> str:
        """A failed leaf attempt; the leaf loop decides what it means for the truss."""
        self.bb.holding_leaf = False
        self._held = None
        return "skipped"


class HomeAfterBackOff(PrimitiveAction):
    """The empty hand that backed off a failed grasp goes home; otherwise nothing.

    After :class:`GraspLeaf` backed off (the hand waits at its pre-grasp pose in front of
    the leaf, the arm still the leaf branch's) a cut must not find it in the way. A hand
    that holds the leaf up for the cutter, or that another branch holds or retracts,
    is left alone at once (no waiting for the arm). After its ``home`` the empty hand's
    arm is free again (a backhand cut's base move waits for both arms to be free).

    Args:
        name: Node name.
        arm: The arm with the hand (``right``).
        owner: Branch owning the arm (the same as :class:`GraspLeaf`).
        speed: Speed of the ``home`` as a fraction of nominal.
    """

    def __init__(
        self, name: str | None = None, arm: str = "right", owner: str = "leaf", speed: float = 1.0
    ) -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=False)
        self.speed = float(speed)
        self._idle = False

    def _backed_off(self) -> bool:
        if self.bb.holding_leaf or self.service("arms").owner(self.arm) != self.owner:
            return False
        last = self.service("channel").last_arm_primitive(self.arm)
        return last is not None and last.get("action") == "move"

    def _start(self) -> None:
        self._idle = not self._backed_off()
        if self._idle:
            self._planned = True  # nothing to do: SUCCESS on this tick, the arm untouched
            self._queue = []
            return
        super()._start()

    def terminate(self, new_status: common.Status) -> None:
        """Free the arm after the ``home``; leave it as it was when there was nothing to do."""
        if self._idle:
            return
        super().terminate(new_status)

    def plan(self) -> list[dict[str, Any]]:
        """One ``home``."""
        return [{"arm": self.arm, "action": "home", "speed": self.speed}]
