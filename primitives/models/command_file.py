"""The envelope form of a command file: ``{"version": "1", "primitives": [...]}``."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, field_validator, model_validator
from pydantic_core import PydanticCustomError

from primitives.models._common import Frame, NotNull
from primitives.models.union import Primitive

#: Most primitives one command file may hold.
MAX_PRIMITIVES = 10_000

#: The command-file versions this release reads.
VERSIONS: tuple[str, ...] = ("1",)

PrimitiveList = Annotated[list[Primitive], Field(min_length=1, max_length=MAX_PRIMITIVES)]

#: Validator of the array form of a command file.
PRIMITIVE_LIST_ADAPTER: TypeAdapter[list[Primitive]] = TypeAdapter(PrimitiveList)


def _first_non_finite(value: Any, path: str) -> str | None:
    stack = [(value, path)]
    while stack:
        item, where = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            return where
        if isinstance(item, dict):
            stack.extend((v, f"{where}/{k}") for k, v in item.items())
        elif isinstance(item, list):
            stack.extend((v, f"{where}/{i}") for i, v in enumerate(item))
    return None


class CommandFile(BaseModel):
    """A command file: the primitives to perform, in order.

    Every form of command file (one primitive, an array, an envelope) is read into this
    model. Primitives that do not name a ``frame`` take the envelope's.

    Attributes:
        version: Command-file format version; only ``"1"`` exists.
        primitives: The primitives, performed in order (1 to 10000).
        frame: Default frame of the primitives that do not name one.
        metadata: Free JSON data for the caller (not interpreted).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    version: Literal["1"] = Field(description="Command-file format version; only '1' exists.")
    primitives: PrimitiveList = Field(
        description=f"The primitives, performed in order (1 to {MAX_PRIMITIVES})."
    )
    frame: Annotated[Frame | None, NotNull] = Field(
        default=None,
        description="Frame of the positions of every primitive that does not name its own "
        "'frame': 'world' or 'base'. Default: 'world'.",
    )
    metadata: Annotated[dict[str, Any] | None, NotNull] = Field(
        default=None, description="Free JSON data for the caller; not interpreted."
    )

    @model_validator(mode="before")
    @classmethod
    def _inherit_frame(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        frame = data.get("frame")
        items = data.get("primitives")
        if frame not in ("world", "base") or not isinstance(items, list):
            return data
        inherited = [
            {**p, "frame": frame} if isinstance(p, dict) and "frame" not in p else p for p in items
        ]
        return {**data, "primitives": inherited}

    @field_validator("metadata")
    @classmethod
    def _finite_metadata(cls, value: dict[str, Any] | None) -> dict[str, Any] | None:
        if value is not None:
            where = _first_non_finite(value, "")
            if where is not None:
                raise PydanticCustomError(
                    "metadata_non_finite",
                    "{where}: numbers must be finite (this one overflows a 64-bit float)",
                    {"where": where.lstrip("/")},
                )
        return value

    @classmethod
    def of(cls, primitives: list[Primitive], **fields: Any) -> CommandFile:
        """Wrap already validated primitives in an envelope (``version`` ``"1"``)."""
        return cls.model_validate({"version": "1", "primitives": primitives, **fields})

    def to_json(self) -> dict[str, Any]:
        """The command file as JSON-ready data in the envelope form, without nulls."""
        return self.model_dump(mode="json", exclude_none=True)
