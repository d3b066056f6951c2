"""Errors raised by harvest-bt.

Every error the project raises on purpose derives from :class:`HarvestBTError`, so a
caller can catch the whole family with one ``except``. Subclasses carry the data a
caller needs to act on the error, not only a message.
"""

from __future__ import annotations


class HarvestBTError(Exception):
    """Base class of every error raised by harvest-bt on purpose."""
