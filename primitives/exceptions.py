"""Errors raised by harvest-bt.

Every error the project raises on purpose derives from :class:`HarvestBTError`, so a
caller can catch the whole family with one ``except``. Subclasses carry the data a
caller needs to act on the error, not only a message.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from primitives.issues import Issue


class HarvestBTError(Exception):
    """Base class of every error raised by harvest-bt on purpose."""


class RecordingError(HarvestBTError):
    """A recording could not be made or read (bad entity name, arm, image, file).

    Attributes:
        where: What was being recorded or read (an entity path, a file).
    """

    def __init__(self, message: str, where: str = "") -> None:
        super().__init__(message)
        self.where = where


class InvalidPrimitiveError(HarvestBTError):
    """A primitive (a dict or JSON object) is not valid.

    Attributes:
        issues: What is wrong, each with the JSON path of the field (``Issue``).
    """

    def __init__(self, issues: Sequence[Issue]) -> None:
        self.issues: tuple[Issue, ...] = tuple(issues)
        super().__init__("invalid primitive: " + "; ".join(str(i) for i in self.issues))

    def __reduce__(self) -> tuple[type, tuple[tuple[Issue, ...]]]:
        """Pickle by the issues (a process pool re-raises it in the parent)."""
        return (type(self), (self.issues,))


class CommandFileError(HarvestBTError):
    """A command file cannot be read (exit code 2) or is not valid (exit code 1).

    Attributes:
        source: The file's name as given (or ``<data>``).
        exit_code: 2 when the file cannot be read as one JSON value (missing, not
            UTF-8, empty, syntax error, too deep, too large, duplicate keys), 1 when it
            is JSON but not a valid command file.
        issues: What is wrong, each with the JSON path from the file's root.
    """

    def __init__(self, source: str, issues: Sequence[Issue], exit_code: int) -> None:
        self.source = source
        self.issues: tuple[Issue, ...] = tuple(issues)
        self.exit_code = exit_code
        super().__init__("\n".join(self.lines()))

    def lines(self) -> list[str]:
        """One ``FILE: json/path: reason`` line per issue."""
        return [f"{self.source}: {issue}" for issue in self.issues]


class UnreadableCommandFileError(CommandFileError):
    """The file cannot be read as one JSON value (exit code 2)."""

    def __init__(self, source: str, issues: Sequence[Issue]) -> None:
        super().__init__(source, issues, exit_code=2)


class InvalidCommandFileError(CommandFileError):
    """The file is JSON but not a valid command file (exit code 1)."""

    def __init__(self, source: str, issues: Sequence[Issue]) -> None:
        super().__init__(source, issues, exit_code=1)
