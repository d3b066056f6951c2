"""Primitives that carry what the tool holds: ``lift`` and ``place``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from primitives.models._common import MAX_LIFT_OFFSET_M, NotNull, Offset, PrimitiveBase, Vec3

#: Named places a ``place`` primitive can deliver to (positions in the robot profile).
PlaceName = Literal["bin"]


class Lift(PrimitiveBase):
    """Move what the arm holds by ``offset`` or to ``target`` (exactly one of them).

    Attributes:
        offset: Displacement of the tool from where it is [m].
        target: Position to move the tool to [m].
    """

    model_config = ConfigDict(
        json_schema_extra={"oneOf": [{"required": ["offset"]}, {"required": ["target"]}]}
    )

    action: Literal["lift"] = Field(
        description="Move what the arm holds by 'offset' or to 'target' (exactly one)."
    )
    offset: Annotated[Offset | None, NotNull] = Field(
        default=None,
        description=f"Displacement [dx, dy, dz] of the tool from where it is [m], each "
        f"component within +-{MAX_LIFT_OFFSET_M}. Exclusive with 'target'.",
    )
    target: Annotated[Vec3 | None, NotNull] = Field(
        default=None,
        description="Position [x, y, z] to move the tool to [m]. Exclusive with 'offset'.",
    )

    @model_validator(mode="after")
    def _offset_xor_target(self) -> Lift:
        if (self.offset is None) == (self.target is None):
            raise PydanticCustomError(
                "lift_offset_xor_target",
                "give exactly one of 'offset' or 'target'",
            )
        return self


class Place(PrimitiveBase):
    """Deliver what the arm holds to a named place and let go of it there.

    Attributes:
        place: Name of the place (its position is in the robot profile).
    """

    action: Literal["place"] = Field(description="Deliver what the arm holds to a named place.")
    place: PlaceName = Field(
        default="bin",
        description="Named place to deliver to; its position [m] is in the robot profile.",
    )
