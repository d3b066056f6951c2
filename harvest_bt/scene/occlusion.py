"""Measured occlusion of trusses by leaves, from segmentation renders of the head camera.

Two segmentation renders (geom id + depth per pixel) are taken from the head camera at
the robot's home pose: one with the leaves hidden (their geom group switched off) and
one with everything. For each truss:

- cut-point occlusion: the fraction of the cut-point region (a disc of radius
  :data:`CUT_REGION_RADIUS` around the peduncle cut point, facing the camera,
  projected into the image) where a leaf is seen in front of the cut point;
- fruit occlusion: ``1 - visible fruit pixels with leaves / fruit pixels without``.

This is ground truth for scoring and for the generator's difficulty classes; the
robot's perceivers never see it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from harvest_bt.scene.plant import LEAF_GROUP
from harvest_bt.scene.render import CameraRenderer

#: Radius of the cut-point region in [m].
CUT_REGION_RADIUS = 0.015
#: A leaf pixel counts as occluding when it is this much nearer than the cut point [m].
DEPTH_MARGIN = 0.003


@dataclass(frozen=True)
class OcclusionMeasure:
    """Measured occlusion of one truss.

    Attributes:
        cut_ratio: Occluded fraction of the cut-point region, 0 .. 1.
        fruit_ratio: Occluded fraction of the truss's fruit pixels, 0 .. 1.
        region_pixels: Pixels in the cut-point region.
        fruit_pixels: Fruit pixels seen without leaves.
        occluding_leaves: Leaf body names covering the region or the fruits, sorted.
        cut_pixel: (u, v) of the cut point in the image in [px].
        blocked_ratio: Fraction of the region hidden, with the leaves removed, by
            something other than the truss itself (another truss, the stem, an arm).
        blocking_bodies: Names of the bodies doing that hiding, sorted.
    """

    cut_ratio: float
    fruit_ratio: float
    region_pixels: int
    fruit_pixels: int
    occluding_leaves: tuple[str, ...]
    cut_pixel: tuple[float, float]
    blocked_ratio: float
    blocking_bodies: tuple[str, ...] = ()


def project(
    renderer: CameraRenderer, data: mujoco.MjData, point: NDArray[np.float64]
) -> tuple[float, float, float]:
    """Project a world point to (u, v, depth) [px, px, m] of the renderer's image."""
    pose = renderer.cam_to_world(data)
    p = pose[:3, :3].T @ (np.asarray(point) - pose[:3, 3])
    fx, fy, cx, cy = renderer.intrinsics()
    return fx * p[0] / p[2] + cx, fy * p[1] / p[2] + cy, float(p[2])


def measure(
    renderer: CameraRenderer,
    data: mujoco.MjData,
    cut_points: Sequence[NDArray[np.float64]],
    fruit_geoms: Sequence[Sequence[int]],
    own_bodies: Sequence[int] | None = None,
) -> list[OcclusionMeasure]:
    """Measure the occlusion of several trusses in the current state of ``data``.

    Args:
        renderer: Renderer of the head camera (any resolution).
        data: Simulation state (kinematics up to date).
        cut_points: Cut point of each truss, world frame in [m].
        fruit_geoms: Fruit geom ids of each truss.
        own_bodies: Body id of each truss (its own geoms do not block); None: no
            blocking check (``blocked_ratio`` 0).

    Returns:
        One :class:`OcclusionMeasure` per truss, in order.
    """
    model = renderer.model
    option = mujoco.MjvOption()
    option.geomgroup[LEAF_GROUP] = 0
    seg_bare, depth_bare = renderer.segmentation(data, option)
    seg, depth = renderer.segmentation(data, mujoco.MjvOption())
    is_leaf_geom = np.append(model.geom_group == LEAF_GROUP, False)
    leaf_px = is_leaf_geom[seg]  # seg == -1 indexes the trailing False
    h, w = seg.shape
    vv, uu = np.mgrid[0:h, 0:w]
    f = renderer.intrinsics()[0]
    out = []
    body_of = np.append(model.geom_bodyid, -1)
    for n, (cut, fruits) in enumerate(zip(cut_points, fruit_geoms, strict=True)):
        u, v, z = project(renderer, data, cut)
        r_px = max(f * CUT_REGION_RADIUS / z, 1.5)
        region = (uu - u) ** 2 + (vv - v) ** 2 <= r_px**2
        n_region = int(region.sum())
        covered = region & leaf_px & (depth < z - DEPTH_MARGIN)
        cut_ratio = float(covered.sum()) / n_region if n_region else 1.0
        blocked_ratio = 0.0
        blockers: tuple[str, ...] = ()
        if own_bodies is not None and n_region:
            other = (seg_bare >= 0) & (body_of[seg_bare] != own_bodies[n])
            blocked = region & other & (depth_bare < z - DEPTH_MARGIN)
            blocked_ratio = float(blocked.sum()) / n_region
            if blocked_ratio > 0.0:
                ids = np.unique(body_of[seg_bare[blocked]])
                blockers = tuple(sorted(model.body(int(b)).name for b in ids))
        fruit_ids = np.asarray(fruits)
        bare = np.isin(seg_bare, fruit_ids)
        seen = np.isin(seg, fruit_ids)
        n_fruit = int(bare.sum())
        fruit_ratio = 1.0 - float((bare & seen).sum()) / n_fruit if n_fruit else 1.0
        hiding = covered | (bare & ~seen & leaf_px)
        bodies = np.unique(model.geom_bodyid[seg[hiding]]) if hiding.any() else []
        names = tuple(sorted(model.body(int(b)).name for b in bodies))
        out.append(
            OcclusionMeasure(
                cut_ratio=cut_ratio,
                fruit_ratio=max(fruit_ratio, 0.0),
                region_pixels=n_region,
                fruit_pixels=n_fruit,
                occluding_leaves=names,
                cut_pixel=(float(u), float(v)),
                blocked_ratio=blocked_ratio,
                blocking_bodies=blockers,
            )
        )
    return out
