"""Distances from a point to MuJoCo geoms and bodies, read from the simulation state.

Used by the physical gating of grasps and cuts: the executor is the physics, so it
may read where the bodies really are (it never reads a ground-truth manifest).
"""

from __future__ import annotations

import mujoco
import numpy as np

_G = mujoco.mjtGeom


def point_geom_distance(
    model: mujoco.MjModel, data: mujoco.MjData, geom: int, point: np.ndarray
) -> float:
    """Signed distance from ``point`` [m] (world) to the surface of geom ``geom`` [m].

    Exact for spheres, capsules, boxes and cylinders; ellipsoids use the first-order
    distance to their level set (exact on the surface, good within a few cm);
    meshes and other types use their bounding box. Negative inside.
    """
    pos = data.geom_xpos[geom]
    rot = data.geom_xmat[geom].reshape(3, 3)
    p = rot.T @ (np.asarray(point, dtype=float) - pos)  # point in the geom's frame
    size = model.geom_size[geom]
    t = int(model.geom_type[geom])
    if t == _G.mjGEOM_SPHERE:
        return float(np.linalg.norm(p) - size[0])
    if t == _G.mjGEOM_CAPSULE:
        z = np.clip(p[2], -size[1], size[1])
        return float(np.linalg.norm(p - np.array([0.0, 0.0, z])) - size[0])
    if t == _G.mjGEOM_CYLINDER:
        r = float(np.hypot(p[0], p[1]))
        dr = r - size[0]
        dz = abs(p[2]) - size[1]
        outside = np.hypot(max(dr, 0.0), max(dz, 0.0))
        return float(outside + min(max(dr, dz), 0.0))
    if t == _G.mjGEOM_ELLIPSOID:
        # First-order distance to the level set k(p) = |p / size| = 1: (k - 1) / |grad k|.
        s = size[:3]
        k = float(np.linalg.norm(p / s))
        grad = float(np.linalg.norm(p / (s * s)))
        if k < 1e-12 or grad < 1e-12:
            return -float(np.min(s))
        return (k - 1.0) * k / grad
    if t == _G.mjGEOM_PLANE:
        return float(p[2])
    if t == _G.mjGEOM_BOX:
        half = size[:3]
    else:
        aabb = model.geom_aabb[geom]  # center (3), half sizes (3) in the geom frame
        p = p - aabb[:3]
        half = aabb[3:]
    q = np.abs(p) - half
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(float(np.max(q)), 0.0))


def body_geoms(model: mujoco.MjModel, body: int, collision_only: bool = False) -> list[int]:
    """Geom ids of ``body`` (optionally only those that collide)."""
    start = int(model.body_geomadr[body])
    n = int(model.body_geomnum[body])
    ids = list(range(start, start + n)) if start >= 0 else []
    if collision_only:
        ids = [g for g in ids if model.geom_contype[g] or model.geom_conaffinity[g]]
    return ids


def point_body_distance(
    model: mujoco.MjModel, data: mujoco.MjData, body: int, point: np.ndarray
) -> tuple[float, int]:
    """Smallest distance from ``point`` to any geom of ``body`` [m], and that geom's id.

    Returns ``(inf, -1)`` for a body without geoms.
    """
    best, best_g = float("inf"), -1
    for g in body_geoms(model, body):
        d = point_geom_distance(model, data, g, point)
        if d < best:
            best, best_g = d, g
    return best, best_g
