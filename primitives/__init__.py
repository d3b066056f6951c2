"""Robot-facing layer of harvest-bt: JSON motion primitives and their executor.

A user who only feeds JSON command files needs nothing else: the models of every
primitive and of a command file, the loader, validation with clear errors (JSON path
and reason), the robot profile for the semantic checks and the JSON Schema export.
"""

from primitives._version import __version__
from primitives.exceptions import (
    CommandFileError,
    HarvestBTError,
    InvalidCommandFileError,
    InvalidPrimitiveError,
    UnreadableCommandFileError,
)
from primitives.executor import Executor, Result
from primitives.issues import Issue
from primitives.loader import MAX_DEPTH, MAX_FILE_BYTES, decode_json, read_json
from primitives.models import (
    ACTIONS,
    MAX_PRIMITIVES,
    Arm,
    CommandFile,
    CutAndGrip,
    Frame,
    Grasp,
    Home,
    Lift,
    Move,
    Place,
    Primitive,
    PrimitiveBase,
    Release,
    Vec3,
)
from primitives.profile import ArmProfile, ProfileError, RobotProfile
from primitives.schema_export import SCHEMAS, write_schemas
from primitives.validation import (
    check_semantics,
    command_file_from_data,
    load_command_file,
    parse_primitive,
    validate_data,
)

__all__ = [
    "ACTIONS",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_PRIMITIVES",
    "SCHEMAS",
    "Arm",
    "ArmProfile",
    "Executor",
    "Result",
    "CommandFile",
    "CommandFileError",
    "CutAndGrip",
    "Frame",
    "Grasp",
    "HarvestBTError",
    "Home",
    "InvalidCommandFileError",
    "InvalidPrimitiveError",
    "Issue",
    "Lift",
    "Move",
    "Place",
    "Primitive",
    "PrimitiveBase",
    "ProfileError",
    "Release",
    "RobotProfile",
    "UnreadableCommandFileError",
    "Vec3",
    "__version__",
    "check_semantics",
    "command_file_from_data",
    "decode_json",
    "load_command_file",
    "parse_primitive",
    "read_json",
    "validate_data",
    "write_schemas",
]
