"""Errors raised by perceivers."""

from __future__ import annotations

from primitives.exceptions import HarvestBTError


class PerceptionError(HarvestBTError):
    """A perceiver could not answer a question.

    Attributes:
        perceiver: Name of the perceiver that failed (``color``, ``oracle``, ``vlm``).
        question: The question asked (``find_trusses``, ``occlusion``,
            ``leaf_grasp_point``, ``cut_point``).
        reason: Why it could not answer, in words.
    """

    def __init__(self, perceiver: str, question: str, reason: str) -> None:
        self.perceiver = perceiver
        self.question = question
        self.reason = reason
        super().__init__(f"{perceiver} perceiver, {question}: {reason}")
