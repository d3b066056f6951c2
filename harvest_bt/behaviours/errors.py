"""Errors raised by the behaviour-tree layer (all derive from ``HarvestBTError``)."""

from __future__ import annotations

from primitives.exceptions import HarvestBTError


class BehaviourError(HarvestBTError):
    """Base class of errors raised by :mod:`harvest_bt.behaviours`."""


class SetupError(BehaviourError):
    """A node or tree was configured or set up wrongly (bad argument, missing service)."""


class PrimitiveRefusedError(BehaviourError):
    """The channel refused a primitive before it reached the executor.

    Attributes:
        node: Name of the node that tried to send it.
        primitive: The primitive as the node gave it.
        problems: One ``json/path: reason`` line per problem found.
    """

    def __init__(self, node: str, primitive: object, problems: list[str]) -> None:
        self.node = node
        self.primitive = primitive
        self.problems = list(problems)
        super().__init__(f"{node}: primitive refused: " + "; ".join(self.problems))


class ArmBusyError(BehaviourError):
    """An arm was asked for by one branch while another branch holds it.

    Attributes:
        arm: ``left`` or ``right``.
        owner: The branch holding the arm.
        requester: The branch that asked.
    """

    def __init__(self, arm: str, owner: str, requester: str) -> None:
        self.arm = arm
        self.owner = owner
        self.requester = requester
        super().__init__(f"{requester}: the {arm} arm is held by {owner!r}")
