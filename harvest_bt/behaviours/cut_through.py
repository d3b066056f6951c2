"""CutThrough: when the leaf loop gives up, cut through the leaves instead of skipping.

The executor's cut is gated physically: a leaf geom between the blades as they close
blocks it (``cut_blocked``), while a leaf the cutter pushes aside on its way in does not.
A truss whose occluding leaf the hand could not move may therefore still be cut, which
the single-arm baseline shows on occluded classes (issue #6, 16 seeds: it harvested
10 / 16 moderate and 5 / 16 hard trusses that the leaf loop skipped or failed).

Placed after :class:`~harvest_bt.behaviours.leaf_loop.LeafLoop` in a selector: it runs
only when the loop FAILED, keeps the loop's reason in ``uncover_gave_up`` (for the
recording and the report), clears ``failure`` and lets the cut go ahead. The cut's own
result then decides the truss: ``cut_blocked`` when a leaf was between the blades.
"""

from __future__ import annotations

from py_trees import common

from harvest_bt.behaviours.cut_and_grip import CutAndGrip
from harvest_bt.behaviours.node import HarvestNode
from harvest_bt.behaviours.work_pose import peduncle_direction, truss_towards_cutter


class CutThrough(HarvestNode):
    """SUCCESS after noting why the leaf loop gave up; the cut goes ahead.

    Args:
        name: Node name.
    """

    def update(self) -> common.Status:
        """Keep the loop's reason, clear the failure, succeed."""
        failure = self.bb.failure or {}
        reason = str(failure.get("reason") or "still occluded")
        self.bb.uncover_gave_up = reason
        self.bb.failure = None
        self.feedback_message = f"leaf loop gave up ({reason}): cutting through"
        return common.Status.SUCCESS


class LetGoIfBlocked(HarvestNode):
    """SUCCESS when the cut failed short of its target while the hand held a leaf.

    The hand holding the leaf up stands near the cut point, often in the cutter's path:
    a cut reach that ended ``collision``, ``ik_stalled`` or ``unreachable`` with the
    leaf held is worth one more try with the hand out of the way (the cut point was
    seen with the leaf up; the cutter may push the fallen leaf aside). So is a cut that
    ended ``cut_blocked`` with the leaf held when the truss end of the peduncle points to
    the cutter's side (the inward cutter pushed its fruit; with the hand away the next
    cut comes backhand, :class:`CutAndGrip`'s ``backhand_base``). FAILURE in every other
    case, leaving the cut's ``failure`` as it was.

    Args:
        name: Node name.
        reasons: Cut failures after which the hand lets go (default: the ones
            :class:`CutAndGrip` retries with another approach).
        backhand_blocked: Also let go after ``cut_blocked`` when the truss hangs towards
            the cutter.
    """

    def __init__(
        self,
        name: str | None = None,
        reasons: tuple[str, ...] = CutAndGrip.RETRY_REASONS,
        backhand_blocked: bool = True,
    ) -> None:
        super().__init__(name)
        self.reasons = tuple(reasons)
        self.backhand_blocked = bool(backhand_blocked)

    def _towards_cutter(self) -> bool:
        """Whether the target's peduncle (last cut point answer) points to the cutter's side."""
        answer = self.bb.cut_point
        if answer is None:
            return False
        target = self.bb.target
        axis = peduncle_direction(
            getattr(answer, "axis", None), answer.point, getattr(target, "position", None)
        )
        return truss_towards_cutter(axis)

    def update(self) -> common.Status:
        """SUCCESS if a held leaf may have blocked the cutter."""
        failure = self.bb.failure or {}
        reason = str(failure.get("reason") or "")
        retry = reason in self.reasons or (
            self.backhand_blocked and reason == "cut_blocked" and self._towards_cutter()
        )
        if not self.bb.holding_leaf or not retry:
            held = "leaf held" if self.bb.holding_leaf else "no leaf held"
            self.feedback_message = f"no retry: {reason or 'no failure'}, {held}"
            return common.Status.FAILURE
        self.feedback_message = f"cut ended {reason} with the leaf held: letting go"
        return common.Status.SUCCESS


class WaitForRetraction(HarvestNode):
    """RUNNING while ``arm`` is stopping or retracting; then SUCCESS.

    In "let go and cut" the hand and the cutter stand crossed beside the cut point (the
    hand came in from the -y side, the cutter from +y), so their retractions home pass
    each other: run together they touched (colour moderate seed 36 after the cutter
    moved away from the hand; seed 6 when the hand let go beside the cutter as it
    started back). The hand keeps the leaf up, still, until the cutter is home.

    Args:
        name: Node name.
        arm: The arm whose retraction is waited for (the cutter, ``left``).
    """

    SERVICES = ("clock", "arms")

    def __init__(self, name: str | None = None, arm: str = "left") -> None:
        super().__init__(name)
        self.arm = arm

    def update(self) -> common.Status:
        """RUNNING while the arm retracts."""
        phase = self.service("arms").phase(self.arm)
        if phase in ("stopping", "retracting"):
            self.feedback_message = f"waiting for the {self.arm} arm ({phase})"
            return common.Status.RUNNING
        self.feedback_message = f"{self.arm} arm {phase}"
        return common.Status.SUCCESS
