"""The blackboard keys the harvesting nodes share (namespace ``/harvest``).

========================  ===============================================================
key                       meaning
========================  ===============================================================
``targets``               ripe trusses left at this working position, in harvest order
``target``                the truss being worked on (a ``TrussRef``), or None
``target_started``        simulated time the target was chosen at [s]
``occlusion``             the last occlusion answer for the target (Q1), or None
``occlusion_first``       the first occluded share measured for the target, or None
``observation``           the frame that answer was given on, or None
``occluded``              whether the target's cut point is hidden (bool)
``leaf_attempts``         leaf attempts (grasp + lift + re-evaluate) on the target
``failed_attempts``       consecutive failed leaf attempts on the target
``uncover_gave_up``       why the leaf loop gave up before a cut through the leaves, or None
``holding_leaf``          the right hand holds a leaf up (bool)
``leaf_point``            the last leaf grasp answer (Q2), or None
``cut_point``             the cut point answer (Q3) for the target, or None
``cut_point_estimated``   the cut point sent to the cutter [m], or None
``failure``               why the current target failed: ``{node, outcome, reason}`` or None
``outcomes``              truss id -> :class:`TrussOutcome` for every truss dealt with
``rail_position``         the base's rail position [m]
``work_rail``             the working position the base works from [m] (it leaves it for
                          a truss or the bin and comes back)
``working_positions``     the rail positions [m] to work from, in order
``row_done``              every working position is done (bool)
========================  ===============================================================
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import py_trees

NAMESPACE = "/harvest"

#: Every key with its initial value (copied per episode).
DEFAULTS: dict[str, Any] = {
    "targets": [],
    "target": None,
    "target_started": 0.0,
    "occlusion": None,
    "observation": None,
    "occlusion_first": None,
    "occluded": False,
    "leaf_attempts": 0,
    "failed_attempts": 0,
    "uncover_gave_up": None,
    "holding_leaf": False,
    "leaf_point": None,
    "cut_point": None,
    "cut_point_estimated": None,
    "failure": None,
    "outcomes": {},
    "rail_position": 0.0,
    "work_rail": 0.0,
    "working_positions": [0.0],
    "row_done": False,
}

KEYS: tuple[str, ...] = tuple(DEFAULTS)


@dataclass
class TrussOutcome:
    """What became of one truss, as the tree saw it.

    Attributes:
        id: The perceiver's id of the truss.
        position: Its world position as perceived [m].
        outcome: ``harvested``, ``dropped``, ``missed``, ``skipped`` or ``failed``.
        reason: Why, in a word or two ("" when harvested).
        leaf_attempts: Leaf attempts made on it.
        cycle_time_s: Simulated time from choosing it to its outcome [s].
        cut_point_estimated: The cut point the tree used [m], or None.
        occlusion_ratio: The first occlusion ratio measured for it.
        rail_position: The base's rail position while it was worked on [m].
    """

    id: str
    position: tuple[float, float, float]
    outcome: str
    reason: str
    leaf_attempts: int
    cycle_time_s: float
    cut_point_estimated: tuple[float, float, float] | None = None
    occlusion_ratio: float | None = None
    rail_position: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)


def client(node: py_trees.behaviour.Behaviour, keys: tuple[str, ...] = KEYS) -> Any:
    """A blackboard client for ``node`` with write access to ``keys`` under ``/harvest``."""
    bb = node.attach_blackboard_client(name=node.name, namespace=NAMESPACE)
    for key in keys:
        bb.register_key(key=key, access=py_trees.common.Access.WRITE)
    return bb


def reset(**overrides: Any) -> None:
    """Write every key's initial value (fresh containers), then ``overrides``."""
    import copy

    for key, value in DEFAULTS.items():
        py_trees.blackboard.Blackboard.set(f"{NAMESPACE}/{key}", copy.deepcopy(value))
    for key, value in overrides.items():
        if key not in DEFAULTS:
            raise KeyError(f"unknown blackboard key {key!r}; valid keys: {list(KEYS)}")
        py_trees.blackboard.Blackboard.set(f"{NAMESPACE}/{key}", value)


def read(key: str) -> Any:
    """Read one ``/harvest`` key (for tests and the episode runner)."""
    return py_trees.blackboard.Blackboard.get(f"{NAMESPACE}/{key}")
