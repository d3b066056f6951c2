"""Approach selection: one entry point for the three strategies the tree can use.

- ``normal``: straight along the plant-wall normal (the robot approaches along world
  +x), the papers' baseline; needs nothing but the target;
- ``candidates``: grasp-pose candidates rotated about the truss axis in 15 degree
  steps, filtered by free corridors in the depth image, ranked by manipulability
  (:mod:`harvest_bt.approach.candidates`);
- ``templates``: the template opposite the dominant occluding leaf
  (:mod:`harvest_bt.approach.templates`), checked the same way (free corridor, IK);
  when there is no dominant occlusion or the template is blocked or unreachable, it
  falls back to the candidate ranking.

``candidates`` and ``templates`` need the robot model and its current state (for the
IK and the Jacobian); a strategy that finds no feasible pose returns the normal
direction and says so in its evidence (``fallback``), so the tree still acts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import mujoco
import numpy as np
from numpy.typing import NDArray

from harvest_bt.approach.candidates import WALL_NORMAL, CandidateSettings, rank_candidates
from harvest_bt.approach.errors import ApproachError
from harvest_bt.approach.free_space import DepthOccupancy
from harvest_bt.approach.reach import IKSettings, OneShotIK
from harvest_bt.approach.templates import (
    TemplateSettings,
    choose_template,
    dominant_occlusion,
    template_evidence,
)
from harvest_bt.perception.answers import jsonable
from harvest_bt.perception.observation import Observation
from primitives.executor.arm import quat_from_approach

ApproachStrategy = Literal["normal", "candidates", "templates"]
#: Valid strategy names, in the order the CLI lists them.
STRATEGIES: tuple[str, ...] = get_args(ApproachStrategy)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ApproachSettings:
    """Settings of every strategy.

    Attributes:
        candidates: Candidate generation and corridor.
        templates: Template bank and occlusion window.
        ik: One-shot IK settings.
        voxel: Occupancy voxel edge [m].
    """

    candidates: CandidateSettings = field(default_factory=CandidateSettings)
    templates: TemplateSettings = field(default_factory=TemplateSettings)
    ik: IKSettings = field(default_factory=IKSettings)
    voxel: float = 0.01


@dataclass(frozen=True)
class ApproachChoice:
    """The chosen approach.

    Attributes:
        strategy: The strategy that chose it.
        direction: Unit approach direction (tool +z), world frame.
        orientation: Tool quaternion (w, x, y, z) for the arm, or None (normal).
        evidence: What the choice rested on (JSON-able, for the recording/report).
    """

    strategy: str
    direction: tuple[float, float, float]
    orientation: tuple[float, float, float, float] | None
    evidence: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """JSON-able dict of the choice."""
        return jsonable(self.__dict__)


def _vec(a: Array) -> tuple[float, float, float]:
    return (float(a[0]), float(a[1]), float(a[2]))


def _quat(d: Array, arm: str) -> tuple[float, float, float, float]:
    q = quat_from_approach(d, arm)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def check_strategy(strategy: str) -> ApproachStrategy:
    """Return ``strategy`` if valid, else raise naming the valid ones."""
    if strategy not in STRATEGIES:
        raise ApproachError(
            f"approach strategy {strategy!r} is not valid; valid: {list(STRATEGIES)}"
        )
    return strategy  # type: ignore[return-value]


def choose_approach(
    strategy: ApproachStrategy | str,
    obs: Observation | None,
    target: Array | tuple[float, float, float],
    *,
    arm: str = "left",
    model: mujoco.MjModel | None = None,
    data: mujoco.MjData | None = None,
    axis: Array | tuple[float, float, float] | None = None,
    settings: ApproachSettings | None = None,
    ik: OneShotIK | None = None,
) -> ApproachChoice:
    """Choose the approach direction for a tool target.

    Args:
        strategy: ``normal``, ``candidates`` or ``templates``.
        obs: The current RGB-D frame (unused by ``normal``).
        target: Tool target [m], world (cut point or leaf grasp point).
        arm: Arm that will move (``left`` cutter, ``right`` hand).
        model: Robot/scene model (``candidates``, ``templates``).
        data: Its current state; only qpos is read (``candidates``, ``templates``).
        axis: Truss axis (rotation axis of the candidates), world; +z when None.
        settings: Strategy settings; defaults when None.
        ik: A prepared :class:`OneShotIK` for ``arm`` (built from ``model`` if None).

    Raises:
        ApproachError: unknown strategy, or a missing input the strategy needs.
    """
    t0 = time.perf_counter()
    strategy = check_strategy(strategy)
    target = np.asarray(target, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ApproachError(f"target must be 3 finite numbers [m], got {target.tolist()}")
    normal = np.array(WALL_NORMAL)
    if strategy == "normal":
        return ApproachChoice("normal", _vec(normal), None, {"strategy": "normal"})
    missing = [n for n, v in (("obs", obs), ("model", model), ("data", data)) if v is None]
    if missing:
        raise ApproachError(f"approach strategy {strategy!r} needs {missing}")
    s = settings or ApproachSettings()
    ax = np.array([0.0, 0.0, 1.0]) if axis is None else np.asarray(axis, dtype=float)
    if ik is None:
        ik = OneShotIK(model, arm, s.ik)  # type: ignore[arg-type]
    elif ik.arm != arm:
        raise ApproachError(f"ik is for arm {ik.arm!r}, the approach is for {arm!r}")
    occ = DepthOccupancy(obs, voxel=s.voxel)  # type: ignore[arg-type]
    q0 = np.asarray(data.qpos, dtype=float).copy()  # type: ignore[union-attr]
    evidence: dict[str, Any] = {"strategy": strategy, "arm": arm, "axis": _vec(ax)}
    if strategy == "templates":
        occl = dominant_occlusion(obs, target, s.templates)  # type: ignore[arg-type]
        tried = choose_template(occl, s.templates)
        evidence["templates"] = template_evidence(occl, tried)
        checks = []
        for name, d in tried:
            hits = occ.corridor_hits(target, d, s.candidates.corridor)
            reach = ik.solve(q0, target, d) if hits <= s.candidates.max_hits else None
            checks.append(
                {
                    "template": name,
                    "hits": hits,
                    "reached": None if reach is None else reach.reached,
                    "manipulability": None if reach is None else reach.manipulability,
                }
            )
            if reach is not None and reach.reached:
                evidence["templates"].update(checks=checks, chosen=name)
                evidence["latency_ms"] = 1000 * (time.perf_counter() - t0)
                return ApproachChoice("templates", _vec(d), _quat(d, arm), jsonable(evidence))
        evidence["templates"]["checks"] = checks
        evidence["fallback"] = "candidates"
    ranking = rank_candidates(occ, ik, q0, target, ax, s.candidates)
    evidence["candidates"] = ranking.evidence()
    evidence["latency_ms"] = 1000 * (time.perf_counter() - t0)
    best = ranking.chosen
    if best is None:
        evidence["fallback"] = "normal"
        return ApproachChoice(strategy, _vec(normal), None, jsonable(evidence))
    d = np.array(best.direction)
    return ApproachChoice(strategy, _vec(d), _quat(d, arm), jsonable(evidence))
