"""Errors of the fault-injection package."""

from __future__ import annotations

from primitives.exceptions import HarvestBTError


class FaultPlanError(HarvestBTError, ValueError):
    """A fault plan is not valid (unknown kind or field, value out of range)."""


class InjectedFaultError(HarvestBTError):
    """An error raised on purpose by an injected fault (an executor step or submit).

    Attributes:
        kind: The fault kind (``step_raises``, ``submit_raises``).
    """

    def __init__(self, kind: str, message: str) -> None:
        self.kind = kind
        super().__init__(f"injected fault {kind}: {message}")
