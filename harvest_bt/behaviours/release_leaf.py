"""ReleaseLeaf: the right hand lets the leaf go (nothing to do when it holds none)."""

from __future__ import annotations

from typing import Any

from harvest_bt.behaviours.primitive_action import PrimitiveAction


class ReleaseLeaf(PrimitiveAction):
    """Send ``release`` on the hand if ``holding_leaf``; then give the arm back.

    Args:
        name: Node name.
        arm: The arm with the hand (``right``).
        owner: Branch owning the arm (the same as :class:`GraspLeaf`).
    """

    def __init__(self, name: str | None = None, arm: str = "right", owner: str = "leaf") -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=False)

    def plan(self) -> list[dict[str, Any]]:
        """``release`` if the hand holds a leaf, else nothing."""
        if not self.bb.holding_leaf:
            self.service("arms").release(self.arm, self.owner)
            return []
        return [{"arm": self.arm, "action": "release"}]

    def on_result(self, primitive: dict[str, Any], result: Any) -> None:
        """The hand is empty now."""
        self.bb.holding_leaf = False
