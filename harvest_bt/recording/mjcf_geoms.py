"""MuJoCo geoms as Rerun primitives (Rerun has no MJCF loader).

Works on any compiled :class:`mujoco.MjModel`. Each body becomes the entity
``world/bodies/<body name>`` holding its world pose; each of its geoms becomes a child
entity holding the geom's local pose (static) and one Rerun archetype:

=============  ==========================================================
MuJoCo geom    Rerun archetype
=============  ==========================================================
plane          ``Boxes3D`` (thin; an infinite plane is drawn 10 m wide)
sphere         ``Ellipsoids3D`` (equal half sizes)
ellipsoid      ``Ellipsoids3D``
capsule        ``Capsules3D`` (shifted: Rerun's starts at the origin)
cylinder       ``Cylinders3D``
box            ``Boxes3D``
mesh           ``Mesh3D`` from ``mesh_vert`` / ``mesh_face``
hfield, sdf    skipped (counted in :class:`ModelLayout.skipped`)
=============  ==========================================================

Only visual geoms are drawn: geoms in groups 0-2 (the groups MuJoCo's viewer shows by
default). A body whose geoms are all in hidden groups (3-5, e.g. collision-only
bodies) is drawn from those instead, so nothing vanishes. Fully transparent geoms are
skipped. Colours come from ``geom_rgba``, or from the material's ``mat_rgba`` when the
geom keeps MuJoCo's default grey.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
import rerun as rr
from numpy.typing import NDArray

from harvest_bt.recording.entities import body_path, part

_G = mujoco.mjtGeom
_DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0])
_INFINITE_PLANE_HALF_M = 5.0
_PLANE_HALF_THICKNESS_M = 0.0005
#: Geom groups MuJoCo's viewer shows by default (visual geoms).
VISIBLE_GROUPS: frozenset[int] = frozenset({0, 1, 2})


@dataclass(frozen=True)
class ModelLayout:
    """Which bodies of a model the recorder draws and which of them move.

    Attributes:
        body_paths: Entity path per body id (``world/bodies/<name>``).
        moving: Ids of bodies not welded to the world (or mocap): posed over time.
        static: Ids of bodies welded to the world: posed once, statically.
        geoms_by_type: Number of geoms drawn per MuJoCo geom type name.
        skipped: Names of geoms that have no Rerun counterpart (hfield, sdf).
    """

    body_paths: tuple[str, ...]
    moving: NDArray[np.int64]
    static: NDArray[np.int64]
    geoms_by_type: dict[str, int] = field(default_factory=dict)
    skipped: tuple[str, ...] = ()


def body_name(model: mujoco.MjModel, body_id: int) -> str:
    """Name of a body, or ``body<id>`` when it has none."""
    return model.body(body_id).name or f"body{body_id}"


def geom_name(model: mujoco.MjModel, geom_id: int) -> str:
    """Name of a geom, or ``geom<id>`` when it has none."""
    return model.geom(geom_id).name or f"geom{geom_id}"


def model_layout(model: mujoco.MjModel) -> ModelLayout:
    """Entity paths of every body and the split into moving and static bodies."""
    paths = tuple(body_path(body_name(model, b)) for b in range(model.nbody))
    moving = np.array(
        [
            b
            for b in range(1, model.nbody)
            if model.body_weldid[b] != 0 or model.body_mocapid[b] >= 0
        ],
        dtype=np.int64,
    )
    static = np.array(
        [b for b in range(model.nbody) if b not in set(moving.tolist())], dtype=np.int64
    )
    return ModelLayout(body_paths=paths, moving=moving, static=static)


def drawn_geoms(model: mujoco.MjModel) -> list[int]:
    """Ids of the geoms to draw: visual groups, else a body's hidden geoms; opaque-ish."""
    by_body: dict[int, list[int]] = {}
    for g in range(model.ngeom):
        by_body.setdefault(int(model.geom_bodyid[g]), []).append(g)
    chosen: list[int] = []
    for geoms in by_body.values():
        visual = [g for g in geoms if int(model.geom_group[g]) in VISIBLE_GROUPS]
        for g in visual or geoms:
            if _rgba(model, g)[3] > 0.0:
                chosen.append(g)
    return sorted(chosen)


def geom_archetypes(
    model: mujoco.MjModel,
) -> Iterator[tuple[int, str, Any | None]]:
    """Yield ``(geom id, entity path, archetype or None)`` for each drawn geom.

    The geom entity is named after the geom, less its body's name where the geom name
    starts with it (``plant0/truss0/fruit1`` under ``plant0/truss0`` is ``fruit1``).

    The archetype is expressed in the geom's own frame; the caller logs the geom's
    local pose (``geom_pos``, ``geom_quat``) on the same entity. None means the geom
    type has no Rerun counterpart.
    """
    for g in drawn_geoms(model):
        body = body_name(model, int(model.geom_bodyid[g]))
        name = geom_name(model, g)
        if name.startswith(body + "/") and len(name) > len(body) + 1:
            name = name[len(body) + 1 :]  # plant0/stem/geom under plant0/stem -> geom
        path = f"{body_path(body)}/{part(name)}"
        yield g, path, _archetype(model, g)


def local_pose(model: mujoco.MjModel, geom_id: int) -> rr.Transform3D:
    """The geom's pose in its body's frame."""
    return rr.Transform3D(
        translation=model.geom_pos[geom_id].astype(np.float32),
        quaternion=rr.Quaternion(xyzw=wxyz_to_xyzw(model.geom_quat[geom_id])),
    )


def wxyz_to_xyzw(q: NDArray[np.float64]) -> NDArray[np.float32]:
    """MuJoCo quaternion (w, x, y, z) to Rerun order (x, y, z, w)."""
    return np.array([q[1], q[2], q[3], q[0]], dtype=np.float32)


def _rgba(model: mujoco.MjModel, g: int) -> NDArray[np.float64]:
    rgba = np.asarray(model.geom_rgba[g], dtype=float)
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.allclose(rgba, _DEFAULT_RGBA):
        rgba = np.asarray(model.mat_rgba[mat], dtype=float)
    return rgba


def _color(model: mujoco.MjModel, g: int) -> NDArray[np.uint8]:
    return np.clip(np.round(_rgba(model, g) * 255.0), 0, 255).astype(np.uint8)


def _archetype(model: mujoco.MjModel, g: int) -> Any | None:
    kind = int(model.geom_type[g])
    size = np.asarray(model.geom_size[g], dtype=np.float32)
    color = _color(model, g)
    solid = rr.components.FillMode.Solid
    label = geom_name(model, g)
    if kind == _G.mjGEOM_BOX:
        return rr.Boxes3D(
            half_sizes=[size], colors=[color], fill_mode=solid, labels=[label], show_labels=False
        )
    if kind == _G.mjGEOM_SPHERE:
        r = float(size[0])
        return rr.Ellipsoids3D(
            half_sizes=[[r, r, r]],
            colors=[color],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    if kind == _G.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(
            half_sizes=[size], colors=[color], fill_mode=solid, labels=[label], show_labels=False
        )
    if kind == _G.mjGEOM_CAPSULE:
        radius, half = float(size[0]), float(size[1])
        return rr.Capsules3D(
            lengths=[2.0 * half],
            radii=[radius],
            translations=[[0, 0, -half]],
            colors=[color],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    if kind == _G.mjGEOM_CYLINDER:
        return rr.Cylinders3D(
            lengths=[2.0 * float(size[1])],
            radii=[float(size[0])],
            colors=[color],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    if kind == _G.mjGEOM_PLANE:
        hx = float(size[0]) or _INFINITE_PLANE_HALF_M
        hy = float(size[1]) or _INFINITE_PLANE_HALF_M
        return rr.Boxes3D(
            half_sizes=[[hx, hy, _PLANE_HALF_THICKNESS_M]],
            centers=[[0, 0, -_PLANE_HALF_THICKNESS_M]],
            colors=[color],
            fill_mode=solid,
            labels=[label],
            show_labels=False,
        )
    if kind == _G.mjGEOM_MESH:
        mesh = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        f0, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        return rr.Mesh3D(
            vertex_positions=np.asarray(model.mesh_vert[v0 : v0 + nv], dtype=np.float32),
            triangle_indices=np.asarray(model.mesh_face[f0 : f0 + nf], dtype=np.uint32),
            albedo_factor=color,
        )
    return None
