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
