"""Arm ownership: each arm is held by one branch at a time.

A branch (for example "the leaf branch of truss plant0/truss1") *acquires* an arm
before its first primitive and keeps it across nodes: the right arm keeps the leaf up
while the left arm cuts. When the branch succeeds it releases the arm at once. When it
is preempted or fails, the release is a *retraction*: its running primitive is
cancelled (the executor decelerates and holds, never jumps), then the arm opens its
tool if it held something and goes home through ordinary primitives sent on the
channel, over several ticks. Only then is the arm free for another branch.

:meth:`ArmRegistry.service` advances retractions without blocking; the runtime calls
it once per tick and every :meth:`ArmRegistry.acquire` calls it too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from harvest_bt.behaviours.channel import PrimitiveChannel
from harvest_bt.behaviours.errors import PrimitiveRefusedError, SetupError

ArmName = Literal["left", "right"]
ARMS: tuple[ArmName, ...] = ("left", "right")

#: Builds the retraction primitives of an arm: (arm, holds_something) -> primitives.
RetractPlan = Callable[[str, bool], list[dict[str, Any]]]

#: Speed of a retraction [fraction of nominal]: the nominal home move (a joint-space
#: minimum-jerk path peaking at half the joints' speed limit). Measured at 0.6 vs 1.0,
#: colour, 16 seeds per class: retractions were 17-37 s of a failed hard episode; mean
#: simulated episode 41.6 -> 35.1 s (moderate), harvests 15/6/3 -> 15/7/3, no joint
#: faster than 0.98x its limit over the demo and oracle moderate seeds 0-3. At 1.25
#: (colour, 16 seeds per class at 4a0ee66): 1.0-1.2 s less per harvested truss, but
#: moderate seed 1 was lost (ik_stalled): kept at 1.0.
RETRACT_SPEED = 1.0


def default_retract_plan(arm: str, holding: bool) -> list[dict[str, Any]]:
    """Open the tool if it holds something, then go home (:data:`RETRACT_SPEED`)."""
    plan: list[dict[str, Any]] = []
    if holding:
        plan.append({"arm": arm, "action": "release", "id": f"retract-{arm}-release"})
    plan.append({"arm": arm, "action": "home", "speed": RETRACT_SPEED, "id": f"retract-{arm}"})
    return plan


@dataclass
class ArmState:
    """Ownership and retraction state of one arm.

    Attributes:
        owner: Branch holding the arm, or None when free or retracting.
        phase: ``free``, ``held``, ``stopping`` (waiting for a cancelled primitive to
            end) or ``retracting`` (retraction primitives running).
        waiting_on: Handle being waited on while stopping or retracting.
        queue: Retraction primitives not yet sent.
        last_reason: Why the last retraction started (for messages).
        label: Node name the retraction's primitives are sent under.
        background: The retraction is a branch's own way home (:meth:`ArmRegistry.send_home`),
            not a failure's.
    """

    owner: str | None = None
    phase: str = "free"
    waiting_on: Any = None
    queue: list[dict[str, Any]] = field(default_factory=list)
    last_reason: str = ""
    label: str = ""
    background: bool = False


class ArmRegistry:
    """Who holds which arm, and the retractions under way.

    Args:
        channel: The channel retraction primitives are sent on.
        retract_plan: Builds an arm's retraction primitives; default
            :func:`default_retract_plan`.
    """

    def __init__(self, channel: PrimitiveChannel, retract_plan: RetractPlan | None = None) -> None:
        if not isinstance(channel, PrimitiveChannel):
            raise SetupError(f"ArmRegistry needs a PrimitiveChannel, got {type(channel).__name__}")
        self.channel = channel
        self.retract_plan = retract_plan or default_retract_plan
        self.arms: dict[str, ArmState] = {arm: ArmState() for arm in ARMS}
        self.retractions: list[tuple[str, str]] = []  # (arm, reason), for tests and the log

    def _state(self, arm: str) -> ArmState:
        if arm not in self.arms:
            raise SetupError(f"unknown arm {arm!r}; valid arms: {list(ARMS)}")
        return self.arms[arm]

    def owner(self, arm: str) -> str | None:
        """The branch that holds ``arm``, or None."""
        return self._state(arm).owner

    def phase(self, arm: str) -> str:
        """``free``, ``held``, ``stopping`` or ``retracting``."""
        return self._state(arm).phase

    def is_free(self, arm: str) -> bool:
        """True when nobody holds the arm and no retraction is under way."""
        return self._state(arm).phase == "free"

    def acquire(self, arm: str, owner: str) -> bool:
        """Take ``arm`` for ``owner``; False while another branch holds it or it retracts."""
        self.service()
        state = self._state(arm)
        if state.phase == "held" and state.owner == owner:
            return True
        if state.phase != "free":
            return False
        state.owner = owner
        state.phase = "held"
        return True

    def release(self, arm: str, owner: str) -> None:
        """Give the arm back at once (the branch succeeded and left it where it is)."""
        state = self._state(arm)
        if state.owner == owner and state.phase == "held":
            state.owner = None
            state.phase = "free"

    def retract(self, arm: str, owner: str | None, reason: str, handle: Any = None) -> None:
        """Cancel the branch's primitive and retract the arm over the next ticks.

        Args:
            arm: ``left`` or ``right``.
            owner: The branch giving the arm up; None retracts whoever holds it
                (the safety guard).
            reason: Why (for the log).
            handle: The branch's running primitive, cancelled here, or None.
        """
        state = self._state(arm)
        if owner is not None and not (state.phase == "held" and state.owner == owner):
            # Not (or no longer) this branch's arm: stop its own primitive, nothing more.
            if handle is not None:
                self.channel.cancel(handle)
            return
        if state.phase in ("stopping", "retracting"):
            if state.background and owner is None:
                # The guard stopped everything, a way home included: home again once
                # the stopped primitive has ended.
                state.background = False
                state.label = f"Retract[{arm}]"
                state.queue = list(self.retract_plan(arm, self._holding(arm)))
                state.last_reason = reason
                self.retractions.append((arm, reason))
            return
        if handle is not None:
            self.channel.cancel(handle)
        holding = self._holding(arm)
        state.owner = None
        state.phase = "stopping"
        state.waiting_on = handle
        state.queue = list(self.retract_plan(arm, holding))
        state.last_reason = reason
        state.label = f"Retract[{arm}]"
        state.background = False
        self.retractions.append((arm, reason))
        self.service()

    def send_home(self, arm: str, owner: str, label: str) -> bool:
        """Send the held, idle arm home and give it up: free once it is there.

        The branch goes on at once (the arm is not its any more); a node that needs the
        arm waits, as for a retraction, until it is home. Not a retraction: nothing
        failed, nothing is cancelled, :attr:`retractions` is unchanged.

        Args:
            arm: ``left`` or ``right``.
            owner: The branch holding the arm.
            label: Node name the ``home`` is sent under (the report's ``node``).

        Returns:
            False (nothing sent) unless ``owner`` holds the arm and nothing runs on it.
        """
        state = self._state(arm)
        if not (state.phase == "held" and state.owner == owner):
            return False
        if self._arm_busy_in_executor(arm) is not None:
            return False
        state.owner = None
        state.phase = "stopping"
        state.waiting_on = None
        state.queue = list(self.retract_plan(arm, self._holding(arm)))
        state.last_reason = f"{label}: on its way home"
        state.label = label
        state.background = True
        self.service()
        return True

    def retract_all(self, reason: str) -> None:
        """Cancel everything running and retract both arms (the safety guard's stop)."""
        running = {
            rec.arm: rec.handle
            for rec in self.channel.running()
            if rec.json.get("action") != "move_base"
        }
        for rec in self.channel.running():
            if rec.json.get("action") == "move_base":
                self.channel.cancel(rec.handle)  # the base stops too
        for arm in ARMS:
            self.retract(arm, None, reason, handle=running.get(arm))

    def _holding(self, arm: str) -> bool:
        for record in reversed(self.channel.sent):
            if record.json.get("action") == "move_base":
                continue  # the base's primitive names an arm but moves no tool
            if record.arm == arm and record.result is not None:
                return getattr(record.result, "held", None) is not None
        return False

    def _arm_busy_in_executor(self, arm: str) -> Any:
        # A running move_base occupies both arms in the executor, whichever it names.
        for record in self.channel.running():
            if record.arm == arm or record.json.get("action") == "move_base":
                return record.handle
        return None

    def service(self) -> None:
        """Advance retractions: wait for stops, send the next retraction primitive."""
        for arm, state in self.arms.items():
            for _ in range(len(state.queue) + 2):  # at most one step per queued item
                if state.phase not in ("stopping", "retracting"):
                    break
                if state.waiting_on is not None:
                    result = self.channel.poll(state.waiting_on)
                    if str(result.status) not in ("succeeded", "failed", "cancelled"):
                        break
                    state.waiting_on = None
                busy = self._arm_busy_in_executor(arm)
                if busy is not None:  # something else still runs on this arm: stop it
                    self.channel.cancel(busy)
                    state.waiting_on = busy
                    break
                if not state.queue:
                    state.phase = "free"
                    state.background = False
                    break
                primitive = state.queue.pop(0)
                state.phase = "retracting"
                try:
                    state.waiting_on = self.channel.send(
                        primitive, node=state.label or f"Retract[{arm}]"
                    )
                except PrimitiveRefusedError:
                    state.waiting_on = None  # refused: nothing moves; try the next
