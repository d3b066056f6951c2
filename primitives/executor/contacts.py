"""Classify MuJoCo contacts as arm-arm, arm-plant or arm-fruit, and count onsets.

Each geom gets a category from the name of its body (the names fixed in
``docs/contracts.md``): bodies named ``left/...`` or ``right/...`` are arm parts, the
robot's other bodies (base, torso) are ``robot``, geoms named ``.../fruit{k}`` are
fruit, other bodies under ``plant{i}/`` and the ``trellis`` are plant, ``bin``,
``floor`` and ``rail`` are ``env``. A contact counts once when it begins (an onset),
not on every step it lasts.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

#: Geom categories.
ARM_LEFT, ARM_RIGHT, ROBOT, FRUIT, PLANT, ENV, OTHER = range(7)
#: Each arm's geom category.
ARM_CATEGORY: dict[str, int] = {"left": ARM_LEFT, "right": ARM_RIGHT}

_FRUIT = re.compile(r"(^|/)fruit\d*($|/|_)")


def _body_root_name(model: mujoco.MjModel, body: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or ""


def _is_descendant(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return ancestor == 0


def classify_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Category of every geom (one of the module's category constants), shape (ngeom,)."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    cats = np.full(model.ngeom, OTHER, dtype=np.int8)
    for g in range(model.ngeom):
        gname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        body = int(model.geom_bodyid[g])
        bname = _body_root_name(model, body)
        # Walk up to the first named ancestor that says which arm.
        b = body
        arm_cat = None
        while b > 0:
            n = _body_root_name(model, b)
            if n.startswith("left/"):
                arm_cat = ARM_LEFT
                break
            if n.startswith("right/"):
                arm_cat = ARM_RIGHT
                break
            b = int(model.body_parentid[b])
        if arm_cat is not None:
            cats[g] = arm_cat
        elif base >= 0 and _is_descendant(model, body, base):
            cats[g] = ROBOT
        elif _FRUIT.search(gname) or _FRUIT.search(bname):
            cats[g] = FRUIT
        elif bname.startswith("plant") or gname.startswith("plant") or "trellis" in gname:
            cats[g] = PLANT
        elif any(k in (gname or bname) for k in ("bin", "floor", "rail")):
            cats[g] = ENV
    return cats


def _kind(a: int, b: int) -> tuple[str, str | None] | None:
    """Kind of a contact between categories ``a`` and ``b`` and the arm it charges.

    Returns None for contacts that are not counted; the arm is None for arm-arm.
    """
    arms = {c: arm for arm, c in ARM_CATEGORY.items()}
    if a in arms and b in arms:
        return ("arm_arm", None) if a != b else None
    if b in arms:
        a, b = b, a
    if a not in arms:
        return None
    if b == FRUIT:
        return ("arm_fruit", arms[a])
    if b in (PLANT, ENV):
        return ("arm_plant", arms[a])
    return None


#: ``_kind`` of every pair of categories, ``_KINDS[a][b]``.
_KINDS: tuple[tuple[tuple[str, str | None] | None, ...], ...] = tuple(
    tuple(_kind(a, b) for b in range(OTHER + 1)) for a in range(OTHER + 1)
)


@dataclass(frozen=True)
class ContactEvent:
    """One contact onset.

    Attributes:
        kind: ``arm_arm``, ``arm_plant`` or ``arm_fruit``.
        arm: Arm charged with it (``left``/``right``), or None for arm-arm.
        geom1: First geom id.
        geom2: Second geom id.
    """

    kind: str
    arm: str | None
    geom1: int
    geom2: int


class ContactMonitor:
    """Reports contact onsets between the arms and the rest of the world.

    Args:
        model: The MuJoCo model.
        ignore_bodies: Per arm, bodies whose contacts with that arm are expected
            (the body being grasped or held) and not counted; update with
            :meth:`set_ignored`.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.categories = classify_geoms(model)
        self._bodies = model.geom_bodyid.tolist()
        self._active: set[tuple[int, int]] = set()
        self._ignored: dict[str, set[int]] = {"left": set(), "right": set()}

    def set_ignored(self, arm: str, bodies: Iterable[int]) -> None:
        """Bodies (ids) whose contacts with ``arm`` are expected and not counted."""
        self._ignored[arm] = set(int(b) for b in bodies)

    def update(self, data: mujoco.MjData) -> list[ContactEvent]:
        """Contacts that began since the previous call."""
        cats = self.categories
        now: set[tuple[int, int]] = set()
        events: list[ContactEvent] = []
        ncon = data.ncon
        if ncon == 0:
            self._active = now
            return events
        contact = data.contact
        geoms = contact.geom[:ncon]
        c = cats.take(geoms)
        arm = (c == ARM_LEFT) | (c == ARM_RIGHT)
        counted = arm[:, 0] | arm[:, 1]
        counted &= contact.dist[:ncon] <= 0.0
        index = np.flatnonzero(counted)
        if len(index):
            bodies, ignored, active = self._bodies, self._ignored, self._active
            for (g1, g2), (c1, c2) in zip(geoms[index].tolist(), c[index].tolist(), strict=True):
                kind = _KINDS[c1][c2]
                if kind is None:
                    continue
                if kind[1] is not None:
                    other = g2 if c1 in (ARM_LEFT, ARM_RIGHT) else g1
                    if bodies[other] in ignored[kind[1]]:
                        continue
                key = (min(g1, g2), max(g1, g2))
                now.add(key)
                if key not in active:
                    events.append(ContactEvent(kind[0], kind[1], key[0], key[1]))
        self._active = now
        return events
