"""PositionBase: slide the base to where the current step works best, then look again.

Three goals:

- ``truss``: before working on the target, the rail position of
  :func:`harvest_bt.behaviours.work_pose.rail_for_truss` (cut point on the cutter's
  side, farther on it when the cutter will come in backhand, or between cut point and
  occluding leaf so both tools reach). The cut point
  and leaf are estimated on a fresh frame (Q3 and, when occluded, Q2; the truss's own
  position when perception cannot answer). The head camera rides with the base, so
  after the move the node looks again (``find_trusses``) and replaces ``target`` by
  the truss seen nearest to where the old one was.
- ``place``: the nearest rail position from which the left arm's workspace holds the
  place (the bin) with a margin; nothing when it already does.
- ``work``: back to the working position (``work_rail``), so the camera sees the
  whole stretch of row again.

The base moves by a ``move_base`` primitive sent on the channel (the channel's
``move_base``), checked and recorded like every primitive. The executor checks the
swept path with the arms held as they are, so for ``place`` the arm holding the truss
(still at the cut point, among the stems) first carries it out of the plants: a
straight ``move`` back from the plant wall, or ``home`` if that fails (primitives of
the branch ``owner`` that holds the arm).

For ``truss`` and ``work`` a base move the executor refuses or fails leaves the base
where it is: the node still succeeds (the arms try from there) and says why in its
feedback. For ``place`` it is a FAILURE with the reason (``base collision``, ``carry
ik_stalled``, ...): from where the base is the place is out of reach, so the branch's
arm retracts (lets the truss go, goes home).
"""

from __future__ import annotations

import math
from typing import Any, Literal

from py_trees import common

from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.perceiving import PerceivingNode
from harvest_bt.behaviours.work_pose import peduncle_direction, rail_for_truss
from primitives.exceptions import HarvestBTError

Goal = Literal["truss", "place", "work"]
GOALS: tuple[str, ...] = ("truss", "place", "work")

#: Moves shorter than this are not made [m].
MIN_MOVE_M = 0.01
#: Keep the place this far inside the arm's workspace box along y [m].
PLACE_MARGIN_M = 0.05
#: Before a base move for ``place`` the tool backs off the plant wall this far (-x) [m].
CARRY_BACK_M = 0.15
#: ... and rises this much [m].
CARRY_UP_M = 0.03
#: After the move, a truss seen within this of the old target is the target [m].
RELOOK_MATCH_M = 0.12


class PositionBase(PerceivingNode):
    """Move the base for the next step (``truss``, ``place`` or ``work``).

    Args:
        name: Node name; default ``PositionBase[<goal>]``.
        goal: ``truss``, ``place`` or ``work``.
        arm: Arm whose workspace holds the place (goal ``place``).
        place: Named place in the robot profile (goal ``place``).
        max_rail: Highest rail position the base is sent to [m] (None: the profile's
            rail range). With the arms home, the default scene's bin stops the left
            arm beyond about 0.21 m.
        speed: Base speed as a fraction of nominal, in (0, 1].
        with_leaf: Goal ``truss``: leave room for the right hand at an occluding leaf
            (False for a tree that leaves leaves alone).
        ask_cut: Goal ``truss``: ask the perceiver for the cut point (False: use the
            truss's position, for trees that do not ask Q3).
        owner: Goal ``place``: the branch holding ``arm`` with the truss (the owner of
            :class:`~harvest_bt.behaviours.cut_and_grip.CutAndGrip` and
            :class:`~harvest_bt.behaviours.place.Place`).
    """

    SERVICES = ("clock", "channel", "perceiver", "observe", "decisions")

    def __init__(
        self,
        name: str | None = None,
        goal: Goal = "truss",
        arm: str = "left",
        place: str = "bin",
        max_rail: float | None = 0.2,
        speed: float = 1.0,
        with_leaf: bool = True,
        ask_cut: bool = True,
        owner: str = "cut",
    ) -> None:
        if goal not in GOALS:
            raise SetupError(f"PositionBase: goal {goal!r}; valid goals: {list(GOALS)}")
        super().__init__(name or f"PositionBase[{goal}]")
        self.goal = goal
        self.arm = arm
        self.place = place
        self.max_rail = max_rail
        self.speed = float(speed)
        self.with_leaf = bool(with_leaf)
        self.ask_cut = bool(ask_cut)
        self.owner = owner
        self._handle: Any = None
        self._carry: Any = None
        self._carry_plan: list[dict[str, Any]] = []
        self._homed_for_base = False
        self._failure: tuple[str, str] | None = None
        self._rail_goal = 0.0
        self._base_waiting = False

    # ---------------------------------------------------------------- geometry
    def _clamp(self, rail: float) -> float:
        lo, hi = self._profile().rail_range
        if self.max_rail is not None:
            hi = min(hi, self.max_rail)
        return float(min(max(rail, lo), hi))

    def _estimate(self, question: str, obs: Any) -> Any:
        try:
            return self.ask(question, obs, self.bb.target)
        except HarvestBTError:
            return None

    def goal_rail(self) -> float | None:
        """The rail position to go to, or None to stay."""
        rail = float(self.bb.rail_position)
        if self.goal == "work":
            return float(self.bb.work_rail)
        if self.goal == "place":
            profile = self._profile()
            y = float(profile.places[self.place][1])
            lo, hi = profile.arm(self.arm).workspace_at(0.0)
            need_lo = y - (hi[1] - PLACE_MARGIN_M)
            need_hi = y - (lo[1] + PLACE_MARGIN_M)
            if need_lo <= rail <= need_hi:
                return None
            return need_lo if rail < need_lo else need_hi
        target = self.bb.target
        if target is None:
            return None
        obs = self.bb.observation  # the frame Q1 was just asked on (nothing moved since)
        if obs is None:
            obs = self.observe()
        cut = self._estimate("cut_point", obs) if self.ask_cut else None
        cut_y = float(cut.point[1]) if cut is not None else float(target.position[1])
        axis = None
        if cut is not None:
            axis = peduncle_direction(getattr(cut, "axis", None), cut.point, target.position)
        leaf_y = None
        if self.with_leaf and self.bb.occluded:
            leaf = self._estimate("leaf_grasp_point", obs)
            leaf_y = float(leaf.point[1]) if leaf is not None else cut_y
        return rail_for_truss(cut_y, leaf_y, axis=axis)

    # ---------------------------------------------------------------- lifecycle
    def initialise(self) -> None:
        """Choose the rail position; carry the truss home first (``place``), or start the base."""
        self._handle = None
        self._carry = None
        self._carry_plan = []
        self._homed_for_base = False
        self._failure = None
        self._base_waiting = False
        self.feedback_message = ""
        goal = self.goal_rail()
        if goal is None:
            self.feedback_message = "base stays"
            return
        goal = self._clamp(goal)
        if abs(goal - float(self.bb.rail_position)) < MIN_MOVE_M:
            self.feedback_message = "base stays"
            return
        self._rail_goal = goal
        if self.goal == "place":
            self._carry_plan = self._carry_primitives()
            if self._carry_plan:
                self._send_carry()
                return
        self._start_base()

    def _carry_primitives(self) -> list[dict[str, Any]]:
        """Primitives that take the branch's arm out of the plants before the base moves.

        Nothing when the arm is not this branch's or is home (its last primitive was
        ``home``). After a reach to a world target (the cut) the tool backs off
        :data:`CARRY_BACK_M` from the plant wall (-x) and up :data:`CARRY_UP_M` in a
        straight line, keeping its orientation; ``home`` follows only if that fails (a
        joint-space home swings the hanging truss across the other arm). A base move
        that then fails (``timeout``, ``collision``) is tried once more after ``home``:
        after a backhand cut the forearm sticks out along the row and, with the base
        moving, met leaves and the next plant's truss (measured: the demo scene's easy
        truss and hard seed 8 ended ``base timeout``, 10-43 mm short; going home before
        every such base move instead dropped 1 of 16 easy trusses and added 1 s).
        """
        arms = self.services.get("arms")
        if arms is not None and arms.owner(self.arm) != self.owner:
            return []  # not this branch's arm: leave it alone
        last = self.service("channel").last_arm_primitive(self.arm)
        if last is None or last.get("action") == "home":
            return []
        home = {"arm": self.arm, "action": "home", "speed": self.speed}
        target = last.get("target")
        if last.get("frame", "world") != "world" or not isinstance(target, list):
            return [home]
        lo, _ = self._profile().arm(self.arm).workspace_at(float(self.bb.rail_position))
        back = [
            round(max(float(target[0]) - CARRY_BACK_M, lo[0] + PLACE_MARGIN_M), 5),
            round(float(target[1]), 5),
            round(float(target[2]) + CARRY_UP_M, 5),
        ]
        if back[0] >= float(target[0]) - 1e-3:
            return [home]
        return [{"arm": self.arm, "action": "move", "target": back, "speed": self.speed}, home]

    def _place_within_reach(self) -> bool:
        """Whether the place lies inside the arm's box from where the base stands now.

        The rail the base was sent to keeps the place :data:`PLACE_MARGIN_M` inside the
        box; a base that stopped short by less than that still has it inside.
        """
        rail_now = getattr(self.service("channel").executor, "rail_position", None)
        if not callable(rail_now):
            return False
        return abs(float(rail_now()) - self._rail_goal) < PLACE_MARGIN_M

    def _home_then_retry(self) -> bool:
        """After a failed base move for ``place``: send the arm home, then the base again.

        Once per node run, and only when the arm is this branch's and its last primitive
        was not ``home``. True when the home was sent.
        """
        if self._homed_for_base:
            return False
        self._homed_for_base = True
        arms = self.services.get("arms")
        if arms is not None and arms.owner(self.arm) != self.owner:
            return False
        last = self.service("channel").last_arm_primitive(self.arm)
        if last is None or last.get("action") == "home":
            return False
        self._carry_plan = [{"arm": self.arm, "action": "home", "speed": self.speed}]
        self._send_carry()
        return self._carry is not None

    def _send_carry(self) -> None:
        primitive = self._carry_plan.pop(0)
        try:
            self._carry = self.service("channel").send(
                primitive, node=self.name, truss=self.truss_id
            )
        except HarvestBTError as exc:
            if self._carry_plan:
                self._send_carry()
                return
            self._failure = ("carry refused", f"{self.arm} arm cannot carry the truss: {exc}")
            return
        self.feedback_message = (
            f"{self.arm} arm carries the truss out ({primitive['action']}) before the base moves"
        )

    def _start_base(self) -> None:
        """Send the base move, or wait (``_base_waiting``) while an arm still moves.

        The executor runs a base move only with both arms idle; in a parallel branch
        (:func:`~harvest_bt.behaviours.idioms.deliver`) the other arm may still be on
        its way home.
        """
        channel = self.service("channel")
        self._base_waiting = bool(channel.running())
        if self._base_waiting:
            self.feedback_message = "base waits for both arms to be still"
            return
        try:
            self._handle = self.service("channel").move_base(
                self._rail_goal, node=self.name, speed=self.speed, truss=self.truss_id
            )
        except HarvestBTError as exc:
            if self.goal == "place":
                self._failure = (
                    "base refused",
                    f"base move to rail {self._rail_goal:+.3f} m refused: {exc}",
                )
            else:
                self.feedback_message = f"base stays: {exc}"

    def _fail_place(self, reason: str, message: str) -> common.Status:
        """FAILURE of goal ``place``; the branch's arm retracts (it cannot reach the place)."""
        self._failure = None
        arms = self.services.get("arms")
        if arms is not None and arms.owner(self.arm) == self.owner:
            arms.retract(self.arm, self.owner, f"{self.name} failed: {reason}")
        return self.fail("failed", reason, f"{self.name}: {message}")

    def update(self) -> common.Status:
        """Poll the carry home and the base; on arrival look again (goal ``truss``)."""
        channel = self.service("channel")
        if self._failure is not None:
            return self._fail_place(*self._failure)
        if self._base_waiting:
            self._start_base()
            if self._failure is not None:
                return self._fail_place(*self._failure)
            if self._base_waiting:
                return common.Status.RUNNING
            if self._handle is None:
                return common.Status.SUCCESS
            self.feedback_message = f"base to rail {self._rail_goal:+.3f} m"
            return common.Status.RUNNING
        if self._carry is not None:
            result = channel.poll(self._carry)
            if str(result.status) == "running":
                return common.Status.RUNNING
            record = channel.record_of(self._carry)
            self._carry = None
            if str(result.status) != "succeeded":
                if self._carry_plan:  # the straight back-off failed: home instead
                    self._send_carry()
                    if self._failure is not None:
                        return self._fail_place(*self._failure)
                    return common.Status.RUNNING
                detail = getattr(result, "detail", "") or ""
                action = record.json.get("action", "?") if record else "?"
                return self._fail_place(
                    f"carry {result.reason}",
                    f"{self.arm} {action} with the truss: {result.reason}"
                    + (f" ({detail})" if detail else ""),
                )
            self._carry_plan = []
            self._start_base()
            if self._failure is not None:
                return self._fail_place(*self._failure)
            if self._base_waiting:
                return common.Status.RUNNING
            self.feedback_message = f"base to rail {self._rail_goal:+.3f} m"
            return common.Status.RUNNING if self._handle is not None else common.Status.SUCCESS
        if self._handle is None:
            return common.Status.SUCCESS
        result = channel.poll(self._handle)
        if str(result.status) == "running":
            return common.Status.RUNNING
        self._handle = None
        rail_now = getattr(channel.executor, "rail_position", None)
        if str(result.status) != "succeeded":
            if callable(rail_now):
                self.bb.rail_position = float(rail_now())
            detail = getattr(result, "detail", "") or ""
            if self.goal == "place" and not self._homed_for_base and self._place_within_reach():
                # Stopped short (the held truss against leaves or a stem) but with the
                # place still in the arm's box: place from here. A home with the truss
                # held turns the tool and the truss with it, and released over the bin
                # a truss lying across came to rest on its rim (hard 26, 45, 66, 71).
                self.feedback_message = (
                    f"base {result.reason} short of rail {self._rail_goal:+.3f} m, "
                    f"the {self.place} within reach: placing from here"
                )
                return common.Status.SUCCESS
            if self.goal == "place" and self._home_then_retry():
                self.feedback_message = f"base {result.reason}: {self.arm} arm home, then again"
                return common.Status.RUNNING
            if self.goal == "place":
                return self._fail_place(
                    f"base {result.reason}",
                    f"base move to rail {self._rail_goal:+.3f} m {result.reason}"
                    + (f" ({detail})" if detail else "")
                    + f"; the {self.place} stays out of the {self.arm} arm's reach",
                )
            self.feedback_message = f"base stays: {result.reason}" + (
                f" ({detail})" if detail else ""
            )
            return common.Status.SUCCESS
        self.bb.rail_position = self._rail_goal
        self.feedback_message = f"at rail {self._rail_goal:+.3f} m"
        if self.goal == "truss":
            self._relook()
        return common.Status.SUCCESS

    def _relook(self) -> None:
        """The camera moved with the base: find the target again in the new view."""
        old = self.bb.target
        obs = self.observe()
        self.bb.observation = obs
        try:
            found = self.ask("find_trusses", obs)
        except HarvestBTError as exc:
            self.feedback_message += f"; target not seen again ({exc})"
            return
        near = [(math.dist(t.position, old.position), t) for t in found.trusses]
        near = [(d, t) for d, t in near if d <= RELOOK_MATCH_M]
        if not near:
            self.feedback_message += "; target not seen again, kept"
            return
        self.bb.target = min(near, key=lambda item: item[0])[1]

    def terminate(self, new_status: common.Status) -> None:
        """Stop the base (and a carry home) when preempted."""
        if new_status != common.Status.INVALID:
            return
        if self._handle is not None:
            self.service("channel").cancel(self._handle)
            self._handle = None
        if self._carry is not None:
            carry, self._carry = self._carry, None
            arms = self.services.get("arms")
            if arms is not None and arms.owner(self.arm) == self.owner:
                arms.retract(self.arm, self.owner, f"{self.name} preempted", handle=carry)
            else:
                self.service("channel").cancel(carry)
