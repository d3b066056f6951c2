"""Primitives that only move the tool: ``move`` and ``home``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from primitives.models._common import (
    APPROACH_DESCRIPTION,
    TARGET_DESCRIPTION,
    Approach,
    NotNull,
    PrimitiveBase,
    Quaternion,
    Vec3,
)


class Move(PrimitiveBase):
    """Reach a pose with the tool: a position, optionally an orientation or an approach.

    Attributes:
        target: Tool centre point position [m].
        orientation: Tool orientation as a unit quaternion [w, x, y, z].
        approach: Approach direction (normalised); exclusive with ``orientation``.
    """

    model_config = ConfigDict(json_schema_extra={"not": {"required": ["orientation", "approach"]}})

    action: Literal["move"] = Field(description="Reach a pose with the tool.")
    target: Vec3 = Field(description=TARGET_DESCRIPTION)
    orientation: Annotated[Quaternion | None, NotNull] = Field(
        default=None,
        description="Tool orientation as a unit quaternion [w, x, y, z] [1] in the "
        "primitive's frame (norm within 1e-3 of 1). Exclusive with 'approach'.",
    )
    approach: Annotated[Approach | None, NotNull] = Field(
        default=None, description=APPROACH_DESCRIPTION + " Exclusive with 'orientation'."
    )

    @model_validator(mode="after")
    def _orientation_xor_approach(self) -> Move:
        if self.orientation is not None and self.approach is not None:
            raise PydanticCustomError(
                "orientation_and_approach",
                "give either 'orientation' or 'approach', not both",
            )
        return self


class Home(PrimitiveBase):
    """Return the arm to its home configuration (keyframe ``home``).

    A tool that holds nothing and is open wider than at the keyframe closes to the
    keyframe's opening on the way (it never opens wider).
    """

    action: Literal["home"] = Field(description="Return the arm to its home configuration.")
