"""Errors raised by the evaluation suite."""

from __future__ import annotations

from primitives.exceptions import HarvestBTError


class EvaluationError(HarvestBTError):
    """An evaluation could not be planned, run, resumed or summarised.

    The message names the file, line or option at fault and lists the valid choices.
    """
