"""The ``harvest-bt`` command line."""

from harvest_bt.cli.main import main

__all__ = ["main"]
