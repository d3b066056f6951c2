"""LeafLoop: while the cut point is hidden and attempts remain, run a leaf attempt.

A decorator around one *attempt* (in CoPickVLM: grasp-leaf, then re-evaluate). Unlike
py_trees' decorators it checks its condition *before* ticking the child, so a clear
truss never starts an attempt:

- ``occluded`` false on the blackboard: SUCCESS;
- ``failed_attempts`` reached ``max_failed`` (three in the VR paper's protocol):
  FAILURE, outcome ``skipped``, reason ``N failed leaf attempts``;
- ``leaf_attempts`` reached ``max_attempts``: FAILURE, ``skipped``, ``still occluded``;
- the last attempt found the held leaf at its limit (``leaf at its limit``, from
  :class:`~harvest_bt.behaviours.grasp_leaf.GraspLeaf`): FAILURE with that reason, the
  hand still holding it up (the cut goes ahead through what is left);
- otherwise tick the attempt; when it ends, count it (a FAILURE is a failed attempt,
  unless the held-up hand hid the truss from the question, reason ``hand in view``; a
  SUCCESS resets the consecutive count) and loop on the next tick.
"""

from __future__ import annotations

import typing

import py_trees
from py_trees import common

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.clear_view import hand_blocked_view
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.grasp_leaf import LEAF_AT_LIMIT


class LeafLoop(py_trees.decorators.Decorator):
    """Repeat a leaf attempt while occluded, bounded by attempts and failures.

    Args:
        name: Node name.
        child: One leaf attempt (a subtree).
        max_attempts: Most attempts per truss, >= 1.
        max_failed: Consecutive failed attempts after which the truss is skipped, >= 1.
    """

    def __init__(
        self,
        name: str,
        child: py_trees.behaviour.Behaviour,
        max_attempts: int = 4,
        max_failed: int = 3,
    ) -> None:
        super().__init__(name=name, child=child)
        for label, value in (("max_attempts", max_attempts), ("max_failed", max_failed)):
            if not (isinstance(value, int) and value >= 1):
                raise SetupError(f"{name}: {label} must be an integer >= 1, got {value!r}")
        self.max_attempts = max_attempts
        self.max_failed = max_failed
        self.bb = blackboard.client(self)

    def _verdict(self) -> common.Status | None:
        if not self.bb.occluded:
            self.feedback_message = "cut point visible"
            return common.Status.SUCCESS
        last = self.bb.failure or {}
        if self.bb.holding_leaf and last.get("reason") == LEAF_AT_LIMIT:
            reason = LEAF_AT_LIMIT  # the hand keeps it up for the cutter
        elif self.bb.failed_attempts >= self.max_failed:
            reason = f"{self.bb.failed_attempts} failed leaf attempts"
        elif self.bb.leaf_attempts >= self.max_attempts:
            reason = "still occluded"
        else:
            return None
        detail = f" (last: {last.get('reason')})" if last.get("reason") else ""
        self.feedback_message = reason + detail
        self.bb.failure = {"node": self.name, "outcome": "skipped", "reason": reason}
        return common.Status.FAILURE

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        """Check the bounds first; tick the attempt only when another one is due."""
        if self.status != common.Status.RUNNING:
            self.initialise()
        if self.decorated.status != common.Status.RUNNING:
            verdict = self._verdict()
            if verdict is not None:
                self.stop(verdict)
                yield self
                return
        yield from self.decorated.tick()
        status = self.decorated.status
        if status == common.Status.SUCCESS:
            self.bb.leaf_attempts += 1
            self.bb.failed_attempts = 0
        elif status == common.Status.FAILURE:
            self.bb.leaf_attempts += 1
            if not hand_blocked_view(self.bb):  # the hand hid the truss: no verdict on it
                self.bb.failed_attempts += 1
        new_status = common.Status.RUNNING
        if status != common.Status.RUNNING:
            verdict = self._verdict()
            if verdict is not None:
                new_status = verdict
        if new_status != common.Status.RUNNING:
            self.stop(new_status)
        self.status = new_status
        yield self

    def update(self) -> common.Status:
        """Unused: :meth:`tick` decides (kept for py_trees' interface)."""
        return self.status
