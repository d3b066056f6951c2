"""Field types and the base class shared by every motion primitive.

All lengths are metres, all times seconds, forces newtons. Numbers are strict: a JSON
string such as ``"0.3"`` or a boolean is not a number, and NaN or infinities are
rejected. Optional fields are omitted, never ``null``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, Strict
from pydantic_core import PydanticCustomError

#: Largest absolute value of a position coordinate [m]: a bound that keeps garbage out
#: of the schema; the reachable workspace is a semantic check (``check_semantics``).
MAX_COORDINATE_M = 100.0

#: Largest allowed component of a ``lift`` offset [m].
MAX_LIFT_OFFSET_M = 0.5

#: Largest tool opening of any tool on the robot [m] (the right hand); the per-arm
#: range is checked against the robot profile.
MAX_GRIP_WIDTH_M = 0.08

#: Tolerance on the norm of a quaternion (|q| must be within 1 +- this).
QUATERNION_NORM_TOL = 1e-3

#: Smallest norm of an ``approach`` vector before it is normalised.
MIN_APPROACH_NORM = 1e-6

Arm = Literal["left", "right"]
Frame = Literal["world", "base"]

Coordinate = Annotated[
    float,
    Strict(),
    Field(ge=-MAX_COORDINATE_M, le=MAX_COORDINATE_M, allow_inf_nan=False),
]
Vec3 = tuple[Coordinate, Coordinate, Coordinate]

OffsetComponent = Annotated[
    float,
    Strict(),
    Field(ge=-MAX_LIFT_OFFSET_M, le=MAX_LIFT_OFFSET_M, allow_inf_nan=False),
]
UnitComponent = Annotated[
    float,
    Strict(),
    Field(ge=-1.0 - QUATERNION_NORM_TOL, le=1.0 + QUATERNION_NORM_TOL, allow_inf_nan=False),
]
DirectionComponent = Annotated[float, Strict(), Field(ge=-1e3, le=1e3, allow_inf_nan=False)]

#: Pattern of a primitive's ``id``.
ID_PATTERN = r"^[A-Za-z0-9_.:/-]{1,64}$"
IdString = Annotated[str, Strict(), Field(pattern=ID_PATTERN)]

GripWidth = Annotated[float, Strict(), Field(ge=0.0, le=MAX_GRIP_WIDTH_M, allow_inf_nan=False)]


def _reject_null(value: Any) -> Any:
    if value is None:
        raise PydanticCustomError("null_field", "null is not allowed; omit the field instead")
    return value


#: Marks an optional field that may be omitted but not given as ``null``.
NotNull = BeforeValidator(_reject_null)


def normalise_approach(value: tuple[float, float, float]) -> tuple[float, float, float]:
    """Return the unit vector of an approach direction; reject a zero vector."""
    norm = math.sqrt(value[0] * value[0] + value[1] * value[1] + value[2] * value[2])
    if norm < MIN_APPROACH_NORM:
        raise PydanticCustomError(
            "approach_zero", "the approach direction must be a nonzero vector"
        )
    if abs(norm - 1.0) < 1e-12:
        return value
    return (value[0] / norm, value[1] / norm, value[2] / norm)


def check_unit_quaternion(value: tuple[float, float, float, float]) -> tuple[float, ...]:
    """Reject a quaternion whose norm is not 1 within :data:`QUATERNION_NORM_TOL`."""
    norm = math.sqrt(sum(c * c for c in value))
    if abs(norm - 1.0) > QUATERNION_NORM_TOL:
        raise PydanticCustomError(
            "quaternion_norm",
            "the quaternion [w, x, y, z] must have unit norm (within {tol}), its norm is {norm}",
            {"tol": QUATERNION_NORM_TOL, "norm": round(norm, 6)},
        )
    return value


#: Approach direction: any nonzero vector, stored normalised to unit length.
Approach = Annotated[
    tuple[DirectionComponent, DirectionComponent, DirectionComponent],
    AfterValidator(normalise_approach),
]

#: Orientation quaternion [w, x, y, z] of unit norm.
Quaternion = Annotated[
    tuple[UnitComponent, UnitComponent, UnitComponent, UnitComponent],
    AfterValidator(check_unit_quaternion),
]

#: Offset of a lift [m], each component within +-MAX_LIFT_OFFSET_M.
Offset = tuple[OffsetComponent, OffsetComponent, OffsetComponent]

#: How the tool reaches the pre-grasp pose of a far target: a planned joint-space move
#: or a straight Cartesian line (see ``TRANSIT_DESCRIPTION``).
Transit = Literal["planned", "straight"]

TRANSIT_DESCRIPTION = (
    "How the tool gets to the pre-grasp pose on the approach, when it is far: "
    "'planned' (a joint-space move to an arm configuration planned there, clear of the "
    "watched parts and fruit, from which the straight approach converges; a straight "
    "line when none is found) or 'straight' (a Cartesian line). Default: the "
    "executor's (planned for the right hand's grasps, straight otherwise)."
)

TARGET_DESCRIPTION = "Position [x, y, z] of the tool centre point [m] in the primitive's frame."
APPROACH_DESCRIPTION = (
    "Direction [x, y, z] the tool travels along when it comes in (the tool frame's +z); "
    "any nonzero vector, normalised to unit length [1]. Default: chosen by the executor."
)


class PrimitiveBase(BaseModel):
    """Fields every motion primitive has.

    Attributes:
        arm: Which arm performs the primitive: ``left`` (cutter-gripper) or ``right``
            (dexterous hand).
        id: Optional caller-chosen name, echoed in results and recordings.
        speed: Tool speed as a fraction of the arm's nominal speed, in (0, 1.25].
        timeout_s: Give up after this much simulated time [s].
        frame: Frame of every position in the primitive: ``world`` or ``base`` (the
            robot base's frame, axes parallel to world, origin on the rail carriage).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    arm: Arm = Field(
        description="Arm that performs the primitive: 'left' (cutter-gripper) or 'right' "
        "(dexterous hand)."
    )
    id: Annotated[IdString | None, NotNull] = Field(
        default=None,
        description="Optional name of this primitive (1-64 characters: letters, digits, "
        "'_', '-', '.', ':', '/'), echoed in results and recordings.",
    )
    speed: Annotated[
        float,
        Strict(),
        Field(
            default=1.0,
            gt=0.0,
            le=1.25,
            allow_inf_nan=False,
            description="Tool speed as a fraction of the arm's nominal speed [1], in (0, 1.25].",
        ),
    ]
    timeout_s: Annotated[
        float,
        Strict(),
        Field(
            default=20.0,
            gt=0.0,
            le=300.0,
            allow_inf_nan=False,
            description="Give up after this much simulated time [s], in (0, 300].",
        ),
    ]
    frame: Frame = Field(
        default="world",
        description="Frame of the positions in this primitive: 'world' (z up, metres) or "
        "'base' (the robot base's frame: axes parallel to world, origin on the rail "
        "carriage at floor height).",
    )

    def to_json(self) -> dict[str, Any]:
        """The primitive as sent: a JSON-ready dict without the omitted optional fields."""
        return self.model_dump(mode="json", exclude_none=True)
