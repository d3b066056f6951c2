"""GraspLeaf: Q2, then the right hand grasps the occluding leaf and lifts it."""

from __future__ import annotations

from typing import Any

from harvest_bt.approach.primitive_fields import approach_fields
from harvest_bt.approach.strategy import STRATEGIES, ApproachChoice
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.perceiving import PerceivingNode
from harvest_bt.behaviours.primitive_action import NodeFailure, PrimitiveAction
from primitives.exceptions import HarvestBTError

#: Default lift of a grasped leaf [m]: up and back towards the robot, clear of the view.
DEFAULT_LIFT_OFFSET = (-0.06, 0.0, 0.12)

#: Default finger width to close to on a leaflet [m].
DEFAULT_LEAF_GRIP_WIDTH = 0.004


class GraspLeaf(PrimitiveAction, PerceivingNode):
    """Ask where to grasp the occluding leaf (Q2), then ``grasp`` and ``lift`` it.

    If the hand still holds a leaf from an earlier attempt, it lets go first.

    Args:
        name: Node name.
        arm: The arm with the hand (``right``).
        owner: Branch owning the arm; the same owner as :class:`ReleaseLeaf`.
        lift_offset: Lift offset [m] (world frame).
        grip_width: Finger width to close to [m].
        speed: Tool speed as a fraction of nominal, in (0, 1.25].
        approach: Approach strategy, ``normal`` (the executor's default, along the
            plant-wall normal), ``candidates`` or ``templates``
            (:func:`harvest_bt.approach.choose_approach`).
    """

    SERVICES = ("clock", "channel", "arms", "perceiver", "observe", "decisions")

    def __init__(
        self,
        name: str | None = None,
        arm: str = "right",
        owner: str = "leaf",
        lift_offset: tuple[float, float, float] = DEFAULT_LIFT_OFFSET,
        grip_width: float = DEFAULT_LEAF_GRIP_WIDTH,
        speed: float = 1.0,
        approach: str = "normal",
    ) -> None:
        super().__init__(name, arm=arm, owner=owner, keep_arm=True)
        if approach not in STRATEGIES:
            raise SetupError(f"{self.name}: approach {approach!r}; valid: {list(STRATEGIES)}")
        self.approach = approach
        self.last_approach: ApproachChoice | None = None
        if len(lift_offset) != 3:
            raise SetupError(f"{self.name}: lift_offset needs 3 components [m], got {lift_offset}")
        self.lift_offset = tuple(float(c) for c in lift_offset)
        self.grip_width = float(grip_width)
        self.speed = float(speed)

    def plan(self) -> list[dict[str, Any]]:
        """Q2 on a fresh frame; release a held leaf; grasp; lift."""
        target = self.bb.target
        if target is None:
            raise NodeFailure("failed", "no target")
        obs = self.observe()
        try:
            answer = self.ask("leaf_grasp_point", obs, target)
        except HarvestBTError as exc:
            raise NodeFailure("failed", "perception", f"{self.name}: {exc}") from exc
        self.bb.leaf_point = answer
        point = [round(float(c), 5) for c in answer.point]
        plan: list[dict[str, Any]] = []
        if self.bb.holding_leaf:
            plan.append({"arm": self.arm, "action": "release"})
        grasp: dict[str, Any] = {
            "arm": self.arm,
            "action": "grasp",
            "target": point,
            "grip_width": self.grip_width,
            "speed": self.speed,
        }
        if self.approach != "normal":
            try:
                fields, self.last_approach = approach_fields(
                    self.approach,
                    obs,
                    point,
                    self.arm,
                    self.service("channel").executor,
                    getattr(target, "box", None),
                )
            except HarvestBTError as exc:
                raise NodeFailure("failed", "approach", f"{self.name}: {exc}") from exc
            grasp.update(fields)
        plan.append(grasp)
        plan.append(
            {
                "arm": self.arm,
                "action": "lift",
                "offset": list(self.lift_offset),
                "speed": self.speed,
            }
        )
        return plan

    def on_result(self, primitive: dict[str, Any], result: Any) -> None:
        """Track whether the hand holds the leaf."""
        action = primitive.get("action")
        if action == "release":
            self.bb.holding_leaf = False
        elif action in ("grasp", "lift"):
            self.bb.holding_leaf = getattr(result, "held", None) is not None or action == "grasp"

    def outcome_for(self, reason: str) -> str:
        """A failed leaf attempt; the leaf loop decides what it means for the truss."""
        self.bb.holding_leaf = False
        return "skipped"
