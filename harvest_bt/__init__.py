"""Decision layer of harvest-bt: behaviour trees, perception, scenes, recording."""

from primitives._version import __version__

__all__ = ["__version__"]
