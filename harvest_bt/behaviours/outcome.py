"""RecordOutcome: write what became of the target, and forget it."""

from __future__ import annotations

from typing import Any

from py_trees import common

from harvest_bt.behaviours.blackboard import TrussOutcome
from harvest_bt.behaviours.node import HarvestNode


def record_outcome(bb: Any, now: float, outcome: str, reason: str) -> TrussOutcome | None:
    """Store the current target's outcome in ``outcomes`` (it is then dealt with).

    Args:
        bb: A ``/harvest`` blackboard client.
        now: Simulated time [s].
        outcome: ``harvested``, ``dropped``, ``missed``, ``skipped`` or ``failed``.
        reason: A word or two ("" when harvested).

    Returns:
        The outcome written, or None when there was no target.
    """
    target = bb.target
    if target is None:
        return None
    first = bb.occlusion_first
    record = TrussOutcome(
        id=str(target.id),
        position=tuple(float(c) for c in target.position),
        outcome=outcome,
        reason=reason,
        leaf_attempts=int(bb.leaf_attempts),
        cycle_time_s=round(now - float(bb.target_started), 4),
        cut_point_estimated=bb.cut_point_estimated,
        occlusion_ratio=first,
        rail_position=float(bb.work_rail),
    )
    outcomes = dict(bb.outcomes)
    key = record.id
    n = 1
    while key in outcomes:  # perceiver ids can repeat across working positions
        key = f"{record.id}#{n}"
        n += 1
    outcomes[key] = record
    bb.outcomes = outcomes
    bb.target = None
    return record


class RecordOutcome(HarvestNode):
    """Write the target's outcome: ``harvested``, or the recorded ``failure``.

    Args:
        name: Node name.
        harvested: True after a successful pick; False to record ``failure`` (or
            ``failed``/``unknown`` when none was recorded).
    """

    def __init__(self, name: str | None = None, harvested: bool = False) -> None:
        super().__init__(name or ("RecordHarvest" if harvested else "RecordFailure"))
        self.harvested = harvested

    def update(self) -> common.Status:
        """Record and succeed."""
        now = self.service("clock").now()
        if self.harvested:
            outcome, reason = "harvested", ""
        else:
            failure = self.bb.failure or {"outcome": "failed", "reason": "unknown"}
            outcome, reason = failure["outcome"], failure["reason"]
        record = record_outcome(self.bb, now, outcome, reason)
        self.feedback_message = "no target" if record is None else f"{record.id}: {outcome}"
        return common.Status.SUCCESS
