"""Home: one arm goes back to its home configuration."""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees import common

from harvest_bt.behaviours.arms import ARMS
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.node import HarvestNode
from harvest_bt.behaviours.primitive_action import PrimitiveAction

#: Further ``home`` tries of a :class:`Home` node whose ``home`` stopped short, and the
#: reasons that get them.
HOME_RETRIES = 1
HOME_RETRY_REASONS = ("collision", "ik_stalled")


class Home(PrimitiveAction):
    """Send ``home`` on one arm.

    Args:
        name: Node name; default ``Home[<arm>]``.
        arm: ``left`` or ``right``.
        speed: Tool speed as a fraction of nominal, in (0, 1.25].
    """

    def __init__(self, name: str | None = None, arm: str = "right", speed: float = 1.0) -> None:
        super().__init__(name or f"Home[{arm}]", arm=arm, owner=f"home-{arm}")
        self.speed = float(speed)
        self._tries = 0

    def plan(self) -> list[dict[str, Any]]:
        """One ``home`` primitive."""
        self._tries = 0
        return [{"arm": self.arm, "action": "home", "speed": self.speed}]

    def retry(self, primitive: dict[str, Any], result: Any) -> list[dict[str, Any]]:
        """A ``home`` that stopped short (``collision``, ``ik_stalled``): once more.

        From where the arm stopped a second sweep mostly gets there (colour moderate
        seed 18: the hand's home stopped 630 mm short next to the leaf it had just let
        go, and the next home arrived in 3 s).
        """
        reason = str(getattr(result, "reason", ""))
        if (
            primitive.get("action") != "home"
            or reason not in HOME_RETRY_REASONS
            or self._tries >= HOME_RETRIES
        ):
            return []
        self._tries += 1
        return [dict(primitive)]


def home_both(name: str = "Home both", speed: float = 1.0) -> py_trees.behaviour.Behaviour:
    """Both arms home at once (a parallel that succeeds when both did)."""
    par = py_trees.composites.Parallel(
        name=name, policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
    )
    par.add_children([Home(arm="left", speed=speed), Home(arm="right", speed=speed)])
    return par


class HomeIfAway(Home):
    """``home`` on one arm unless it is known to be there already.

    An arm is known to be home when the channel has sent it nothing yet (the episode
    starts from the ``home`` keyframe) or its last primitive was a ``home`` (a
    retraction is one); a ``move_base`` names an arm but leaves its joints as they
    are. Otherwise it sends ``home``.
    """

    def plan(self) -> list[dict[str, Any]]:
        """Nothing when the arm is home, else one ``home`` primitive."""
        last = self.service("channel").last_arm_primitive(self.arm)
        if last is None or last.get("action") == "home":
            return []
        return super().plan()


def clear_view(name: str = "Clear view", speed: float = 1.0) -> py_trees.behaviour.Behaviour:
    """Both arms out of the head camera's view (home), skipping an arm already there."""
    par = py_trees.composites.Parallel(
        name=name, policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
    )
    par.add_children(
        [
            HomeIfAway(name=f"{name}[left]", arm="left", speed=speed),
            HomeIfAway(name=f"{name}[right]", arm="right", speed=speed),
        ]
    )
    return par


class HomeInBackground(HarvestNode):
    """Send one arm home and succeed at once; the arm is free once it is there.

    The branch does not wait for the arm: the ``home`` runs as the arm registry's
    (:meth:`~harvest_bt.behaviours.arms.ArmRegistry.send_home`), and any node that
    wants the arm next (``clear_view``'s :class:`HomeIfAway` included) waits until it
    is home, as after a retraction. Skipped, as :class:`HomeIfAway` skips, when the
    arm is known to be home.

    Args:
        name: Node name; default ``Home[<arm>] (background)``.
        arm: ``left`` or ``right``.
    """

    SERVICES = ("clock", "channel", "arms")

    def __init__(self, name: str | None = None, arm: str = "right") -> None:
        super().__init__(name or f"Home[{arm}] (background)")
        if arm not in ARMS:
            raise SetupError(f"{self.name}: unknown arm {arm!r}; valid arms: {list(ARMS)}")
        self.arm = arm
        self.owner = f"home-{arm}"

    def update(self) -> common.Status:
        """SUCCESS once the home is under way (or not needed); RUNNING while the arm is busy."""
        last = self.service("channel").last_arm_primitive(self.arm)
        if last is None or last.get("action") == "home":
            self.feedback_message = f"{self.arm} arm home already"
            return common.Status.SUCCESS
        arms = self.service("arms")
        if not arms.acquire(self.arm, self.owner):
            self.feedback_message = f"waiting for the {self.arm} arm"
            return common.Status.RUNNING
        if not arms.send_home(self.arm, self.owner, self.name):
            self.feedback_message = f"the {self.arm} arm is still moving"
            return common.Status.RUNNING
        self.feedback_message = f"{self.arm} arm on its way home"
        return common.Status.SUCCESS

    def terminate(self, new_status: common.Status) -> None:
        """Give back an arm acquired but not yet sent home."""
        arms = self.services.get("arms")
        if arms is not None and new_status != common.Status.SUCCESS:
            arms.release(self.arm, self.owner)
