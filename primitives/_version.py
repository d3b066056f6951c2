"""The single place the harvest-bt version is written (read by the build backend)."""

__version__ = "0.1.0"
