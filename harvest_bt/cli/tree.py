"""``harvest-bt tree [--format ascii|dot] [--name TREE]``: draw a behaviour tree."""

from __future__ import annotations

import argparse
from typing import Any

import py_trees

from harvest_bt.behaviours.trees import TREES, build_tree


def draw(name: str = "copick", fmt: str = "ascii", max_leaf_attempts: int = 4) -> str:
    """The tree ``name`` drawn as ASCII art or Graphviz dot text."""
    root = build_tree(name, max_leaf_attempts=max_leaf_attempts)
    if fmt == "dot":
        return py_trees.display.dot_tree(root).to_string()
    return py_trees.display.ascii_tree(root)


def register(subparsers: Any) -> None:
    """Add the ``tree`` sub-command."""
    parser = subparsers.add_parser(
        "tree",
        help="draw the default behaviour tree (or another named one)",
        description="Draw a behaviour tree without a simulator. Trees: " + ", ".join(TREES),
    )
    parser.add_argument("--format", choices=("ascii", "dot"), default="ascii")
    parser.add_argument("--name", choices=tuple(TREES), default="copick", help="tree to draw")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the drawing; exit 0."""
    print(draw(args.name, args.format), end="" if args.format == "ascii" else "\n")
    return 0
