"""Holding bodies with equalities switched on at run time, without teleports.

A grasp holds a body by switching on an equality between the tool's body and the
held body: a weld for a truss in the claws, a connect (point) constraint at the pinch
point for a leaf, which may pivot between the pads as it bends on its hinge. Before
it is switched on, the bodies' *current* relative pose is written into the equality's
data (weld: ``relpos`` at 3:6, ``relquat`` at 6:10 of ``eq_data``; connect: the pinch
point in each body's frame at 0:3 and 3:6), so the constraint holds the body where it
is instead of pulling it to its compile-time pose. The equalities must exist in the
model (inactive): :func:`add_hold_welds` adds one per (tool, holdable body) pair to a
scene's spec before it compiles; :class:`HoldManager` finds them by their bodies.
"""

from __future__ import annotations

import re

import mujoco
import numpy as np

from primitives.exceptions import HarvestBTError

_EQ_WELD = mujoco.mjtEq.mjEQ_WELD
_EQ_CONNECT = mujoco.mjtEq.mjEQ_CONNECT
_HOLD_TYPES = (int(_EQ_WELD), int(_EQ_CONNECT))
_BODY = mujoco.mjtObj.mjOBJ_BODY


#: The tool bodies that can hold, and the kinds of body each may hold.
TOOL_BODIES: dict[str, str] = {"right": "right/hand", "left": "left/cutter"}
_LEAF = re.compile(r"^plant\d+/leaf\d+$")
_TRUSS = re.compile(r"^plant\d+/truss\d+$")


def hold_weld_name(arm: str, body: str) -> str:
    """Name of the hold weld between ``arm``'s tool and ``body``."""
    return f"hold/{arm}/{body}"


def add_hold_welds(spec: mujoco.MjSpec) -> int:
    """Add the (inactive) hold welds to a scene spec before it compiles.

    One weld between the right hand and every leaf and truss, and one between the
    left cutter-gripper and every truss, named :func:`hold_weld_name`. Call it once
    the robot and the plants are in the spec.

    Returns:
        How many welds were added.
    """
    names = [b.name for b in spec.bodies]
    missing = [t for t in TOOL_BODIES.values() if t not in names]
    if missing:
        raise HoldError(f"the spec has no tool bodies {missing}; add the robot first")
    existing = {e.name for e in spec.equalities}
    n = 0
    for body in names:
        arms = []
        if _LEAF.match(body):
            arms = ["right"]
        elif _TRUSS.match(body):
            arms = ["right", "left"]
        for arm in arms:
            name = hold_weld_name(arm, body)
            if name in existing:
                continue
            # A pinched leaf pivots between the pads (a point constraint: it can bend
            # on its hinge while lifted); the claws hold a truss rigidly (a weld).
            kind = mujoco.mjtEq.mjEQ_CONNECT if _LEAF.match(body) else _EQ_WELD
            spec.add_equality(
                name=name,
                type=kind,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
                name1=TOOL_BODIES[arm],
                name2=body,
                active=False,
                solref=[0.01, 1.0],
                # Anchor 0 (MjSpec's default is (0, 1, 0)); the pose is set at attach.
                data=[0.0] * 10 + [1.0, 0.0],
            )
            n += 1
    return n


class HoldError(HarvestBTError):
    """A hold was asked for that the model cannot make (no such weld)."""


def _body_name(model: mujoco.MjModel, b: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or str(b)


class HoldManager:
    """Switches the welds that hold bodies to the tools.

    Args:
        model: The MuJoCo model; welds whose ``body1`` or ``body2`` is a tool body
            are the candidate holds.
        data: The simulation data.
        tool_bodies: Per arm, the tool body id (``right/hand``, ``left/cutter``).
    """

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, tool_bodies: dict[str, int]
    ) -> None:
        self.model = model
        self.data = data
        self.tool_bodies = dict(tool_bodies)
        self._welds: dict[tuple[str, int], int] = {}
        for e in range(model.neq):
            if int(model.eq_type[e]) not in _HOLD_TYPES or model.eq_objtype[e] != _BODY:
                continue
            b1, b2 = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
            for arm, tool in self.tool_bodies.items():
                if b1 == tool and b2 != tool:
                    self._welds[(arm, b2)] = e
                elif b2 == tool and b1 != tool:
                    self._welds[(arm, b1)] = e
        self.held: dict[str, int | None] = dict.fromkeys(self.tool_bodies)
        self._eq_of: dict[str, int | None] = dict.fromkeys(self.tool_bodies)

    def can_hold(self, arm: str, body: int) -> bool:
        """Whether the model has a weld that lets ``arm`` hold ``body``."""
        return (arm, int(body)) in self._welds

    def holdable(self, arm: str) -> list[int]:
        """Bodies ``arm`` can hold (ids)."""
        return [b for (a, b) in self._welds if a == arm]

    def attach(self, arm: str, body: int, point: np.ndarray | None = None) -> None:
        """Switch on the hold between ``arm``'s tool and ``body`` at their current pose.

        A weld holds ``body`` at its current pose relative to the tool; a connect (a
        leaf) holds the material point of ``body`` now at ``point`` (world [m], the
        pinch point; default the tool body's origin) at that point of the tool.

        Raises:
            HoldError: When the model has no such weld (lists the holdable bodies).
        """
        key = (arm, int(body))
        if key not in self._welds:
            names = [_body_name(self.model, b) for b in self.holdable(arm)]
            raise HoldError(
                f"no weld between the {arm} tool and '{_body_name(self.model, body)}'. "
                f"Holdable bodies: {names}"
            )
        e = self._welds[key]
        m, d = self.model, self.data
        b1, b2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        if int(m.eq_type[e]) == int(_EQ_CONNECT):
            p = d.xpos[b1] if point is None else np.asarray(point, dtype=float)
            m.eq_data[e, 0:3] = d.xmat[b1].reshape(3, 3).T @ (p - d.xpos[b1])
            m.eq_data[e, 3:6] = d.xmat[b2].reshape(3, 3).T @ (p - d.xpos[b2])
            d.eq_active[e] = 1
            self.held[arm] = int(body)
            self._eq_of[arm] = e
            return
        # Pose of body2 in body1's frame.
        p1, q1 = d.xpos[b1], d.xquat[b1]
        p2, q2 = d.xpos[b2], d.xquat[b2]
        q1_inv = np.empty(4)
        mujoco.mju_negQuat(q1_inv, q1)
        relpos = np.empty(3)
        mujoco.mju_rotVecQuat(relpos, p2 - p1, q1_inv)
        relquat = np.empty(4)
        mujoco.mju_mulQuat(relquat, q1_inv, q2)
        # eq_data for a weld: anchor (0:3), relpos (3:6), relquat (6:10), torquescale.
        # With the anchor at body2's origin, the weld holds body2's frame at relpos.
        m.eq_data[e, 0:3] = 0.0
        m.eq_data[e, 3:6] = relpos
        m.eq_data[e, 6:10] = relquat
        d.eq_active[e] = 1
        self.held[arm] = int(body)
        self._eq_of[arm] = e

    def detach(self, arm: str) -> int | None:
        """Switch off ``arm``'s hold; returns the body it held (or None)."""
        e = self._eq_of.get(arm)
        body = self.held.get(arm)
        if e is not None:
            self.data.eq_active[e] = 0
        self.held[arm] = None
        self._eq_of[arm] = None
        return body

    def held_name(self, arm: str) -> str | None:
        """Name of the body ``arm`` holds, or None."""
        b = self.held.get(arm)
        return None if b is None else _body_name(self.model, b)

    def weld_error(self, arm: str) -> float:
        """How far the held body is from where the weld wants it [m] (0 if none)."""
        e = self._eq_of.get(arm)
        if e is None:
            return 0.0
        m, d = self.model, self.data
        b1, b2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        if int(m.eq_type[e]) == int(_EQ_CONNECT):
            p1 = d.xpos[b1] + d.xmat[b1].reshape(3, 3) @ m.eq_data[e, 0:3]
            p2 = d.xpos[b2] + d.xmat[b2].reshape(3, 3) @ m.eq_data[e, 3:6]
            return float(np.linalg.norm(p1 - p2))
        want = np.empty(3)
        mujoco.mju_rotVecQuat(want, m.eq_data[e, 3:6], d.xquat[b1])
        return float(np.linalg.norm(d.xpos[b1] + want - d.xpos[b2]))
