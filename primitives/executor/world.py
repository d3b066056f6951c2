"""Where the plant and greenhouse parts are in a scene, found by their MJCF names.

Names as in ``docs/contracts.md``: truss bodies ``plant{i}/truss{j}``, peduncle geoms
``plant{i}/truss{j}/peduncle``, leaf bodies ``plant{i}/leaf{k}`` with hinge
``plant{i}/leaf{k}/hinge`` and leaflet geoms, the ``bin``. The truss hangs from the
plant by a weld equality (its "peduncle weld", the one whose bodies are the truss and
a non-robot body); a cut switches it off. This is simulator state, which the executor
(the physics) may read; ground-truth manifests are never read.
"""

from __future__ import annotations

import re

import mujoco
import numpy as np

#: Fraction of the peduncle axis where a cut can happen (0 = one end, 1 = the other).
CUTTABLE_SPAN: tuple[float, float] = (0.15, 0.85)

_TRUSS = re.compile(r"^plant\d+/truss\d+$")
_LEAF = re.compile(r"^plant\d+/leaf\d+$")


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or ""


class WorldIndex:
    """Ids of the plant and greenhouse parts of a model.

    Args:
        model: The MuJoCo model.
        robot_bodies: Ids of the robot's bodies (never plant parts).
    """

    def __init__(self, model: mujoco.MjModel, robot_bodies: set[int]) -> None:
        self.model = model
        body = mujoco.mjtObj.mjOBJ_BODY
        geom = mujoco.mjtObj.mjOBJ_GEOM
        self.trusses = [b for b in range(model.nbody) if _TRUSS.match(_name(model, body, b))]
        self.leaves = [b for b in range(model.nbody) if _LEAF.match(_name(model, body, b))]
        self.peduncles: dict[int, list[int]] = {}
        for t in self.trusses:
            prefix = _name(model, body, t) + "/peduncle"
            self.peduncles[t] = [
                g for g in range(model.ngeom) if _name(model, geom, g).startswith(prefix)
            ]
        leaf_set = set(self.leaves)
        self.leaf_geoms = [
            g
            for g in range(model.ngeom)
            if self._top_leaf(int(model.geom_bodyid[g]), leaf_set) is not None
        ]
        self.hinges: dict[int, list[int]] = {}
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and model.jnt_limited[j]:
                self.hinges.setdefault(int(model.jnt_bodyid[j]), []).append(j)
        # Peduncle welds: weld equalities between a truss and a non-robot body.
        self.truss_welds: dict[int, list[int]] = {}
        for e in range(model.neq):
            if model.eq_type[e] != mujoco.mjtEq.mjEQ_WELD:
                continue
            if model.eq_objtype[e] != body:
                continue
            b1, b2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
            for t, other in ((b1, b2), (b2, b1)):
                if t in self.peduncles and other not in robot_bodies:
                    self.truss_welds.setdefault(t, []).append(e)
        self.bin_geoms = [
            g
            for g in range(model.ngeom)
            if _name(model, geom, g).startswith("bin")
            or _name(model, body, int(model.geom_bodyid[g])).startswith("bin")
        ]

    def _top_leaf(self, b: int, leaves: set[int]) -> int | None:
        while b > 0:
            if b in leaves:
                return b
            b = int(self.model.body_parentid[b])
        return None

    def siblings(self, truss: int) -> list[int]:
        """The truss bodies on the plant ``truss`` hangs from (``truss`` included)."""
        plant = _name(self.model, mujoco.mjtObj.mjOBJ_BODY, truss).split("/")[0] + "/"
        body = mujoco.mjtObj.mjOBJ_BODY
        return [t for t in self.trusses if _name(self.model, body, t).startswith(plant)]

    def hinges_of(self, body: int) -> list[int]:
        """Limited hinge joints of ``body`` (a leaf's hinge)."""
        return self.hinges.get(int(body), [])

    def peduncle_segment(self, data: mujoco.MjData, truss: int) -> tuple[np.ndarray, np.ndarray]:
        """End points of the truss's peduncle axis in the world [m].

        Uses the first peduncle geom: a capsule or cylinder's axis, else its longest
        box axis.
        """
        g = self.peduncles[truss][0]
        m = self.model
        rot = data.geom_xmat[g].reshape(3, 3)
        size = m.geom_size[g]
        t = int(m.geom_type[g])
        if t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            axis, half = rot[:, 2], size[1]
        else:
            k = int(np.argmax(size[:3]))
            axis, half = rot[:, k], size[k]
        c = data.geom_xpos[g]
        return c - half * axis, c + half * axis

    def cut_point(self, data: mujoco.MjData, truss: int) -> np.ndarray:
        """The peduncle's cut point [m]: the middle of its axis."""
        a, b = self.peduncle_segment(data, truss)
        return 0.5 * (a + b)

    def distance_to_cuttable(self, data: mujoco.MjData, truss: int, point: np.ndarray) -> float:
        """Distance from ``point`` to the peduncle axis's cuttable span [m].

        The span is the middle of the axis, :data:`CUTTABLE_SPAN` of its length: the
        blades cannot cut at the stem or where the rachis begins.
        """
        a, b = self.peduncle_segment(data, truss)
        lo, hi = CUTTABLE_SPAN
        v = b - a
        s = float(np.clip(np.dot(point - a, v) / float(np.dot(v, v)), lo, hi))
        return float(np.linalg.norm(point - (a + s * v)))

    def bin_box(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray] | None:
        """World axis-aligned box around the bin's geoms, or None without a bin."""
        if not self.bin_geoms:
            return None
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for g in self.bin_geoms:
            aabb = self.model.geom_aabb[g]
            rot = data.geom_xmat[g].reshape(3, 3)
            center = data.geom_xpos[g] + rot @ aabb[:3]
            half = np.abs(rot) @ aabb[3:]
            lo = np.minimum(lo, center - half)
            hi = np.maximum(hi, center + half)
        return lo, hi
