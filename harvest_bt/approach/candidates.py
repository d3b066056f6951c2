"""Grasp-pose candidates (the shape-completion paper's pose selection).

The nominal tool pose (approach along the plant-wall normal, world +x) is rotated
about the truss axis through the target in 15 degree steps. A candidate is kept when
its approach corridor is free in what the camera saw (:class:`DepthOccupancy`) and the
arm reaches it (:class:`OneShotIK`); the kept ones are ranked by the arm's
manipulability ``sqrt(det(J J^T))`` and the best is chosen.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.approach.free_space import Corridor, DepthOccupancy
from harvest_bt.approach.reach import OneShotIK, ReachCheck

Array = NDArray[np.float64]

#: The plant-wall normal: the robot faces the row along world +x.
WALL_NORMAL: tuple[float, float, float] = (1.0, 0.0, 0.0)


def rotate(v: Array, axis: Array, angle: float) -> Array:
    """Rodrigues rotation of ``v`` about the unit ``axis`` by ``angle`` [rad]."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    v = np.asarray(v, dtype=float)
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))


@dataclass(frozen=True)
class CandidateSettings:
    """How candidates are made and filtered.

    Attributes:
        step_deg: Rotation step about the truss axis [deg] (the paper's 15).
        min_normal_cos: Candidates whose approach has ``d . +x`` below this come from
            behind the plant and are dropped before IK.
        max_hits: Occupied corridor samples tolerated (noise).
        corridor: Shape of the approach corridor.
    """

    step_deg: float = 15.0
    min_normal_cos: float = 0.2
    max_hits: int = 0
    corridor: Corridor = field(default_factory=Corridor)


@dataclass(frozen=True)
class Candidate:
    """One rotated tool pose.

    Attributes:
        angle_deg: Rotation about the truss axis from the nominal pose [deg].
        direction: Unit approach direction (tool +z), world.
        hits: Occupied corridor samples.
        free: ``hits <= max_hits``.
        reach: The IK check (None when the corridor was blocked: not solved).
    """

    angle_deg: float
    direction: tuple[float, float, float]
    hits: int
    free: bool
    reach: ReachCheck | None

    @property
    def feasible(self) -> bool:
        """Free corridor and reached by the IK."""
        return self.free and self.reach is not None and self.reach.reached

    def to_json(self) -> dict[str, Any]:
        """A small JSON-able summary."""
        r = self.reach
        return {
            "angle_deg": self.angle_deg,
            "direction": [round(c, 4) for c in self.direction],
            "hits": self.hits,
            "free": self.free,
            "reached": None if r is None else r.reached,
            "manipulability": None if r is None else round(r.manipulability, 6),
            "position_error_mm": None if r is None else round(1000 * r.position_error, 2),
        }


@dataclass(frozen=True)
class Ranking:
    """Every candidate and the chosen one.

    Attributes:
        candidates: All candidates, in angle order.
        best: Index of the feasible candidate of highest manipulability, or None.
    """

    candidates: tuple[Candidate, ...]
    best: int | None

    @property
    def chosen(self) -> Candidate | None:
        """The best candidate, or None when none is feasible."""
        return None if self.best is None else self.candidates[self.best]

    def evidence(self) -> dict[str, Any]:
        """JSON-able evidence for the recording."""
        return {
            "candidates": [c.to_json() for c in self.candidates],
            "best": self.best,
            "free": sum(c.free for c in self.candidates),
            "feasible": sum(c.feasible for c in self.candidates),
        }


def candidate_directions(
    axis: Array, step_deg: float = 15.0, min_normal_cos: float = 0.2
) -> list[tuple[float, Array]]:
    """The nominal approach rotated about ``axis`` in ``step_deg`` steps, facing the plant.

    Returns:
        (angle [deg], unit direction) pairs with ``direction . +x >= min_normal_cos``,
        angles in (-180, 180].
    """
    n = int(round(360.0 / step_deg))
    out = []
    for k in range(n):
        ang = (k * step_deg + 180.0) % 360.0 - 180.0
        d = rotate(np.array(WALL_NORMAL), axis, np.radians(ang))
        d /= np.linalg.norm(d)
        if d[0] >= min_normal_cos:
            out.append((float(ang), d))
    out.sort(key=lambda t: t[0])
    return out


def rank_candidates(
    occupancy: DepthOccupancy,
    ik: OneShotIK,
    q0: Array,
    target: Array,
    axis: Array,
    settings: CandidateSettings | None = None,
) -> Ranking:
    """Make, filter and rank the candidates for one target.

    Args:
        occupancy: What the camera saw.
        ik: One-shot IK of the arm that will move.
        q0: Current full qpos (IK starts there).
        target: Tool target [m], world.
        axis: Truss axis (rotation axis), world.
        settings: Candidate settings; defaults when None.
    """
    s = settings or CandidateSettings()
    target = np.asarray(target, dtype=float)
    cands = []
    for ang, d in candidate_directions(axis, s.step_deg, s.min_normal_cos):
        hits = occupancy.corridor_hits(target, d, s.corridor)
        free = hits <= s.max_hits
        reach = ik.solve(q0, target, d) if free else None
        cands.append(Candidate(ang, (float(d[0]), float(d[1]), float(d[2])), hits, free, reach))
    feasible = [i for i, c in enumerate(cands) if c.feasible]
    best = max(feasible, key=lambda i: cands[i].reach.manipulability) if feasible else None  # type: ignore[union-attr]
    return Ranking(tuple(cands), best)
