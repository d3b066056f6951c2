"""The prompts of the three CoPickVLM questions, after the paper's prompt design.

Each prompt states the robot's task, explains the composite (three solved references
left of the target), asks one question and fixes the JSON reply.
"""

from __future__ import annotations

from typing import Any

SYSTEM = (
    "You are the vision module of a dual-arm tomato-harvesting robot in a greenhouse. "
    "The right arm can grasp and lift a leaf; the left arm cuts a truss at its peduncle "
    "(the short stalk joining the truss to the main stem) and holds it. Answer only "
    "with JSON that matches the given schema."
)

_LAYOUT = (
    "The image holds {n} panels side by side. The first three, labelled REF 1 to REF 3, "
    "are solved examples: the target truss is boxed in yellow and the correct answer is "
    "marked. The right-most panel, labelled TARGET, is the current camera view "
    "({w}x{h} pixels); the truss to consider is boxed in yellow (box u0={u0}, v0={v0}, "
    "u1={u1}, v1={v1}). Give every pixel coordinate in the TARGET panel's own frame: "
    "origin at its top-left corner, u to the right, v down."
)

QUESTION_TEXT = {
    "occlusion": (
        "Question: is the cut point of the boxed truss (on its peduncle, above the "
        "fruits) hidden by leaves that lie in front of it? Reply occluded=true if a leaf "
        "covers the cut point, and estimate the hidden share of the cut-point region as "
        "ratio between 0 and 1."
    ),
    "leaf_grasp_point": (
        "Question: the cut point of the boxed truss is hidden by a leaf. Where should "
        "the robot hand pinch that leaf so that lifting it reveals the cut point? Choose "
        "a point well inside the occluding leaf, near the part that hides the cut point "
        "and away from where the leaf joins the stem. Reply with its pixel (u, v)."
    ),
    "cut_point": (
        "Question: where should the cutter cut the peduncle of the boxed truss? Choose "
        "the point on the peduncle just above the truss, clear of fruits and leaves. "
        "Reply with its pixel (u, v)."
    ),
}


def user_text(question: str, box: tuple[int, int, int, int], size: tuple[int, int]) -> str:
    """The user prompt of one question for a target truss box and panel size.

    Raises:
        ValueError: Unknown question; the message lists the valid ones.
    """
    if question not in QUESTION_TEXT:
        raise ValueError(f"unknown VLM question '{question}'. Valid: {sorted(QUESTION_TEXT)}")
    u0, v0, u1, v1 = box
    layout = _LAYOUT.format(n=4, w=size[0], h=size[1], u0=u0, v0=v0, u1=u1, v1=v1)
    return f"{layout}\n\n{QUESTION_TEXT[question]}"


def messages(question: str, text: str, image_url: str) -> list[dict[str, Any]]:
    """Chat messages: the system prompt, then the user text and the composite image."""
    return [
        {"role": "system", "content": SYSTEM},
        {
            "role": "user",
            "content": [
                {"type": "text", "text": text},
                {"type": "image_url", "image_url": {"url": image_url}},
            ],
        },
    ]


def correction(errors: str) -> dict[str, Any]:
    """The follow-up message that sends validation errors back once."""
    return {
        "role": "user",
        "content": (
            "Your reply did not match the required JSON schema: "
            f"{errors}. Reply again with only the corrected JSON object."
        ),
    }
