"""Leaf grasp point as the argmax of a score over the leaf mask (the paper's Eq. 4).

The paper takes p* = argmax_{p in M_leaf} A(p), with A the VLM's attention map. The
colour perceiver has no attention map; its stand-in A is a weighted sum of three
terms, each in [0, 1]:

- nearness to the hidden region (the hand should pull the part that hides the cut
  point): exp(-max(0, |p - c| - r) / sigma), c and r the hidden region's centre and
  radius;
- distance from the leaf's attachment (petiole): a grasp far from the hinge lifts the
  leaf with less force and more clearance: min(1, |p - a| / L);
- room for the hand: the distance transform of the leaf mask, min(1, D(p) / R), so the
  fingers close on leaf, not on its edge.
Pixels with less than ``min_room_px`` of leaf around them are left out when any
other pixel qualifies. The argmax may be restricted to candidate pixels (the colour
perceiver passes those on the leaf's midrib, where a pinch holds the leaf best).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class GraspScoreWeights:
    """Weights and scales of the Eq. 4 stand-in.

    Attributes:
        near: Weight of nearness to the hidden region.
        attach: Weight of distance from the attachment.
        room: Weight of room for the hand.
        sigma_px: Fall-off of nearness beyond the hidden region's radius in [px].
        attach_px: Distance from the attachment that scores full marks in [px].
        room_px: Distance transform that scores full marks in [px].
        min_room_px: Pixels closer than this to the leaf's edge are avoided in [px].
    """

    near: float = 1.0
    attach: float = 0.5
    room: float = 1.0
    sigma_px: float = 25.0
    attach_px: float = 60.0
    room_px: float = 8.0
    min_room_px: float = 3.0

    def __post_init__(self) -> None:
        for name in ("near", "attach", "room", "min_room_px"):
            if getattr(self, name) < 0:
                raise ValueError(f"GraspScoreWeights.{name} must be >= 0")
        for name in ("sigma_px", "attach_px", "room_px"):
            if getattr(self, name) <= 0:
                raise ValueError(f"GraspScoreWeights.{name} must be > 0")


@dataclass(frozen=True)
class GraspScore:
    """The score map and its argmax.

    Attributes:
        pixel: (u, v) of the best pixel in [px].
        score: Its score.
        room_px: Its distance to the leaf's edge in [px].
        score_map: Score per pixel (float32, -1 outside the leaf mask).
    """

    pixel: tuple[int, int]
    score: float
    room_px: float
    score_map: NDArray[np.float32]


def leaf_grasp_score(
    leaf_mask: NDArray[np.bool_],
    hidden_center: tuple[float, float],
    hidden_radius_px: float,
    attachment: tuple[float, float] | None,
    weights: GraspScoreWeights | None = None,
    candidates: NDArray[np.bool_] | None = None,
) -> GraspScore:
    """Score every leaf pixel and take the argmax (Eq. 4).

    Args:
        leaf_mask: Mask of the occluding leaf.
        hidden_center: (u, v) of the hidden region's centre in [px].
        hidden_radius_px: Radius of the hidden region in [px].
        attachment: (u, v) of the leaf's attachment in [px], None if unknown.
        weights: Weights and scales; defaults when None.
        candidates: If given, the argmax is taken over the leaf pixels in it (e.g. those
            on the midrib), over the whole leaf when none of them is on the leaf.

    Raises:
        ValueError: The leaf mask is empty.
    """
    w = weights or GraspScoreWeights()
    if not leaf_mask.any():
        raise ValueError("leaf_grasp_score: the leaf mask is empty")
    h, wd = leaf_mask.shape
    # Pixel coordinates as a row and a column, broadcast (no full-size grids).
    vv = np.arange(h, dtype=np.float32)[:, None]
    uu = np.arange(wd, dtype=np.float32)[None, :]
    dist = cv2.distanceTransform(leaf_mask.astype(np.uint8), cv2.DIST_L2, 5)
    d_hidden = np.hypot(uu - hidden_center[0], vv - hidden_center[1])
    near = np.exp(-np.maximum(0.0, d_hidden - hidden_radius_px) / w.sigma_px)
    room = np.minimum(1.0, dist / w.room_px)
    score = w.near * near + w.room * room
    if attachment is not None:
        d_att = np.hypot(uu - attachment[0], vv - attachment[1])
        score = score + w.attach * np.minimum(1.0, d_att / w.attach_px)
    allowed = leaf_mask & (dist >= w.min_room_px)
    if candidates is not None:
        # On the candidates, with room where some has it; else the whole leaf.
        on = leaf_mask & candidates
        allowed = (allowed & candidates) if (allowed & candidates).any() else on
    if not allowed.any():
        allowed = leaf_mask & (dist >= w.min_room_px)
    if not allowed.any():
        allowed = leaf_mask
    score_map = np.where(allowed, score, -1.0).astype(np.float32)
    idx = int(np.argmax(score_map))
    v, u = divmod(idx, wd)
    return GraspScore((u, v), float(score_map[v, u]), float(dist[v, u]), score_map)
