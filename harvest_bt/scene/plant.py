"""Procedural tomato plant parts: stem, trusses, compound leaves.

The geometry of each part is sampled first as a frozen dataclass (world frame, metres)
and then added to an :class:`mujoco.MjSpec` by ``add_*`` functions, so the generator
can place, measure and resample parts before anything compiles.

Physics (see scenes/README.md):
- stem ``plant{i}/stem``: a static body (welded to the world, rigid), tied to the
  trellis wire;
- truss ``plant{i}/truss{j}``: one free rigid body (peduncle, rachis, fruits) held to
  the stem by the weld equality ``plant{i}/truss{j}/peduncle_weld``; switching the weld
  off (``data.eq_active``) detaches the truss, as a successful cut does;
- leaf ``plant{i}/leaf{k}``: leaflets on one body hinged at the petiole,
  ``plant{i}/leaf{k}/hinge`` (+q lifts the tip), with stiffness, damping and friction
  loss; its spring reference is chosen so that the sampled pose is the rest pose under
  gravity, so a lifted and released leaf springs back to where it was.
Plant parts collide with the robot and the floor/bin (bit 1) but not with each other.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

Ripeness = Literal["ripe", "turning", "unripe"]

#: Visual/HSV design colours (RGBA), documented in scenes/README.md.
STEM_RGBA = (0.36, 0.30, 0.14, 1.0)
PEDUNCLE_RGBA = (0.28, 0.36, 0.12, 1.0)
FRUIT_RGBA: dict[str, tuple[float, float, float, float]] = {
    "ripe": (0.80, 0.07, 0.05, 1.0),
    "turning": (0.92, 0.45, 0.08, 1.0),
    "unripe": (0.58, 0.72, 0.36, 1.0),
}
#: Leaf colour: HSV hue 74-84 deg, S 0.78, V 0.52 (before shading).
LEAF_HUE_DEG = (74.0, 84.0)

#: Leaf hinge parameters: stiffness [N m/rad], damping [N m s/rad], friction loss [N m],
#: armature [kg m^2], range [rad] (+ lifts the tip).
LEAF_STIFFNESS = 0.6
LEAF_DAMPING = 0.03
LEAF_FRICTIONLOSS = 0.003
LEAF_ARMATURE = 0.0005
LEAF_RANGE = (-0.6, 1.6)

STEM_RADIUS = 0.011
STEM_HEIGHT = 1.95
FRUIT_DENSITY = 950.0
LEAF_DENSITY = 700.0

# contype / conaffinity: plant parts are bit 2 and collide with bit 1 (robot, floor, bin).
PLANT_CONTYPE = 2
PLANT_CONAFFINITY = 1
#: Geom group of the leaves (nothing else uses it), so renders can hide them.
LEAF_GROUP = 1
PLANT_GROUP = 0


def _unit(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return v / np.linalg.norm(v)


def _quat_from_axes(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quaternion (w, x, y, z) of the frame whose x and y axes are given (orthonormal)."""
    z = np.cross(x, y)
    mat = np.column_stack([x, y, z]).reshape(-1)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return quat


@dataclass(frozen=True)
class TrussGeometry:
    """A sampled truss, world frame.

    Attributes:
        attach: Peduncle start on the stem in [m].
        direction: Unit peduncle direction (the cut axis).
        peduncle_length: Peduncle length in [m].
        cut_fraction: Cut point position along the peduncle, 0 (stem) .. 1.
        fruit_centres: (n, 3) fruit centres in [m].
        fruit_radii: (n,) fruit radii in [m].
        rachis: (m, 3) rachis polyline (from the peduncle end) in [m].
        ripeness: Ripeness class, sets the fruit colour.
    """

    attach: NDArray[np.float64]
    direction: NDArray[np.float64]
    peduncle_length: float
    cut_fraction: float
    fruit_centres: NDArray[np.float64]
    fruit_radii: NDArray[np.float64]
    rachis: NDArray[np.float64]
    ripeness: Ripeness

    @property
    def cut_point(self) -> NDArray[np.float64]:
        """Peduncle cut point in [m]."""
        return self.attach + self.direction * self.peduncle_length * self.cut_fraction


def sample_truss(
    rng: np.random.Generator,
    stem_xy: tuple[float, float],
    z_attach: float,
    ripeness: Ripeness,
    side: int = 0,
) -> TrussGeometry:
    """Sample a truss hanging from the stem towards the robot (-x), 4-8 fruits.

    Args:
        rng: Random generator (consumed in a fixed order).
        stem_xy: Stem position (x, y) in [m].
        z_attach: Height of the peduncle on the stem in [m].
        ripeness: Ripeness class.
        side: 0: any azimuth; +1 / -1: towards +y / -y only (trusses of one plant
            alternate so that one does not hang in front of the other).
    """
    if side == 0:
        azimuth = rng.uniform(-0.7, 0.7)  # [rad] about -x, + towards +y
    else:
        azimuth = side * rng.uniform(0.35, 0.8)
    tilt = rng.uniform(0.1, 0.35)  # [rad] below horizontal
    horiz = np.array([-np.cos(azimuth), np.sin(azimuth), 0.0])
    direction = _unit(horiz * np.cos(tilt) + np.array([0.0, 0.0, -np.sin(tilt)]))
    attach = np.array([stem_xy[0], stem_xy[1], z_attach]) + horiz * STEM_RADIUS
    peduncle_length = rng.uniform(0.06, 0.08)
    n = int(rng.integers(4, 9))
    radii = rng.uniform(0.020, 0.035, size=n)
    r_mean = float(radii.mean())
    # Rachis: from the peduncle end, bending down and away from the stem.
    beta = rng.uniform(0.5, 0.9)  # [rad] below horizontal
    w = _unit(horiz * np.cos(beta) + np.array([0.0, 0.0, -np.sin(beta)]))
    lateral = _unit(np.cross(w, np.array([0.0, 0.0, 1.0])))
    start = attach + direction * peduncle_length
    spacing = 1.3 * r_mean
    centres = []
    for k in range(n):
        along = start + w * spacing * (k + 0.6)
        side = 1.0 if k % 2 == 0 else -1.0
        centres.append(
            along + lateral * side * 0.8 * radii[k] + np.array([0.0, 0.0, -(radii[k] + 0.006)])
        )
    rachis = np.array([start, start + w * spacing * (n + 0.2)])
    return TrussGeometry(
        attach=attach,
        direction=direction,
        peduncle_length=float(peduncle_length),
        cut_fraction=0.55,
        fruit_centres=np.array(centres),
        fruit_radii=radii,
        rachis=rachis,
        ripeness=ripeness,
    )


@dataclass(frozen=True)
class LeafGeometry:
    """A sampled compound leaf at rest, world frame.

    The leaf body frame: x along the midrib (petiole to tip), y lateral (horizontal),
    z the leaf normal. The hinge sits at ``base`` about -y (so +q lifts the tip).

    Attributes:
        base: Petiole base on the stem in [m].
        x_axis: Unit midrib direction.
        y_axis: Unit lateral direction (horizontal).
        n_pairs: Leaflet pairs along the midrib.
        leaflet: Leaflet semi-axes (length, width, thickness) in [m].
        spacing: Distance between leaflet pairs along the midrib in [m].
        petiole: Bare petiole length before the first pair in [m].
        hue_deg: Leaf hue in [deg].
    """

    base: NDArray[np.float64]
    x_axis: NDArray[np.float64]
    y_axis: NDArray[np.float64]
    n_pairs: int
    leaflet: tuple[float, float, float]
    spacing: float
    petiole: float
    hue_deg: float

    @property
    def length(self) -> float:
        """Midrib length, petiole base to the tip of the terminal leaflet, in [m]."""
        return self.petiole + (self.n_pairs - 1) * self.spacing + 2.0 * self.leaflet[0]

    def point(self, s: float) -> NDArray[np.float64]:
        """World point on the midrib at arc length ``s`` in [m]."""
        return self.base + self.x_axis * s

    @property
    def normal(self) -> NDArray[np.float64]:
        """Unit leaf normal (body z)."""
        return np.cross(self.x_axis, self.y_axis)


def leaf_through(
    rng: np.random.Generator,
    base: NDArray[np.float64],
    target: NDArray[np.float64],
    fraction: float,
) -> LeafGeometry:
    """A leaf whose midrib starts at ``base`` and passes ``target`` at ``fraction`` of it.

    Args:
        rng: Random generator (consumed in a fixed order).
        base: Petiole base on the stem in [m].
        target: World point the midrib passes through in [m].
        fraction: Where along the leaf the target lies, in (0, 1).
    """
    n_pairs = int(rng.integers(3, 5))
    leaflet = (rng.uniform(0.042, 0.052), rng.uniform(0.021, 0.026), 0.0015)
    spacing = rng.uniform(0.045, 0.055)
    petiole = rng.uniform(0.04, 0.06)
    hue = rng.uniform(*LEAF_HUE_DEG)
    x_axis = _unit(target - base)
    y_axis = _unit(np.cross(np.array([0.0, 0.0, 1.0]), x_axis))
    geom = LeafGeometry(base, x_axis, y_axis, n_pairs, leaflet, spacing, petiole, hue)
    # Stretch the spacing so that the target sits at the requested fraction.
    wanted = float(np.linalg.norm(target - base)) / fraction
    scale = wanted / geom.length
    return LeafGeometry(
        base,
        x_axis,
        y_axis,
        n_pairs,
        (leaflet[0] * min(scale, 1.3), leaflet[1] * min(scale, 1.3), leaflet[2]),
        spacing * scale,
        petiole * scale,
        hue,
    )


def add_stem(spec: mujoco.MjSpec, i: int, xy: tuple[float, float]) -> mujoco.MjsBody:
    """Add the static stem body ``plant{i}/stem`` (from the floor to the trellis)."""
    body = spec.worldbody.add_body(name=f"plant{i}/stem", pos=[xy[0], xy[1], 0.0])
    body.add_geom(
        name=f"plant{i}/stem",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0.0, 0, 0, STEM_HEIGHT],
        size=[STEM_RADIUS, 0, 0],
        rgba=STEM_RGBA,
        contype=PLANT_CONTYPE,
        conaffinity=PLANT_CONAFFINITY,
        group=PLANT_GROUP,
    )
    return body


def add_truss(spec: mujoco.MjSpec, i: int, j: int, stem: mujoco.MjsBody, g: TrussGeometry) -> None:
    """Add the free truss body ``plant{i}/truss{j}`` and its peduncle weld to the stem."""
    name = f"plant{i}/truss{j}"
    body = spec.worldbody.add_body(name=name, pos=g.attach.tolist())
    body.add_freejoint(name=f"{name}/free")
    common = {"contype": PLANT_CONTYPE, "conaffinity": PLANT_CONAFFINITY, "group": PLANT_GROUP}
    end = g.direction * g.peduncle_length
    body.add_geom(
        name=f"{name}/peduncle",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0, *end],
        size=[0.004, 0, 0],
        rgba=PEDUNCLE_RGBA,
        density=600,
        **common,
    )
    r0, r1 = g.rachis - g.attach
    body.add_geom(
        name=f"{name}/rachis",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[*r0, *r1],
        size=[0.0035, 0, 0],
        rgba=PEDUNCLE_RGBA,
        density=600,
        **common,
    )
    for k, (centre, radius) in enumerate(zip(g.fruit_centres, g.fruit_radii, strict=True)):
        c = centre - g.attach
        body.add_geom(
            name=f"{name}/fruit{k}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            pos=c.tolist(),
            size=[radius, 0, 0],
            rgba=FRUIT_RGBA[g.ripeness],
            density=FRUIT_DENSITY,
            **common,
        )
        # Calyx: a small dark-green cap on top of the fruit.
        body.add_geom(
            name=f"{name}/calyx{k}",
            type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
            pos=(c + np.array([0, 0, radius * 0.92])).tolist(),
            size=[radius * 0.45, radius * 0.45, radius * 0.12],
            rgba=PEDUNCLE_RGBA,
            density=600,
            contype=0,
            conaffinity=0,
            group=PLANT_GROUP,
        )
    spec.add_equality(
        name=f"{name}/peduncle_weld",
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=stem.name,
        name2=name,
        solref=[0.01, 1.0],
        # Anchor 0 and relpose quat 0: hold the compile-time pose. MjSpec's default
        # weld data has anchor (0, 1, 0), which pulls the truss 1 m away (it fell).
        data=[0.0] * 10 + [1.0, 0.0],
    )


def _leaflets(g: LeafGeometry) -> list[tuple[NDArray[np.float64], float]]:
    """Leaflet centres (body frame) and their yaw about the leaf normal [rad]."""
    a = g.leaflet[0]
    theta = 0.95  # [rad] between a side leaflet and the midrib
    out = []
    for m in range(g.n_pairs):
        s = g.petiole + m * g.spacing
        for side in (1.0, -1.0):
            centre = np.array([s + 0.85 * a * np.cos(theta), side * 0.85 * a * np.sin(theta), 0.0])
            out.append((centre, side * theta))
    s_end = g.petiole + (g.n_pairs - 1) * g.spacing
    out.append((np.array([s_end + a, 0.0, 0.0]), 0.0))
    return out


def leaf_inertia(g: LeafGeometry) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Mass [kg], body-frame centre of mass [m] and diagonal inertia [kg m^2] of a leaf."""
    a, b, c = g.leaflet
    m_leaflet = LEAF_DENSITY * 4.0 / 3.0 * np.pi * a * b * c
    points = [p for p, _ in _leaflets(g)]
    masses = [m_leaflet] * len(points)
    mass = float(sum(masses))
    com = sum(m * p for m, p in zip(masses, points, strict=True)) / mass
    inertia = np.full(3, 1e-6)
    for m, p in zip(masses, points, strict=True):
        d = p - com
        inertia += m * (np.dot(d, d) - d * d) + m * a * a / 5.0
    return mass, com, inertia


def add_leaf(spec: mujoco.MjSpec, stem: mujoco.MjsBody, i: int, k: int, g: LeafGeometry) -> None:
    """Add the hinged compound leaf ``plant{i}/leaf{k}`` to the stem body."""
    name = f"plant{i}/leaf{k}"
    stem_pos = np.asarray(stem.pos)
    quat = _quat_from_axes(g.x_axis, g.y_axis)
    mass, com, inertia = leaf_inertia(g)
    body = stem.add_body(name=name, pos=(g.base - stem_pos).tolist(), quat=quat.tolist())
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com.tolist()
    body.inertia = inertia.tolist()
    # Spring reference so that the sampled pose is the rest pose under gravity.
    axis_world = -g.y_axis
    com_world = np.column_stack([g.x_axis, g.y_axis, g.normal]) @ com
    torque = float(np.dot(np.cross(com_world, np.array([0.0, 0.0, -9.81 * mass])), axis_world))
    joint = body.add_joint(
        name=f"{name}/hinge",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0, -1, 0],
        range=list(LEAF_RANGE),
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        armature=LEAF_ARMATURE,
        frictionloss=LEAF_FRICTIONLOSS,
        springref=-torque / LEAF_STIFFNESS,
    )
    joint.stiffness[0] = LEAF_STIFFNESS
    joint.damping[0] = LEAF_DAMPING
    r, gr, b = colorsys.hsv_to_rgb(g.hue_deg / 360.0, 0.78, 0.52)
    leaf_rgba = [r, gr, b, 1.0]
    common = {"contype": PLANT_CONTYPE, "conaffinity": PLANT_CONAFFINITY, "group": LEAF_GROUP}
    body.add_geom(
        name=f"{name}/petiole",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0.0, 0, 0, g.length - g.leaflet[0], 0, 0],
        size=[0.0025, 0, 0],
        rgba=leaf_rgba,
        density=0,
        **common,
    )
    for m, (centre, yaw) in enumerate(_leaflets(g)):
        body.add_geom(
            name=f"{name}/leaflet{m}",
            type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
            pos=centre.tolist(),
            quat=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)],
            size=list(g.leaflet),
            rgba=leaf_rgba,
            density=0,
            **common,
        )
