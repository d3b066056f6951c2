"""Keep-out check: no target inside a rigid part of the scene, before anything moves.

The semantic checks (:func:`primitives.validation.check_semantics`) know the robot
only through its profile: workspace boxes (which already leave out the torso, the
base and the head: they lie behind x = 0.15 m or below z = 0.55 m), tool ranges,
speed caps. A target can still lie inside a plant's stem, the trellis or the bin's
walls, which only the scene knows. :func:`check_keepout` rejects, per primitive, a
``target`` strictly inside a collision geom of

- a rigid scene part (a body welded to the world: stems, trellis, bin, floor), or
- the robot's base, torso or head (not the arms: they move), where they stand now,
  shifted along the rail by the file's ``move_base`` primitives.

Leaves and trusses are not keep-out: grasping a leaf and cutting a peduncle target
them on purpose.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import mujoco
import numpy as np

from primitives.executor.geometry import point_geom_distance
from primitives.issues import Issue
from primitives.models import CommandFile, Primitive
from primitives.profile import RobotProfile

__all__ = ["check_keepout", "keepout_geoms", "keepout_issues_for_file"]

_ARM_PREFIXES = ("left/", "right/")


def _is_collision(model: mujoco.MjModel, g: int) -> bool:
    return bool(model.geom_contype[g] or model.geom_conaffinity[g])


def _robot_trunk_bodies(model: mujoco.MjModel) -> set[int]:
    """The robot's bodies under ``base`` that are not part of an arm."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    if base < 0:
        return set()
    out = set()
    for b in range(model.nbody):
        name = model.body(b).name
        c = b
        while c > 0 and c != base:
            c = int(model.body_parentid[c])
        if c == base and not name.startswith(_ARM_PREFIXES):
            out.add(b)
    return out


def keepout_geoms(model: mujoco.MjModel) -> tuple[list[int], list[int]]:
    """Collision geoms no target may lie inside: (rigid scene parts, robot trunk)."""
    trunk = _robot_trunk_bodies(model)
    rigid, robot = [], []
    for g in range(model.ngeom):
        if not _is_collision(model, g):
            continue
        b = int(model.geom_bodyid[g])
        if b in trunk:
            robot.append(g)
        elif model.body_weldid[b] == 0 and model.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE:
            rigid.append(g)
    return rigid, robot


def _geom_label(model: mujoco.MjModel, g: int) -> str:
    name = model.geom(g).name
    return name or f"geom {g} of body '{model.body(int(model.geom_bodyid[g])).name}'"


def check_keepout(
    primitives: Sequence[Primitive] | CommandFile,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    *,
    paths: Sequence[str] | None = None,
    base_offset: float = 0.0,
    profile: RobotProfile | None = None,
) -> list[Issue]:
    """Targets strictly inside a rigid scene part or the robot's trunk.

    Args:
        primitives: Validated primitives, or a command file.
        model: The scene's model.
        data: Its data, at the pose the file starts from (``mj_forward`` done).
        paths: JSON path of each primitive; default ``primitives/i``.
        base_offset: Rail position of the base now [m] (``base``-frame targets).
        profile: Robot profile (for ``move_base`` targets); default ``default()``.

    Returns:
        One issue per target inside a keep-out geom, in file order.
    """
    from primitives.validation import rail_position_of

    items = primitives.primitives if isinstance(primitives, CommandFile) else list(primitives)
    where = list(paths) if paths is not None else [f"primitives/{i}" for i in range(len(items))]
    prof = profile or RobotProfile.default()
    rigid, robot = keepout_geoms(model)
    rail0 = rail = float(base_offset)
    issues: list[Issue] = []
    for path, p in zip(where, items, strict=True):
        if p.action == "move_base":
            rail = rail_position_of(p, prof, rail)
            continue
        target = getattr(p, "target", None)
        if target is None:
            continue
        point = np.asarray(target, dtype=float)
        if getattr(p, "frame", "world") == "base":
            point = point + np.array([0.0, rail, 0.0])
        hits = [g for g in rigid if point_geom_distance(model, data, g, point) < 0.0]
        # The trunk moves with the base: check the point relative to where it stands now.
        shifted = point - np.array([0.0, rail - rail0, 0.0])
        hits += [g for g in robot if point_geom_distance(model, data, g, shifted) < 0.0]
        for g in hits:
            part = "the robot's body" if g in robot else "a rigid part of the scene"
            shown = "[" + ", ".join(f"{c:.3f}" for c in point) + "]"
            issues.append(
                Issue(
                    f"{path}/target" if path else "target",
                    f"{shown} (world) is inside {part}: geom '{_geom_label(model, g)}'",
                )
            )
    return issues


def keepout_issues_for_file(
    path: str | os.PathLike[str],
    command_file: CommandFile,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    base_offset: float = 0.0,
) -> list[Issue]:
    """:func:`check_keepout` with the JSON paths of the file's own form.

    Args:
        path: The command file (read again for its form: object, array or envelope).
        command_file: The file, already validated.
        model: The scene's model.
        data: Its data.
        base_offset: Rail position of the base [m].
    """
    from primitives.loader import read_json
    from primitives.validation import primitive_paths, shape_of

    paths = primitive_paths(shape_of(read_json(path)), len(command_file.primitives))
    return check_keepout(command_file, model, data, paths=paths, base_offset=base_offset)
