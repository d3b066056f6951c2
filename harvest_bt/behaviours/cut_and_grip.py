"""CutAndGrip: Q3, then the left cutter-gripper cuts the peduncle and holds the truss."""

from __future__ import annotations

import math
from typing import Any, Literal

from py_trees import common

from harvest_bt.approach.primitive_fields import approach_fields
from harvest_bt.approach.strategy import STRATEGIES, ApproachChoice
from harvest_bt.behaviours.clear_view import VIEW_WAIT_S, moving_arms
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.perceiving import PerceivingNode
from harvest_bt.behaviours.primitive_action import NodeFailure, PrimitiveAction
from harvest_bt.behaviours.work_pose import (
    BACKHAND_CUT_Y,
    backhand_cut,
    cut_approach_across,
    peduncle_direction,
    rounded,
    truss_towards_cutter,
)
from primitives.exceptions import HarvestBTError
from primitives.executor.actions import CUT_TOLERANCE_M

#: The stereo dual-arm paper's baseline: cut point = fruit centre + this offset [m].
STEREO_CUT_OFFSET = (0.0, 0.06, 0.06)

CutSource = Literal["perceiver", "offset"]

#: Approaches tried when the cutter's reach ends short: the executor's own (+x, made
#: perpendicular to the peduncle), then from above.
RETRY_APPROACHES: tuple[tuple[float, float, float], ...] = ((1.0, 0.0, 0.0), (0.3, 0.0, -0.954))
#: A retry may move the cut target this far along the peduncle, away from the stem [m]
#: (a 60-80 mm peduncle cut at 55 % stays inside the executor's cuttable 15-85 %).
STEM_CLEARANCE_SHIFT_M = 0.012
#: Base moves shorter than this are not made before a backhand cut [m].
MIN_BASE_MOVE_M = 0.01
#: After ``cut_blocked`` on a cut point less sure than the cut gate's tolerance, the cut
#: is tried again this far above and below it (then twice as far), across the peduncle
#: in its vertical plane [m]. The gate's 8 mm either side of each try leaves no gap in
#: height between tries for a sideways error up to 6 mm (the priors' first cuts on the
#: hard seeds 0-49 that failed at ecd62d4: 5-15 mm off in height, 0-7 mm sideways for
#: most; at 12 mm steps seed 20's 6 + 6 mm fell between the tries).
BLOCKED_CUT_STEP_M = 1.25 * CUT_TOLERANCE_M
#: When a cut with the leaf held ends short beside the hand, the cutter first moves
#: this far away from the hand (in Cartesian space, never towards the plant) before
#: the cut fails and the arms retract [m]. The held leaf the cutter pushed drags the
#: hand to within millimetres of it while the reach stalls (colour moderate seeds 6
#: and 25: cutter-hand 19 -> 2 mm over 1.5 s); a release or a retraction from there
#: touched the hand (``arm-arm contact``), and so did backing out along the cut's
#: approach, which points back at the hand.
AWAY_FROM_HAND_M = 0.05


class CutAndGrip(PrimitiveAction, PerceivingNode):
    """Find the cut point and send ``cut_and_grip`` on the left arm.

    Args:
        name: Node name.
        arm: The arm with the cutter-gripper (``left``).
        owner: Branch owning the arm; :class:`Place` uses the same owner.
        source: ``perceiver`` (Q3 on a fresh frame) or ``offset`` (the truss position
            plus ``offset``, the stereo paper's baseline; no question asked).
        offset: Offset from the truss centre [m] when ``source == "offset"``.
        speed: Tool speed as a fraction of nominal, in (0, 1.25].
        approach: Approach strategy, ``normal`` (the executor's default, along the
            plant-wall normal), ``candidates`` or ``templates``
            (:func:`harvest_bt.approach.choose_approach`).
        across_peduncle: Send the peduncle axis as ``cut_axis`` (the perceiver's, or
            from the truss's geometry: cut point to the fruit centre) so the executor
            turns the blades across it with the claws on the truss side; with
            ``normal`` also an approach perpendicular to it, towards the plant and
            inwards (:func:`harvest_bt.behaviours.work_pose.cut_approach_across`), or
            outwards (backhand) when the truss end of the peduncle points to the
            cutter's side, the cut point lies far enough on that side and no leaf is
            held (:func:`harvest_bt.behaviours.work_pose.backhand_cut`; the base puts
            such a clear truss's cut point there). False: neither.
        reach_retries: Further tries when the cutter's reach ends short
            (``collision``, ``ik_stalled``, ``unreachable``): the same approach with the
            target :data:`STEM_CLEARANCE_SHIFT_M` farther from the stem along the
            peduncle, then :data:`RETRY_APPROACHES`.
        reach_retries_leaf_held: ``reach_retries`` while the hand holds the leaf up
            (None: the same). The copick tree sets 0: with the leaf held, the hand beside
            the cut point is what stops the cutter, and its "let go and cut" branch
            retries with the hand away (colour, 16 seeds per class at e5b624f: no retry
            with the leaf held ever cut; 4 harvested trusses spent 3 retries, ~25 s,
            before letting go).
        reuse_cut_point: Use the target's last cut point answer (``cut_point`` on the
            blackboard, e.g. seen with the leaf held up) instead of asking again; asks
            when there is none.
        backhand_base: With ``normal`` and ``across_peduncle``, when the truss end of the
            peduncle points to the cutter's side, no leaf is held and the base stands
            too near for a backhand cut (after a leaf loop, the base stands between the
            cut point and the leaf), first move the base (``move_base``, once both arms
            are idle) so the cut point lies :data:`~harvest_bt.behaviours.work_pose.BACKHAND_CUT_Y`
            on the cutter's side, then cut backhand. An inward cutter meets such a
            truss's fruit first (measured: ``ik_stalled``, or the peduncle pushed out of
            the 8 mm gate). A base move that fails leaves the cut inward from where the
            base is.
        view_wait_s: When Q3 finds no answer while the other arm moves (a retraction
            can pass between the camera and the truss), wait until that arm is at rest,
            at most this long [s of sim time], then ask once more; a second failure
            fails the truss (``perception``). 0: fail at once.
        blocked_retries: After ``cut_blocked``, when Q3's ``expected_error_m`` exceeds
            the cut gate's tolerance (``CUT_TOLERANCE_M``: a prior, the peduncle
            hidden), cut again at most this many times, :data:`BLOCKED_CUT_STEP_M`
            above, then below the cut point across the peduncle, then twice as far,
            as many as cover ``expected_error_m`` (4 for a 20 mm prior, 6 for a 50 mm
            one). 0: the blocked cut fails the truss.
        sure_blocked_retries: The same after ``cut_blocked`` on a sure answer (an
            ``expected_error_m`` within the gate's tolerance: a peduncle fit), at most
            this many tries (one step above, one below, ...). A fit's cut point can
            still be off by the gate (hard seeds 60 and 77 at ecd62d4: kink fits 10 mm
            below the peduncle, blocked at 9.7-9.8 mm). 0: no tries.
        home_between_blocked: Home the cutter between blocked-cut tries. False (the
            default): the next try's reach starts where the blocked one ended (back out
            to its pre-cut pose, then in), ~3 s a try instead of ~6.5 s with the home.
        away_from_hand_m: When the cut ends with the leaf held and no try left, after a
            reach that ended short (``collision``, ``ik_stalled``, ``unreachable``) or
            ``cut_blocked`` with the truss end of the peduncle towards the cutter (the
            failures :class:`~harvest_bt.behaviours.cut_through.LetGoIfBlocked` lets
            go after), first ``move`` the cutter this far away from the hand
            (:data:`AWAY_FROM_HAND_M`; along hand -> cutter, its part towards the plant
            dropped), then fail with the cut's reason. 0: fail at once.
        transit: The cut's ``transit`` (``planned``: a joint-space move to a planned
            pre-cut configuration; ``straight``; None: the executor's default, straight).
    """

    #: Reach failures after which another approach is tried.
    RETRY_REASONS = ("collision", "ik_stalled", "unreachable")

    SERVICES = ("clock", "channel", "arms", "perceiver", "observe", "decisions")

    def __init__(
        self,
        name: str | None = None,
        arm: str = "left",
        owner: str = "cut",
        source: CutSource = "perceiver",
        offset: tuple[float, float, float] = STEREO_CUT_OFFSET,
        speed: float = 1.0,
        approach: str = "normal",
        across_peduncle: bool = True,
        reach_retries: int = 3,
        reuse_cut_point: bool = False,
        backhand_base: bool = True,
        reach_retries_leaf_held: int | None = None,
        view_wait_s: float = VIEW_WAIT_S,
        blocked_retries: int = 6,
        sure_blocked_retries: int = 2,
        home_between_blocked: bool = False,
        away_from_hand_m: float = AWAY_FROM_HAND_M,
        transit: str | None = None,
    ) -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=True)
        if transit not in (None, "planned", "straight"):
            raise SetupError(
                f"{self.name}: transit {transit!r}; valid: None, 'planned', 'straight'"
            )
        self.transit = transit
        if not away_from_hand_m >= 0.0:
            raise SetupError(
                f"{self.name}: away_from_hand_m must be >= 0 [m], got {away_from_hand_m!r}"
            )
        self.away_from_hand_m = float(away_from_hand_m)
        self._away_failure: tuple[str, str, str] | None = None
        for label, count in (
            ("blocked_retries", blocked_retries),
            ("sure_blocked_retries", sure_blocked_retries),
        ):
            if not (isinstance(count, int) and count >= 0):
                raise SetupError(f"{self.name}: {label} must be an integer >= 0, got {count!r}")
        self.sure_blocked_retries = sure_blocked_retries
        self.blocked_retries = blocked_retries
        self.home_between_blocked = bool(home_between_blocked)
        self._blocked: list[dict[str, Any]] = []
        self.reach_retries_leaf_held = (
            None if reach_retries_leaf_held is None else int(reach_retries_leaf_held)
        )
        if not view_wait_s >= 0.0:
            raise SetupError(f"{self.name}: view_wait_s must be >= 0 [s], got {view_wait_s!r}")
        self.view_wait_s = float(view_wait_s)
        self._view_since: float | None = None
        self._view_waiting = False
        self.backhand_base = bool(backhand_base)
        self._inward: dict[str, Any] | None = None
        self._inward_alternatives: list[dict[str, Any]] = []
        self._towards_cutter = False
        self.reuse_cut_point = bool(reuse_cut_point)
        self.reach_retries = int(reach_retries)
        self._alternatives: list[dict[str, Any]] = []
        self.across_peduncle = bool(across_peduncle)
        if approach not in STRATEGIES:
            raise SetupError(f"{self.name}: approach {approach!r}; valid: {list(STRATEGIES)}")
        self.approach = approach
        self.last_approach: ApproachChoice | None = None
        if source not in ("perceiver", "offset"):
            raise SetupError(f"{self.name}: source {source!r}; valid: ['perceiver', 'offset']")
        self.source = source
        self.offset = tuple(float(c) for c in offset)
        self.speed = float(speed)

    def plan(self) -> list[dict[str, Any]]:
        """The cut point, then one ``cut_and_grip`` there."""
        target = self.bb.target
        if target is None:
            raise NodeFailure("failed", "no target")
        primitive: dict[str, Any] = {"arm": self.arm, "action": "cut_and_grip", "speed": self.speed}
        if self.transit is not None:
            primitive["transit"] = self.transit
        obs = None
        answer: Any = None
        if self.source == "offset":
            point = [float(p) + o for p, o in zip(target.position, self.offset, strict=True)]
            self.bb.cut_point = None
        elif self.reuse_cut_point and self.bb.cut_point is not None:
            answer = self.bb.cut_point
            point = [float(c) for c in answer.point]
        else:
            if self._wait_for_view(None):
                return []
            obs = self.observe()
            try:
                answer = self.ask("cut_point", obs, target)
            except HarvestBTError as exc:
                if self._wait_for_view(exc):
                    return []
                raise NodeFailure("failed", "perception", f"{self.name}: {exc}") from exc
            self.bb.cut_point = answer
            point = [float(c) for c in answer.point]
        primitive["target"] = [round(c, 5) for c in point]
        self.bb.cut_point_estimated = tuple(primitive["target"])
        self._alternatives = []
        self._inward = None
        axis = self._axis(answer, point, target)
        self._blocked = []
        self._towards_cutter = truss_towards_cutter(axis)
        if self.across_peduncle and axis is not None:
            primitive["cut_axis"] = rounded(axis)
        if self.approach == "normal" and self.across_peduncle and axis is not None:
            backhand = backhand_cut(
                axis, point[1] - float(self.bb.rail_position), bool(self.bb.holding_leaf)
            )
            primitive["approach"] = rounded(cut_approach_across(axis, backhand=backhand))
            alternatives = [dict(primitive, approach=list(alt)) for alt in RETRY_APPROACHES]
            out = self._away_from_stem(point, axis, target)
            if out is not None:
                # The cutter's body meets the stem first when the cut point is close to
                # it: the same approach farther out along the peduncle, still within the
                # span the blades may cut.
                alternatives.insert(0, dict(primitive, target=out))
            retries = self.reach_retries
            if self.bb.holding_leaf and self.reach_retries_leaf_held is not None:
                retries = self.reach_retries_leaf_held
            self._alternatives = alternatives[: max(retries, 0)]
            base = self._backhand_base_move(axis, point)
            if base is not None:
                self._inward = dict(primitive)
                self._inward_alternatives = list(self._alternatives)
                approach = rounded(cut_approach_across(axis, backhand=True))
                primitive["approach"] = approach
                self._alternatives = [
                    dict(alt, approach=approach)
                    if alt["approach"] == self._inward["approach"]
                    else alt
                    for alt in self._alternatives
                ]
                self._blocked = self._blocked_tries(primitive, answer, axis)
                return [base, primitive]
            self._blocked = self._blocked_tries(primitive, answer, axis)
        if self.approach != "normal":
            try:
                fields, self.last_approach = approach_fields(
                    self.approach,
                    obs if obs is not None else self.observe(),
                    primitive["target"],
                    self.arm,
                    self.service("channel").executor,
                    getattr(target, "box", None),
                )
            except HarvestBTError as exc:
                raise NodeFailure("failed", "approach", f"{self.name}: {exc}") from exc
            primitive.update(fields)
        return [primitive]

    def initialise(self) -> None:
        """Start afresh: no wait for a clear view under way."""
        self._view_since = None
        self._view_waiting = False
        self._away_failure = None
        super().initialise()

    def update(self) -> common.Status:
        """As :meth:`PrimitiveAction.update`; after a move away from the hand, the cut's failure."""
        status = super().update()
        if self._away_failure is not None and status != common.Status.RUNNING:
            outcome, reason, message = self._away_failure
            self._away_failure = None
            return self.fail(outcome, reason, message)
        return status

    def _away_from_hand(self, primitive: dict[str, Any], result: Any) -> list[dict[str, Any]]:
        """A ``move`` of the cutter away from the hand holding the leaf, or nothing.

        The cutter's and the hand's positions are their commanded tool positions when
        the executor tells them, else the cut's target and the hand's last target.
        """
        if self.away_from_hand_m <= 0.0 or not self.bb.holding_leaf:
            return []
        reason = str(result.reason)
        if not (reason in self.RETRY_REASONS or (reason == "cut_blocked" and self._towards_cutter)):
            return []
        channel = self.service("channel")
        pose = getattr(channel.executor, "commanded_tool_pose", None)
        other = "right" if self.arm == "left" else "left"
        cutter = hand = None
        if callable(pose):
            cutter = [float(c) for c in pose(self.arm)[0]]
            hand = [float(c) for c in pose(other)[0]]
        else:
            targets = [
                r.json["target"]
                for r in channel.sent
                if r.arm == other
                and isinstance(r.json.get("target"), list)
                and r.json.get("frame", "world") == "world"
            ]
            if targets and isinstance(primitive.get("target"), list):
                cutter = [float(c) for c in primitive["target"]]
                hand = [float(c) for c in targets[-1]]
        if cutter is None or hand is None:
            return []
        away = [c - h for c, h in zip(cutter, hand, strict=True)]
        away[0] = min(away[0], 0.0)  # never towards the plant
        norm = math.sqrt(sum(c * c for c in away))
        if norm < 1e-6:
            return []
        step = self.away_from_hand_m / norm
        target = [round(c + step * a, 5) for c, a in zip(cutter, away, strict=True)]
        detail = getattr(result, "detail", "") or ""
        message = f"{self.arm} {primitive.get('action', '?')}: {reason}" + (
            f" ({detail})" if detail else ""
        )
        self._away_failure = (self.outcome_for(reason), reason, message)
        self.feedback_message = f"cut {reason} beside the hand: moving away"
        return [{"arm": self.arm, "action": "move", "target": target, "speed": self.speed}]

    def _start(self) -> None:
        """Plan; while :meth:`plan` waits for a clear view, plan again on a later tick."""
        held_before = self._held_before if self._view_since is not None else None
        super()._start()
        if held_before is not None:
            self._held_before = held_before  # the arm was not ours before the wait
        if self._view_waiting:
            self._view_waiting = False
            self._planned = False

    def _wait_for_view(self, error: HarvestBTError | None) -> bool:
        """Whether to wait (and not ask now) for the other arm to come to rest.

        Args:
            error: Q3's error just now, or None before asking (a wait under way).

        Returns:
            True to return RUNNING and plan again on a later tick. The first failed Q3
            while another arm moves starts the wait; the question is asked once more
            when no other arm moves or :attr:`view_wait_s` has passed.
        """
        if error is not None and (self._view_since is not None or self.view_wait_s <= 0.0):
            return False  # asked once more (or no waiting): a failure stands
        if error is None and self._view_since is None:
            return False  # nothing to wait for: ask
        moving = moving_arms(self.service("arms"), self.service("channel"), self.arm)
        now = float(self.service("clock").now())
        if error is not None:
            if not moving:
                return False
            self._view_since = now
        elif not moving or now - self._view_since >= self.view_wait_s:
            return False  # at rest (or waited long enough): ask once more
        self._view_waiting = True
        self.feedback_message = (
            f"cut point not seen while the {'/'.join(moving)} arm moves; waiting "
            f"{now - self._view_since:.1f}/{self.view_wait_s:.0f} s to ask again"
        )
        return True

    def _backhand_base_move(self, axis: list[float], point: list[float]) -> dict[str, Any] | None:
        """The ``move_base`` that makes room for a backhand cut, or None when none is needed."""
        if not self.backhand_base or self.bb.holding_leaf or not truss_towards_cutter(axis):
            return None
        rail_now = float(self.bb.rail_position)
        if backhand_cut(axis, point[1] - rail_now):
            return None  # already placed for it (a clear truss)
        lo, hi = self._profile().rail_range
        rail = min(max(point[1] - BACKHAND_CUT_Y, lo), hi)
        if abs(rail - rail_now) < MIN_BASE_MOVE_M or not backhand_cut(axis, point[1] - rail):
            return None
        speed = min(self.speed, 1.0)
        return {"arm": self.arm, "action": "move_base", "rail": round(rail, 6), "speed": speed}

    def _send_next(self) -> None:
        """Send the next primitive; a ``move_base`` waits until both arms are idle."""
        if not self._queue or self._queue[0].get("action") != "move_base":
            super()._send_next()
            return
        arms = self.service("arms")
        channel = self.service("channel")
        other = [a for a in ("left", "right") if a != self.arm]
        if not all(arms.is_free(a) for a in other) or list(channel.running()):
            self.feedback_message = "waiting for both arms to be idle before the base moves"
            return
        primitive = self._queue[0]
        try:
            self._handle = channel.move_base(
                primitive["rail"], node=self.name, speed=primitive["speed"], truss=self.truss_id
            )
            self._sent_any = True
        except HarvestBTError as exc:
            # Refused (e.g. the rail's range): cut inward from where the base is.
            self.feedback_message = f"base stays ({exc}); cutting inward"
            self._queue = [self._inward] if self._inward is not None else self._queue[1:]
            self._alternatives = self._inward_alternatives
            self._inward = None
            super()._send_next()
            return
        self._queue.pop(0)

    def on_result(self, primitive: dict[str, Any], result: Any) -> None:
        """Keep the blackboard's rail position after a base move of this node."""
        if primitive.get("action") == "move_base":
            self.bb.rail_position = float(primitive["rail"])

    def _blocked_tries(
        self, primitive: dict[str, Any], answer: Any, axis: list[float]
    ) -> list[dict[str, Any]]:
        """The cuts to try after ``cut_blocked``: above, then below the cut point, farther.

        As many as cover Q3's ``expected_error_m``, at most ``blocked_retries``; at most
        ``sure_blocked_retries`` when it is within the cut gate's tolerance (a fit, off
        by a little more than the gate when it is); none when it is unknown.
        """
        evidence = getattr(answer, "evidence", None) or {}
        err = evidence.get("expected_error_m")
        if err is None:
            return []
        sure = float(err) <= CUT_TOLERANCE_M
        budget = self.sure_blocked_retries if sure else self.blocked_retries
        if budget <= 0:
            return []
        a = [float(c) for c in axis]
        n = math.sqrt(sum(c * c for c in a))
        if n < 1e-9:
            return []
        a = [c / n for c in a]
        # Up, made perpendicular to the peduncle (in its vertical plane).
        up = [-a[2] * a[0], -a[2] * a[1], 1.0 - a[2] * a[2]]
        m = math.sqrt(sum(c * c for c in up))
        if m < 1e-6:
            return []  # a vertical peduncle: no up across it
        up = [c / m for c in up]
        # Steps either side until the band the tries cover (each the gate's tolerance
        # either side) reaches the expected error, at most blocked_retries in all.
        per_side = max(1, math.ceil((float(err) - CUT_TOLERANCE_M) / BLOCKED_CUT_STEP_M - 1e-9))
        tries = []
        for k in range(min(budget, 2 * per_side)):
            sign = 1.0 if k % 2 == 0 else -1.0
            step = BLOCKED_CUT_STEP_M * (1 + k // 2) * sign
            target = [round(c + step * u, 5) for c, u in zip(primitive["target"], up, strict=True)]
            tries.append(dict(primitive, target=target))
        return tries

    @staticmethod
    def _away_from_stem(point: list[float], axis: list[float], target: Any) -> list[float] | None:
        """The cut point moved along ``axis`` towards the truss's fruit, or None."""
        pos = getattr(target, "position", None)
        if pos is None:
            return None
        a = [float(c) for c in axis]
        towards = sum(ai * (float(p) - c) for ai, p, c in zip(a, pos, point, strict=True))
        sign = 1.0 if towards >= 0.0 else -1.0
        return [
            round(c + sign * STEM_CLEARANCE_SHIFT_M * ai, 5) for c, ai in zip(point, a, strict=True)
        ]

    @staticmethod
    def _axis(answer: Any, point: list[float], target: Any) -> list[float] | None:
        """The perceived peduncle axis, else cut point -> fruit centre (horizontal part)."""
        return peduncle_direction(
            getattr(answer, "axis", None), point, getattr(target, "position", None)
        )

    def retry(self, primitive: dict[str, Any], result: Any) -> list[dict[str, Any]]:
        """After a reach that ended short, home the cutter and try the next approach.

        A failed base move for a backhand cut: the inward cut from where the base is.
        A cut with the leaf held and no try left: the move away from the hand first.
        """
        if self._away_failure is not None:
            return []  # the move away from the hand ended: the cut's failure stands
        if primitive.get("action") == "move_base":
            rail_now = getattr(self.service("channel").executor, "rail_position", None)
            if callable(rail_now):
                self.bb.rail_position = float(rail_now())
            inward, self._inward = self._inward, None
            if inward is None:
                return []
            self._queue = []
            self._alternatives = self._inward_alternatives
            self.feedback_message = f"base move {result.reason}; cutting inward"
            return [inward]
        if str(result.reason) == "cut_blocked" and self._blocked:
            # A prior's cut point (the peduncle hidden) off by more than the gate: try
            # the cut a step above, then below it.
            nxt = self._blocked.pop(0)
            self.feedback_message = f"cut blocked on an unsure cut point; trying {nxt['target']}"
            if not self.home_between_blocked:
                return [nxt]
            return [{"arm": self.arm, "action": "home", "speed": self.speed}, nxt]
        if self.backhand_base and self._towards_cutter and self.bb.holding_leaf:
            # Inward cuts with the leaf held on such a truss: after a first failure the
            # other approaches failed every time measured (16 seeds x 2 classes x 2
            # perceivers: 0 of 24 retries, ~7 s each); the hand lets go instead and the
            # cut comes backhand (LetGoIfBlocked, then CutAndGrip with backhand_base).
            return self._away_from_hand(primitive, result)
        if str(result.reason) not in self.RETRY_REASONS or not self._alternatives:
            return self._away_from_hand(primitive, result)
        nxt = self._alternatives.pop(0)
        self.feedback_message = f"cut reach {result.reason}; trying approach {nxt['approach']}"
        return [{"arm": self.arm, "action": "home", "speed": self.speed}, nxt]

    def outcome_for(self, reason: str) -> str:
        """``dropped`` and ``missed`` are outcomes of their own; the rest ``failed``."""
        return reason if reason in ("dropped", "missed") else "failed"
