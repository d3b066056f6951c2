"""Approach templates (the VR expert-capture paper's posture policy).

A bank of 8 approach directions on the reachable hemisphere facing the plant: the
plant-wall normal (+x) tilted by ``tilt_deg`` towards each of 8 compass sides in the
wall plane (up, up-left, left, ...). The tool following template ``s`` starts at
``target - L d`` and so enters from the side opposite ``s``.

The dominant occlusion is the leaf region with the most green pixels (the paper's leaf
HSV rule) in front of the target within a window around it; the 3D centroid of its
back-projected pixels, relative to the target and projected on the wall plane, gives
the side the leaf lies on. The template whose tilt points towards the leaf is chosen:
the tool then enters from the opposite side (its two neighbours are tried next).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import LEAF_BAND, components, refine, to_hsv

Array = NDArray[np.float64]

#: Compass names of the 8 templates, by the side the tilt points to (world y-z plane,
#: seen from the robot: left = +y, up = +z).
SIDES: tuple[str, ...] = (
    "up",
    "up_left",
    "left",
    "down_left",
    "down",
    "down_right",
    "right",
    "up_right",
)


@dataclass(frozen=True)
class TemplateSettings:
    """Template bank and occlusion window.

    Attributes:
        tilt_deg: Tilt of each template from the wall normal [deg].
        window_m: Half size of the window around the target in which leaf pixels
            count, in metres at the target's depth [m].
        front_margin_m: A leaf pixel counts when nearer than the target by this [m].
        min_leaf_px: Fewer occluding leaf pixels than this: no dominant occlusion.
        tries: Templates tried, best aligned first (the opposite one and its two
            neighbours), before falling back to the candidate ranking.
    """

    tilt_deg: float = 45.0
    window_m: float = 0.10
    front_margin_m: float = 0.01
    min_leaf_px: int = 150
    tries: int = 3


def template_bank(tilt_deg: float = 45.0) -> list[tuple[str, Array, Array]]:
    """The 8 templates: (side name, unit side vector in the wall plane, direction)."""
    out = []
    t = np.radians(tilt_deg)
    for k, name in enumerate(SIDES):
        phi = np.radians(45.0 * k)
        side = np.array([0.0, np.sin(phi), np.cos(phi)])  # up (k=0), then towards +y
        d = np.cos(t) * np.array([1.0, 0.0, 0.0]) + np.sin(t) * side
        out.append((name, side, d / np.linalg.norm(d)))
    return out


@dataclass(frozen=True)
class Occlusion:
    """The dominant occluding leaf region near a target.

    Attributes:
        pixels: Its occluding leaf pixels (in the window, in front of the target).
        side: Unit direction from the target to the region's centroid in the wall
            plane (world, x = 0), or None when there is no dominant occlusion.
        centroid_px: The region's centroid (u, v) [px], or None.
    """

    pixels: int
    side: tuple[float, float, float] | None
    centroid_px: tuple[float, float] | None


def dominant_occlusion(
    obs: Observation, target: Array, settings: TemplateSettings | None = None
) -> Occlusion:
    """The leaf component with the most green pixels in front of ``target`` near it."""
    s = settings or TemplateSettings()
    u, v, z = obs.world_to_pixel(np.asarray(target, dtype=float))
    k = obs.intrinsics
    half = int(round(s.window_m * 0.5 * (k.fx + k.fy) / max(z, 1e-3)))
    u0, u1 = max(0, int(u) - half), min(k.width, int(u) + half + 1)
    v0, v1 = max(0, int(v) - half), min(k.height, int(v) + half + 1)
    if u0 >= u1 or v0 >= v1:
        return Occlusion(0, None, None)
    hsv = to_hsv(obs.rgb[v0:v1, u0:u1])
    depth = obs.depth[v0:v1, u0:u1]
    leaf = refine(LEAF_BAND.mask(hsv), 3, 5) & (depth > 0) & (depth < z - s.front_margin_m)
    labels, blobs = components(leaf, 1)
    if not blobs or blobs[0].area < s.min_leaf_px:
        return Occlusion(blobs[0].area if blobs else 0, None, None)
    b = blobs[0]
    cu, cv = b.centroid[0] + u0, b.centroid[1] + v0
    # The region's 3D centroid (back-projected pixels) relative to the target, on the
    # wall plane (x = 0): the side the leaf lies on, as the tool sees it.
    vs, us = np.nonzero(labels == b.label)
    zz = depth[vs, us].astype(float)
    p_cam = np.column_stack([(us + u0 - k.cx) * zz / k.fx, (vs + v0 - k.cy) * zz / k.fy, zz])
    pts = p_cam @ obs.cam_to_world[:3, :3].T + obs.cam_to_world[:3, 3]
    w = pts.mean(axis=0) - np.asarray(target, dtype=float)
    w[0] = 0.0
    n = np.linalg.norm(w)
    side = None if n < 1e-9 else tuple(float(c) for c in w / n)
    return Occlusion(int(b.area), side, (float(cu), float(cv)))


def choose_template(
    occlusion: Occlusion, settings: TemplateSettings | None = None
) -> list[tuple[str, Array]]:
    """Templates tilted towards the occlusion (entering opposite it), best first.

    Returns the ``settings.tries`` templates best aligned with the occlusion's side
    (the one opposite the leaf, then its neighbours), or [] without an occlusion.
    """
    if occlusion.side is None:
        return []
    s = settings or TemplateSettings()
    side = np.array(occlusion.side)
    bank = sorted(template_bank(s.tilt_deg), key=lambda t: -float(t[1] @ side))
    return [(name, d) for name, _, d in bank[: s.tries]]


def template_evidence(occlusion: Occlusion, choice: list[tuple[str, Array]]) -> dict[str, Any]:
    """JSON-able evidence of the template choice."""
    return {
        "leaf_px": occlusion.pixels,
        "occlusion_side": occlusion.side,
        "occlusion_centroid_px": occlusion.centroid_px,
        "tried": [name for name, _ in choice],
    }
