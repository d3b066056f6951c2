"""The named trees the CLI, the demo and the evaluation compare.

==================  ===================================================================
name                what it does
==================  ===================================================================
``copick``          CoPickVLM: uncover the cut point leaf by leaf (grasp, lift, look
                    again), cut-and-grip, place, release the leaf
``no_reevaluate``   the same, but trusts each lift instead of looking again
``offset_cut``      CoPickVLM's leaf handling, cut point = fruit centre + (0, 0.06, 0.06) m
``single_arm``      the cutter alone: cut where the cut point is seen, leaves untouched
==================  ===================================================================
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees

from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.idioms import (
    DEFAULT_MAX_LEAF_ATTEMPTS,
    copick_loop,
    cut_only,
    harvest_row,
)

Behaviour = py_trees.behaviour.Behaviour


def _copick(max_leaf_attempts: int, approach: str = "normal") -> Behaviour:
    return harvest_row(copick_loop(max_leaf_attempts, approach=approach), name="copick")


def _no_reevaluate(max_leaf_attempts: int, approach: str = "normal") -> Behaviour:
    return harvest_row(
        copick_loop(max_leaf_attempts, re_evaluate=False, approach=approach),
        name="no_reevaluate",
    )


def _offset_cut(max_leaf_attempts: int, approach: str = "normal") -> Behaviour:
    return harvest_row(
        copick_loop(max_leaf_attempts, cut_source="offset", approach=approach), name="offset_cut"
    )


def _single_arm(max_leaf_attempts: int, approach: str = "normal") -> Behaviour:
    return harvest_row(cut_only(approach=approach), arms=("left",), name="single_arm")


#: Tree builders by name.
TREES: dict[str, Callable[..., Behaviour]] = {
    "copick": _copick,
    "single_arm": _single_arm,
    "offset_cut": _offset_cut,
    "no_reevaluate": _no_reevaluate,
}


def build_tree(
    name: str = "copick",
    max_leaf_attempts: int = DEFAULT_MAX_LEAF_ATTEMPTS,
    approach: str = "normal",
) -> Behaviour:
    """Build a named tree (no simulator needed: ``setup`` comes later).

    Args:
        name: One of :data:`TREES`.
        max_leaf_attempts: Most leaf attempts per truss (>= 1).
        approach: Approach strategy of grasps and cuts (``normal``, ``candidates``,
            ``templates``).

    Raises:
        SetupError: Unknown name (the message lists the valid ones) or bad attempts.
    """
    if name not in TREES:
        raise SetupError(f"unknown tree {name!r}; valid trees: {sorted(TREES)}")
    if not (isinstance(max_leaf_attempts, int) and max_leaf_attempts >= 1):
        raise SetupError(f"max_leaf_attempts must be an integer >= 1, got {max_leaf_attempts!r}")
    return TREES[name](max_leaf_attempts, approach=approach)
