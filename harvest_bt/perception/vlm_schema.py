"""The JSON answers a VLM must reply with: pydantic models and their published schemas.

Each question has one reply model; its JSON Schema goes to the server as
``response_format = {"type": "json_schema", "json_schema": {...}}`` (OpenAI's
structured-output form) and every reply is validated against the model.
Coordinates are pixels of the *target* panel (the right-most image of the composite),
origin top-left, u to the right, v down.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

Question = Literal["occlusion", "leaf_grasp_point", "cut_point"]
QUESTIONS: tuple[str, ...] = ("occlusion", "leaf_grasp_point", "cut_point")


class OcclusionReply(BaseModel):
    """Q1 reply: is the target truss's cut point hidden by leaves."""

    model_config = ConfigDict(extra="forbid")
    occluded: bool = Field(description="True if leaves hide the peduncle cut point.")
    ratio: float = Field(ge=0.0, le=1.0, description="Hidden share of the cut-point region.")
    explanation: str = Field(max_length=400, description="One sentence on what you saw.")


class PointReply(BaseModel):
    """Q2/Q3 reply: a pixel of the target panel."""

    model_config = ConfigDict(extra="forbid")
    u: float = Field(ge=0.0, description="Column in pixels of the target image.")
    v: float = Field(ge=0.0, description="Row in pixels of the target image.")
    explanation: str = Field(max_length=400, description="One sentence on what you chose.")


REPLY_MODELS: dict[str, type[BaseModel]] = {
    "occlusion": OcclusionReply,
    "leaf_grasp_point": PointReply,
    "cut_point": PointReply,
}


def answer_schema(question: str) -> dict[str, Any]:
    """The published JSON Schema of a question's reply.

    Raises:
        ValueError: Unknown question; the message lists the valid ones.
    """
    if question not in REPLY_MODELS:
        raise ValueError(f"unknown VLM question '{question}'. Valid: {list(QUESTIONS)}")
    return REPLY_MODELS[question].model_json_schema()


def response_format(question: str) -> dict[str, Any]:
    """The chat-completions ``response_format`` asking for that schema (strict)."""
    return {
        "type": "json_schema",
        "json_schema": {
            "name": f"harvest_bt_{question}",
            "schema": answer_schema(question),
            "strict": True,
        },
    }
