"""The union of all primitives, discriminated on ``action``."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, TypeAdapter

from primitives.models._common import PrimitiveBase
from primitives.models.base_motion import MoveBase
from primitives.models.gripper import CutAndGrip, Grasp, Release
from primitives.models.reach import Home, Move
from primitives.models.transport import Lift, Place

#: Any motion primitive; pydantic picks the model from the ``action`` field.
Primitive = Annotated[
    Move | Grasp | Lift | Release | CutAndGrip | Place | Home | MoveBase,
    Field(discriminator="action"),
]

#: The model of each action, in the order the schema and messages list them.
PRIMITIVE_MODELS: dict[str, type[PrimitiveBase]] = {
    "move": Move,
    "grasp": Grasp,
    "lift": Lift,
    "release": Release,
    "cut_and_grip": CutAndGrip,
    "place": Place,
    "home": Home,
    "move_base": MoveBase,
}

#: Every valid value of ``action``.
ACTIONS: tuple[str, ...] = tuple(PRIMITIVE_MODELS)

#: Validator of one primitive (a dict from JSON -> a model).
PRIMITIVE_ADAPTER: TypeAdapter[Primitive] = TypeAdapter(Primitive)
