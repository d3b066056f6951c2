"""Behaviour-tree nodes, idioms and tree builders of the harvesting executive.

Build a named tree with :func:`build_tree`, or compose your own from the nodes and
the idioms (:func:`copick_loop`, :func:`harvest_row`); run it with
:class:`TreeRuntime`.
"""

from harvest_bt.behaviours.arms import ArmRegistry
from harvest_bt.behaviours.channel import PrimitiveChannel, contract_validator
from harvest_bt.behaviours.clock import SimClock, SimTimeout
from harvest_bt.behaviours.cut_and_grip import CutAndGrip
from harvest_bt.behaviours.cut_through import CutThrough
from harvest_bt.behaviours.errors import (
    ArmBusyError,
    BehaviourError,
    PrimitiveRefusedError,
    SetupError,
)
from harvest_bt.behaviours.grasp_leaf import GraspLeaf
from harvest_bt.behaviours.home import Home, HomeIfAway, HomeInBackground, clear_view, home_both
from harvest_bt.behaviours.idioms import copick_loop, cut_only, harvest_row, leaf_attempt
from harvest_bt.behaviours.leaf_loop import LeafLoop
from harvest_bt.behaviours.move_base import MoveBase
from harvest_bt.behaviours.occlusion_check import OcclusionCheck
from harvest_bt.behaviours.outcome import RecordOutcome
from harvest_bt.behaviours.place import Place
from harvest_bt.behaviours.position_base import PositionBase
from harvest_bt.behaviours.primitive_action import NodeFailure, PrimitiveAction
from harvest_bt.behaviours.re_evaluate import ReEvaluate
from harvest_bt.behaviours.release_leaf import ReleaseLeaf
from harvest_bt.behaviours.runtime import TreeRuntime
from harvest_bt.behaviours.safety import SafetyGuard, joint_limit_monitor
from harvest_bt.behaviours.select_target import SelectTarget
from harvest_bt.behaviours.services import DecisionLog
from harvest_bt.behaviours.trees import TREES, build_tree

__all__ = [
    "TREES",
    "ArmBusyError",
    "ArmRegistry",
    "BehaviourError",
    "CutAndGrip",
    "DecisionLog",
    "GraspLeaf",
    "Home",
    "LeafLoop",
    "CutThrough",
    "MoveBase",
    "PositionBase",
    "NodeFailure",
    "OcclusionCheck",
    "Place",
    "PrimitiveAction",
    "PrimitiveChannel",
    "PrimitiveRefusedError",
    "ReEvaluate",
    "RecordOutcome",
    "ReleaseLeaf",
    "SafetyGuard",
    "SelectTarget",
    "SetupError",
    "SimClock",
    "SimTimeout",
    "HomeIfAway",
    "HomeInBackground",
    "TreeRuntime",
    "build_tree",
    "clear_view",
    "contract_validator",
    "copick_loop",
    "cut_only",
    "harvest_row",
    "home_both",
    "joint_limit_monitor",
    "leaf_attempt",
]
