"""Robot-facing layer of harvest-bt: JSON motion primitives and their executor."""

from primitives._version import __version__

__all__ = ["__version__"]
