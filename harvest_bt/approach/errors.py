"""Errors of approach selection."""

from __future__ import annotations

from primitives.exceptions import HarvestBTError


class ApproachError(HarvestBTError):
    """An approach could not be chosen (bad argument, missing robot model, no pose)."""
