"""One problem found in a command file: where (a JSON path) and why."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Issue:
    """A problem at a place in a JSON document.

    Attributes:
        path: Slash-joined JSON path from the document's root (``primitives/3/grip_width``);
            empty for the root itself or for a problem that has no path (a syntax error).
        message: Why, in words; lists the valid choices where there are some.
    """

    path: str
    message: str

    def __str__(self) -> str:
        return f"{self.path}: {self.message}" if self.path else self.message
