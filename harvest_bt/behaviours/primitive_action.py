"""A node that performs one or more primitives on one arm, without blocking.

``initialise()`` asks :meth:`PrimitiveAction.plan` for the primitives (a node may ask
perception first) and sends the first through the channel; ``update()`` polls and
returns RUNNING until the last one succeeded (SUCCESS) or one failed (FAILURE, with
the executor's reason); ``terminate(INVALID)`` cancels the running primitive.

The arm is acquired for the node's ``owner`` (its branch) before the first primitive
is sent; while another branch holds it or it is still retracting, the node waits
(RUNNING). On SUCCESS the arm is released, unless ``keep_arm`` (the branch goes on
with it: the hand keeps the leaf up, the claws keep the truss). On FAILURE or
preemption the arm retracts over the next ticks (see :mod:`harvest_bt.behaviours.arms`).
"""

from __future__ import annotations

from typing import Any

from py_trees import common

from harvest_bt.behaviours.arms import ARMS
from harvest_bt.behaviours.errors import PrimitiveRefusedError, SetupError
from harvest_bt.behaviours.node import HarvestNode
from primitives.exceptions import HarvestBTError


class NodeFailure(Exception):  # noqa: N818  (control flow inside a node, never escapes it)
    """Raised inside :meth:`PrimitiveAction.plan` to fail the node with an outcome."""

    def __init__(self, outcome: str, reason: str, message: str = "") -> None:
        super().__init__(message or reason)
        self.outcome = outcome
        self.reason = reason
        self.message = message or reason


class PrimitiveAction(HarvestNode):
    """Base of the action nodes.

    Args:
        name: Node name.
        arm: ``left`` or ``right``.
        owner: Branch that owns the arm while this node runs; default the node name.
        keep_arm: Keep the arm for the branch after SUCCESS.
    """

    SERVICES = ("clock", "channel", "arms")

    def __init__(
        self,
        name: str | None = None,
        arm: str = "right",
        owner: str | None = None,
        keep_arm: bool = False,
    ) -> None:
        super().__init__(name)
        if arm not in ARMS:
            raise SetupError(f"{self.name}: unknown arm {arm!r}; valid arms: {list(ARMS)}")
        self.arm = arm
        self.owner = owner or self.name
        self.keep_arm = keep_arm
        self._queue: list[dict[str, Any]] = []
        self._handle: Any = None
        self._failure: NodeFailure | None = None
        self._planned = False
        self._sent_any = False
        self._held_before = False
        self.last_result: Any = None

    # --------------------------------------------------------------- to override
    def plan(self) -> list[dict[str, Any]]:
        """The primitives to perform, in order; may raise :class:`NodeFailure`."""
        raise NotImplementedError

    def on_result(self, primitive: dict[str, Any], result: Any) -> None:
        """Called after each primitive succeeded (update the blackboard here)."""

    def outcome_for(self, reason: str) -> str:
        """The truss outcome when a primitive fails with ``reason``."""
        return "failed"

    def retry(self, primitive: dict[str, Any], result: Any) -> list[dict[str, Any]]:
        """Primitives to try instead after ``primitive`` failed (empty: the node fails)."""
        return []

    def accept(self, primitive: dict[str, Any], result: Any) -> bool:
        """Whether a failed ``primitive`` did enough for the plan to go on (default no)."""
        return False

    # --------------------------------------------------------------- lifecycle
    def initialise(self) -> None:
        """Acquire the arm, plan and send the first primitive (or wait for the arm)."""
        self._handle = None
        self._failure = None
        self._planned = False
        self._sent_any = False
        self._held_before = False
        self._queue = []
        self.last_result = None
        self.feedback_message = ""
        self._start()

    def _start(self) -> None:
        """Plan once the arm is ours (so a question is asked on a settled scene)."""
        arms = self.service("arms")
        self._held_before = arms.owner(self.arm) == self.owner
        if not arms.acquire(self.arm, self.owner):
            holder = arms.owner(self.arm) or arms.phase(self.arm)
            self.feedback_message = f"waiting for the {self.arm} arm ({holder})"
            return
        self._planned = True
        try:
            self._queue = list(self.plan())
        except NodeFailure as failure:
            self._failure = failure
            return
        except HarvestBTError as exc:  # perception could not answer, and the like
            self._failure = NodeFailure("failed", "perception", f"{self.name}: {exc}")
            return
        self._send_next()

    def _send_next(self) -> None:
        if not self._queue:
            return
        primitive = self._queue[0]
        try:
            self._handle = self.service("channel").send(
                primitive, node=self.name, truss=self.truss_id
            )
            self._sent_any = True
        except PrimitiveRefusedError as exc:
            self._failure = NodeFailure("failed", "refused", str(exc))
            return
        self._queue.pop(0)

    def update(self) -> common.Status:
        """Poll the running primitive; send the next when it succeeded."""
        if self._failure is not None:
            return self.fail(self._failure.outcome, self._failure.reason, self._failure.message)
        if self._handle is None:
            if not self._planned:
                self._start()
                if self._failure is not None:
                    return self.fail(
                        self._failure.outcome, self._failure.reason, self._failure.message
                    )
                if not self._planned or self._handle is not None:
                    return common.Status.RUNNING
            if not self._queue:
                return common.Status.SUCCESS
            self._send_next()
            if self._failure is not None:
                return self.fail(self._failure.outcome, self._failure.reason, self._failure.message)
            return common.Status.RUNNING
        result = self.service("channel").poll(self._handle)
        self.last_result = result
        status = str(result.status)
        if status == "running":
            self.feedback_message = f"{self.arm}: running"
            return common.Status.RUNNING
        record = self.service("channel").record_of(self._handle)
        self._handle = None
        # A success, or a failure this node takes as one (``accept``): on to the next.
        if status == "succeeded" or self.accept(record.json if record else {}, result):
            self.on_result(record.json if record else {}, result)
            if not self._queue:
                return common.Status.SUCCESS
            self._send_next()
            if self._failure is not None:
                return self.fail(self._failure.outcome, self._failure.reason, self._failure.message)
            return common.Status.RUNNING
        reason = str(result.reason)
        again = self.retry(record.json if record else {}, result)
        if again:
            self._queue = list(again) + self._queue
            self._send_next()
            if self._failure is not None:
                return self.fail(self._failure.outcome, self._failure.reason, self._failure.message)
            return common.Status.RUNNING
        action = record.json.get("action", "?") if record else "?"
        detail = getattr(result, "detail", "") or ""
        message = f"{self.arm} {action}: {reason}" + (f" ({detail})" if detail else "")
        return self.fail(self.outcome_for(reason), reason, message)

    def terminate(self, new_status: common.Status) -> None:
        """Release the arm on SUCCESS; cancel and retract on FAILURE or preemption."""
        arms = self.services.get("arms")
        if arms is None:
            return
        if new_status == common.Status.SUCCESS:
            if not self.keep_arm:
                arms.release(self.arm, self.owner)
        elif new_status == common.Status.INVALID and self.status != common.Status.RUNNING:
            # A composite resetting a node that had already finished (py_trees stops
            # children with INVALID on re-entry): nothing of ours is running.
            return
        elif not self._sent_any and not self._held_before:
            # Nothing of this branch moved the arm (refused, or perception failed):
            # hand it back as it is.
            arms.release(self.arm, self.owner)
        elif new_status in (common.Status.FAILURE, common.Status.INVALID):
            handle, self._handle = self._handle, None
            why = "preempted" if new_status == common.Status.INVALID else "failed"
            arms.retract(self.arm, self.owner, f"{self.name} {why}", handle=handle)
