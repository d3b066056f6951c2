"""Pydantic models of the motion primitives and of a command file.

One model per action (``move``, ``grasp``, ``lift``, ``release``, ``cut_and_grip``,
``place``, ``home``, ``move_base``), discriminated on ``action``. Positions in [m], times in [s],
forces in [N], speeds as a fraction of nominal.
"""

from primitives.models._common import (
    MAX_COORDINATE_M,
    MAX_GRIP_WIDTH_M,
    MAX_LIFT_OFFSET_M,
    QUATERNION_NORM_TOL,
    Arm,
    Frame,
    PrimitiveBase,
    Vec3,
)
from primitives.models.base_motion import MoveBase
from primitives.models.command_file import MAX_PRIMITIVES, VERSIONS, CommandFile
from primitives.models.gripper import MAX_FORCE_N, CutAndGrip, Grasp, Release
from primitives.models.reach import Home, Move
from primitives.models.transport import Lift, Place, PlaceName
from primitives.models.union import ACTIONS, PRIMITIVE_MODELS, Primitive

__all__ = [
    "ACTIONS",
    "MAX_COORDINATE_M",
    "MAX_FORCE_N",
    "MAX_GRIP_WIDTH_M",
    "MAX_LIFT_OFFSET_M",
    "MAX_PRIMITIVES",
    "PRIMITIVE_MODELS",
    "QUATERNION_NORM_TOL",
    "VERSIONS",
    "Arm",
    "CommandFile",
    "CutAndGrip",
    "Frame",
    "Grasp",
    "Home",
    "Lift",
    "MoveBase",
    "Move",
    "Place",
    "PlaceName",
    "Primitive",
    "PrimitiveBase",
    "Release",
    "Vec3",
]
