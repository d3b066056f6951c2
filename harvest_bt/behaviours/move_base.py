"""MoveBase: step the base along the row to the next working position.

As the stereo dual-arm robot does: harvest every truss within reach, then ride the
rail to the next working position. The positions come from ``working_positions`` on
the blackboard (rail y in [m], in order). The base moves through its own actuator, by
a ``move_base`` primitive sent on the channel
(:meth:`~harvest_bt.behaviours.channel.PrimitiveChannel.move_base`) and polled like any
other. At the last position the node sets ``row_done`` and
succeeds without moving.
"""

from __future__ import annotations

from typing import Any

from py_trees import common

from harvest_bt.behaviours.node import HarvestNode
from primitives.exceptions import HarvestBTError


class MoveBase(HarvestNode):
    """Ride to the next working position, or mark the row done.

    Args:
        name: Node name.
        speed: Base speed as a fraction of nominal, in (0, 1].
    """

    SERVICES = ("clock", "channel")

    def __init__(self, name: str | None = None, speed: float = 1.0) -> None:
        super().__init__(name)
        self.speed = float(speed)
        self._handle: Any = None
        self._goal = 0.0

    def initialise(self) -> None:
        """Pick the next position and start the base towards it."""
        self._handle = None
        self.feedback_message = ""
        positions = [float(p) for p in self.bb.working_positions]
        rail = float(self.bb.work_rail)
        ahead = [p for p in positions if p > rail + 1e-6]
        if not ahead:
            self.bb.row_done = True
            self.feedback_message = f"row done at rail {rail:+.2f} m"
            return
        self._goal = ahead[0]
        try:
            self._handle = self.service("channel").move_base(
                self._goal, node=self.name, speed=self.speed
            )
        except HarvestBTError as exc:
            self.feedback_message = str(exc)
            self._handle = "failed"

    def update(self) -> common.Status:
        """Poll the base; SUCCESS when it arrived (or the row is done)."""
        if self.bb.row_done:
            return common.Status.SUCCESS
        if self._handle == "failed":
            self.bb.row_done = True  # the row cannot go on without the base
            return common.Status.FAILURE
        result = self.service("channel").poll(self._handle)
        status = str(result.status)
        if status == "running":
            return common.Status.RUNNING
        self._handle = None
        if status != "succeeded":
            self.feedback_message = f"base: {result.reason}"
            self.bb.row_done = True
            return common.Status.FAILURE
        self.bb.rail_position = self._goal
        self.bb.work_rail = self._goal
        self.feedback_message = f"at rail {self._goal:+.2f} m"
        return common.Status.SUCCESS

    def terminate(self, new_status: common.Status) -> None:
        """Stop the base when preempted."""
        if new_status == common.Status.INVALID and self._handle not in (None, "failed"):
            self.service("channel").cancel(self._handle)
            self._handle = None
