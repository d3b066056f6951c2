"""The cutter's approach for a perceived peduncle: blades across it, claws on the truss side.

The executor orients the cutter-gripper from the primitive's ``approach`` alone
(:func:`primitives.executor.arm.quat_from_approach`: tool +z along the approach, tool y
as near world +z as the approach allows). Its cut gate needs the peduncle to cross the
blade plane: ``|axis . y| >= 0.7`` (``CUT_ACROSS_COS``), and the claws (at tool -y)
catch the truss side of the peduncle, so ``axis . y < 0`` (``axis`` points from the
stem to the truss). Generated peduncles are close to horizontal, so the default
approach along +x (tool y up) never passes the gate; :func:`cut_approach` searches
approaches from above and from the robot's side for the one whose tool frame suits
the perceived axis best.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from primitives.executor.arm import quat_from_approach

#: The executor's cut gate, with a margin for a perceived (not true) axis.
MIN_ACROSS_COS = 0.74

#: Elevations searched [deg] (negative: the tool comes from above).
ELEVATIONS_DEG = tuple(range(-88, 1, 4))
#: Azimuths searched [deg] about world z (0: towards +x, the row).
AZIMUTHS_DEG = tuple(range(-90, 91, 10))


def tool_y(approach: Sequence[float], arm: str = "left") -> np.ndarray:
    """The tool's y axis the executor would use for ``approach`` (world, unit)."""
    w, x, y, z = (float(c) for c in quat_from_approach(np.asarray(approach, float), arm))
    # Second column of the rotation matrix of (w, x, y, z).
    return np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])


def cut_approach(
    axis: Sequence[float] | None, arm: str = "left", min_cos: float = MIN_ACROSS_COS
) -> tuple[float, float, float] | None:
    """The approach direction for cutting a peduncle along ``axis``, or None.

    Among approaches from above and the robot's side, keep those whose tool frame
    crosses the peduncle (``-axis . y >= min_cos``) and prefer, in this order of
    weight, an approach perpendicular to the peduncle (the claws then lie along it),
    blades well across it, and a tool coming down from above (the truss hangs below
    its peduncle, towards the robot).

    Args:
        axis: Peduncle direction at the cut point, stem to truss (world); None: unknown.
        arm: The cutter's arm.
        min_cos: Least ``-axis . y`` accepted.

    Returns:
        A unit approach (rounded to 1e-4), or None when the axis is unknown or no
        approach crosses it.
    """
    if axis is None:
        return None
    d = np.asarray(axis, dtype=float)
    n = float(np.linalg.norm(d))
    if not (n > 1e-9 and math.isfinite(n)):
        return None
    d = d / n
    best: tuple[float, np.ndarray] | None = None
    for el in ELEVATIONS_DEG:
        for az in AZIMUTHS_DEG:
            e, z = math.radians(el), math.radians(az)
            a = np.array([math.cos(e) * math.cos(z), math.cos(e) * math.sin(z), math.sin(e)])
            across = -float(d @ tool_y(a, arm))
            if across < min_cos:
                continue
            score = across - 1.5 * abs(float(a @ d)) - 0.3 * float(a[2])
            if best is None or score > best[0]:
                best = (score, a)
    if best is None:
        return None
    a = best[1] / np.linalg.norm(best[1])
    return (round(float(a[0]), 4), round(float(a[1]), 4), round(float(a[2]), 4))
