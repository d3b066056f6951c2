"""Place: the left arm carries the cut truss to the bin and lets go."""

from __future__ import annotations

from typing import Any

from harvest_bt.behaviours.primitive_action import PrimitiveAction


class Place(PrimitiveAction):
    """Send ``place`` (deliver what the arm holds to a named place).

    Args:
        name: Node name.
        arm: The arm holding the truss (``left``).
        owner: Branch owning the arm (the same as :class:`CutAndGrip`).
        place: Named place in the robot profile (``bin``).
        speed: Tool speed as a fraction of nominal, in (0, 1.25].
    """

    def __init__(
        self,
        name: str | None = None,
        arm: str = "left",
        owner: str = "cut",
        place: str = "bin",
        speed: float = 1.0,
    ) -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=False)
        self.place = place
        self.speed = float(speed)

    def plan(self) -> list[dict[str, Any]]:
        """One ``place`` primitive."""
        return [{"arm": self.arm, "action": "place", "place": self.place, "speed": self.speed}]

    def outcome_for(self, reason: str) -> str:
        """A truss that did not land in the bin was dropped."""
        return "dropped" if reason == "dropped" else "failed"
