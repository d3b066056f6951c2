"""Primitives that close or open a tool: ``grasp``, ``release`` and ``cut_and_grip``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, Strict

from primitives.models._common import (
    APPROACH_DESCRIPTION,
    MAX_GRIP_WIDTH_M,
    TRANSIT_DESCRIPTION,
    Approach,
    GripWidth,
    NotNull,
    PrimitiveBase,
    Transit,
    Vec3,
)

#: Largest grasp force [N].
MAX_FORCE_N = 40.0

Force = Annotated[float, Strict(), Field(gt=0.0, le=MAX_FORCE_N, allow_inf_nan=False)]


class Grasp(PrimitiveBase):
    """Bring the tool to ``target`` and close it to ``grip_width``.

    Attributes:
        target: Position of the grasp point [m].
        grip_width: Opening the tool closes to [m], in [0, 0.08] (per arm: the tool's
            range in the robot profile).
        force: Optional grip force limit [N], in (0, 40].
        approach: Optional approach direction (normalised).
        closing_axis: Optional direction the tool closes along (the tool frame's x),
            e.g. the normal of a leaf pinched edge-on (normalised); made perpendicular
            to the approach.
        transit: Optional ``planned`` or ``straight`` way to the pre-grasp pose.
    """

    action: Literal["grasp"] = Field(description="Close the tool on something at 'target'.")
    target: Vec3 = Field(description="Position [x, y, z] of the grasp point [m].")
    grip_width: GripWidth = Field(
        description=f"Opening the tool closes to [m], in [0, {MAX_GRIP_WIDTH_M}] (the "
        "arm's own tool range is checked against the robot profile: right hand 0-0.08, "
        "left claws 0-0.06)."
    )
    force: Annotated[Force | None, NotNull] = Field(
        default=None,
        description=f"Grip force limit [N], in (0, {MAX_FORCE_N}]. Default: the tool's own.",
    )
    approach: Annotated[Approach | None, NotNull] = Field(
        default=None, description=APPROACH_DESCRIPTION
    )
    closing_axis: Annotated[Approach | None, NotNull] = Field(
        default=None,
        description="Direction [x, y, z] the tool's fingers close along (the tool frame's "
        "+x), e.g. the normal of a leaf pinched edge-on; any nonzero vector, normalised "
        "[1], with its component along the approach removed. Default: the executor's "
        "(the right hand closes vertically).",
    )
    transit: Annotated[Transit | None, NotNull] = Field(
        default=None, description=TRANSIT_DESCRIPTION
    )


class Release(PrimitiveBase):
    """Open the tool and let go of what it holds.

    Attributes:
        grip_width: Opening to open to [m]; default: the tool's full opening.
    """

    action: Literal["release"] = Field(description="Open the tool and let go.")
    grip_width: Annotated[GripWidth | None, NotNull] = Field(
        default=None,
        description=f"Opening to open the tool to [m], in [0, {MAX_GRIP_WIDTH_M}]. "
        "Default: the tool's full opening.",
    )


class CutAndGrip(PrimitiveBase):
    """Close blades and claws at ``target``: cut the peduncle and hold the truss.

    Attributes:
        target: Cut point on the peduncle [m].
        approach: Optional approach direction (normalised).
        grip_width: Opening the claws close to [m]; default: the tool's own.
        cut_axis: Optional direction of the peduncle at the cut point, from the stem
            towards the truss (normalised): the executor turns the blades across it
            with the claws on the truss's side and comes in perpendicular to it.
        transit: Optional ``planned`` or ``straight`` way to the pre-cut pose.
    """

    action: Literal["cut_and_grip"] = Field(
        description="Cut the peduncle at 'target' and hold the truss with the claws."
    )
    target: Vec3 = Field(description="Cut point [x, y, z] on the peduncle [m].")
    approach: Annotated[Approach | None, NotNull] = Field(
        default=None, description=APPROACH_DESCRIPTION
    )
    grip_width: Annotated[GripWidth | None, NotNull] = Field(
        default=None,
        description=f"Opening the claws close to around the peduncle [m], in "
        f"[0, {MAX_GRIP_WIDTH_M}] (left claws: 0-0.06). Default: the tool's own.",
    )
    cut_axis: Annotated[Approach | None, NotNull] = Field(
        default=None,
        description="Direction [x, y, z] of the peduncle at the cut point, from the stem "
        "towards the truss; any nonzero vector, normalised [1]. The blades close across "
        "it, the claws on the truss's side, and the tool comes in perpendicular to it "
        "(the approach, or +x, with its component along the axis removed). Default: "
        "the blades keep the claws below them.",
    )
    transit: Annotated[Transit | None, NotNull] = Field(
        default=None, description=TRANSIT_DESCRIPTION
    )
