"""Home: one arm goes back to its home configuration."""

from __future__ import annotations

from typing import Any

import py_trees

from harvest_bt.behaviours.primitive_action import PrimitiveAction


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

    def plan(self) -> list[dict[str, Any]]:
        """One ``home`` primitive."""
        return [{"arm": self.arm, "action": "home", "speed": self.speed}]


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
