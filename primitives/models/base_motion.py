"""The primitive that moves the robot's base along its rail: ``move_base``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, Strict, model_validator
from pydantic_core import PydanticCustomError

from primitives.models._common import MAX_COORDINATE_M, NotNull, PrimitiveBase, Vec3

#: A rail position [m] (the semantic check bounds it by the rail joint's range).
RailPosition = Annotated[
    float,
    Strict(),
    Field(ge=-MAX_COORDINATE_M, le=MAX_COORDINATE_M, allow_inf_nan=False),
]


class MoveBase(PrimitiveBase):
    """Slide the base along its rail (world y); both arms hold their joint posture.

    Give exactly one of ``target`` (the base goes where ``target`` lies at the centre,
    in y, of ``arm``'s workspace) or ``rail`` (the rail position itself).

    Attributes:
        target: A point [m] to centre in ``arm``'s workspace along y.
        rail: Rail position of the base along world y [m].
    """

    model_config = ConfigDict(
        json_schema_extra={"oneOf": [{"required": ["target"]}, {"required": ["rail"]}]}
    )

    action: Literal["move_base"] = Field(
        description="Slide the base along the rail (world y) so that 'target' lies at the "
        "centre (in y) of the arm's workspace, or to the rail position 'rail' (exactly one); "
        "both arms hold their joint posture meanwhile."
    )
    target: Annotated[Vec3 | None, NotNull] = Field(
        default=None,
        description="Point [x, y, z] [m] to bring to the centre (in y) of the arm's "
        "workspace. Exclusive with 'rail'.",
    )
    rail: Annotated[RailPosition | None, NotNull] = Field(
        default=None,
        description="Rail position of the base along world y [m], within the rail's "
        "range. Exclusive with 'target'.",
    )

    @model_validator(mode="after")
    def _target_xor_rail(self) -> MoveBase:
        if (self.target is None) == (self.rail is None):
            raise PydanticCustomError(
                "move_base_target_xor_rail",
                "give exactly one of 'target' or 'rail'",
            )
        return self
