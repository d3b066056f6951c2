"""A seeded fault plan: which faults to inject, where, when, and how often.

A :class:`FaultPlan` is a tuple of :class:`FaultSpec` and a seed. Each spec names a
fault :data:`KIND <FAULT_KINDS>` and when it may fire: not before ``after_s`` of
simulated time, not before its ``nth`` opportunity (an opportunity is a perceiver
question or a primitive the fault applies to), with ``probability`` per opportunity
(drawn from a generator seeded by the plan's seed and the spec's index, so a plan
fires identically on every run), at most ``times`` times. Mid-motion faults act
``delay_s`` of simulated time into the primitive they hit.

The plan is plain data: :meth:`FaultPlan.from_json` reads it from a JSON object and
rejects unknown kinds, fields and out-of-range values with the field's name.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from harvest_bt.faults.errors import FaultPlanError

#: Perceiver faults: the question they hit by default.
PERCEIVER_FAULTS: dict[str, tuple[str, ...]] = {
    # The perceiver raises PerceptionError.
    "perceiver_raises": ("find_trusses", "occlusion", "leaf_grasp_point", "cut_point"),
    # A VLM reply that is not JSON, that is JSON of the wrong schema, no reply in time.
    "vlm_not_json": ("occlusion", "leaf_grasp_point", "cut_point"),
    "vlm_wrong_schema": ("occlusion", "leaf_grasp_point", "cut_point"),
    "vlm_timeout": ("occlusion", "leaf_grasp_point", "cut_point"),
    # A point answer whose pixel lies outside the image (garbage, returned as such).
    "point_outside_image": ("leaf_grasp_point", "cut_point"),
    # No valid depth at the answer's pixel (the depth image is blank there).
    "no_depth": ("leaf_grasp_point", "cut_point"),
    # A point answer whose world point is NaN (garbage, returned as such).
    "nan_point": ("leaf_grasp_point", "cut_point"),
}

#: Executor faults: the (arm, action) pairs they hit by default (None: any).
EXECUTOR_FAULTS: dict[str, tuple[tuple[str | None, str | None], ...]] = {
    # The hand's hold on the leaf is switched off while it lifts.
    "leaf_slip": (("right", "lift"),),
    # The claws' hold on the truss is switched off on the way to the bin.
    "truss_slip": (("left", "place"),),
    # The reach's target becomes unreachable mid-motion: the arm stops, ``unreachable``.
    "ik_unreachable": (
        (None, "move"),
        (None, "grasp"),
        (None, "cut_and_grip"),
        (None, "lift"),
    ),
    # ``step()`` raises (one control period is lost).
    "step_raises": ((None, None),),
    # ``submit()`` raises (the primitive never starts).
    "submit_raises": ((None, None),),
}

#: Every fault kind.
FAULT_KINDS: tuple[str, ...] = (*PERCEIVER_FAULTS, *EXECUTOR_FAULTS)

_FIELDS = ("kind", "question", "arm", "action", "after_s", "nth", "probability", "times", "delay_s")


@dataclass(frozen=True)
class FaultSpec:
    """One fault of a plan.

    Attributes:
        kind: One of :data:`FAULT_KINDS`.
        question: Perceiver faults: only this question (default: the kind's questions).
        arm: Executor faults: only this arm (default: the kind's arm).
        action: Executor faults: only this action (default: the kind's actions).
        after_s: Not before this simulated time [s].
        nth: Skip this many opportunities first (0: the first may fire).
        probability: Chance to fire per opportunity, 0..1.
        times: Most times it fires (>= 1).
        delay_s: Mid-motion faults act this long into the primitive [s].
    """

    kind: str
    question: str | None = None
    arm: str | None = None
    action: str | None = None
    after_s: float = 0.0
    nth: int = 0
    probability: float = 1.0
    times: int = 1
    delay_s: float = 0.3

    def __post_init__(self) -> None:
        if self.kind not in FAULT_KINDS:
            raise FaultPlanError(f"kind {self.kind!r} is not a fault; valid: {list(FAULT_KINDS)}")
        if self.question is not None:
            valid = PERCEIVER_FAULTS.get(self.kind, ())
            if self.question not in valid:
                raise FaultPlanError(
                    f"{self.kind}: question {self.question!r} is not one it hits; valid: "
                    f"{list(valid)}"
                )
        if self.arm is not None and self.arm not in ("left", "right"):
            raise FaultPlanError(f"{self.kind}: arm {self.arm!r}; valid: ['left', 'right']")
        for name in ("after_s", "delay_s"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise FaultPlanError(f"{self.kind}: {name} must be a finite number >= 0 [s]")
        if not (isinstance(self.probability, int | float) and 0.0 <= self.probability <= 1.0):
            raise FaultPlanError(f"{self.kind}: probability must be in 0..1")
        for name, low in (("nth", 0), ("times", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise FaultPlanError(f"{self.kind}: {name} must be an integer >= {low}")

    @property
    def on_perceiver(self) -> bool:
        """True for a perceiver fault, False for an executor fault."""
        return self.kind in PERCEIVER_FAULTS

    def hits_question(self, question: str) -> bool:
        """Whether this (perceiver) fault applies to ``question``."""
        if not self.on_perceiver:
            return False
        if self.question is not None:
            return question == self.question
        return question in PERCEIVER_FAULTS[self.kind]

    def hits_primitive(self, arm: str, action: str) -> bool:
        """Whether this (executor) fault applies to a primitive of ``arm`` and ``action``."""
        if self.on_perceiver:
            return False
        if self.arm is not None and arm != self.arm:
            return False
        if self.action is not None:
            return action == self.action
        return any(
            (a is None or a == arm) and (x is None or x == action)
            for a, x in EXECUTOR_FAULTS[self.kind]
        )


@dataclass(frozen=True)
class FaultPlan:
    """Faults to inject into one episode (or one command-file run), seeded.

    Attributes:
        faults: The faults.
        seed: Seed of the per-opportunity draws.
    """

    faults: tuple[FaultSpec, ...] = ()
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "faults", tuple(self.faults))

    @classmethod
    def of(cls, *kinds: str, seed: int = 0, **common: Any) -> FaultPlan:
        """A plan with one spec per kind, all with the same options."""
        return cls(tuple(FaultSpec(kind, **common) for kind in kinds), seed)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> FaultPlan:
        """Read a plan from ``{"seed": N, "faults": [{"kind": ...}, ...]}``.

        Raises:
            FaultPlanError: Unknown key or kind, bad value; the message names it.
        """
        if not isinstance(data, Mapping):
            raise FaultPlanError("a fault plan is a JSON object with 'seed' and 'faults'")
        unknown = sorted(set(data) - {"seed", "faults"})
        if unknown:
            raise FaultPlanError(f"unknown keys {unknown}; valid: ['faults', 'seed']")
        seed = data.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise FaultPlanError(f"seed must be an integer, got {seed!r}")
        items = data.get("faults", [])
        if not isinstance(items, Sequence) or isinstance(items, str):
            raise FaultPlanError("faults must be an array of objects")
        specs = []
        for i, item in enumerate(items):
            if not isinstance(item, Mapping):
                raise FaultPlanError(f"faults/{i}: must be an object")
            bad = sorted(set(item) - set(_FIELDS))
            if bad:
                raise FaultPlanError(f"faults/{i}: unknown fields {bad}; valid: {list(_FIELDS)}")
            try:
                specs.append(FaultSpec(**item))
            except TypeError as exc:
                raise FaultPlanError(f"faults/{i}: {exc}") from None
            except FaultPlanError as exc:
                raise FaultPlanError(f"faults/{i}: {exc}") from None
        return cls(tuple(specs), seed)

    def to_json(self) -> dict[str, Any]:
        """The plan as plain JSON."""
        return {"seed": self.seed, "faults": [asdict(f) for f in self.faults]}


@dataclass
class FaultState:
    """Run-time state of a plan: draws, counts and the log of injected faults.

    Args:
        plan: The plan.
    """

    plan: FaultPlan
    log: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._rng = [
            np.random.default_rng([self.plan.seed, i]) for i in range(len(self.plan.faults))
        ]
        self._seen = [0] * len(self.plan.faults)
        self._fired = [0] * len(self.plan.faults)

    def draw(self, index: int, sim_time: float) -> bool:
        """One opportunity for fault ``index`` at ``sim_time`` [s]: does it fire?"""
        spec = self.plan.faults[index]
        if self._fired[index] >= spec.times or sim_time + 1e-9 < spec.after_s:
            return False
        seen = self._seen[index]
        self._seen[index] += 1
        if seen < spec.nth:
            return False
        # Always draw, so whether one opportunity fires never shifts later draws.
        fires = bool(self._rng[index].random() < spec.probability)
        if fires:
            self._fired[index] += 1
        return fires

    def record(self, index: int, sim_time: float, site: str, detail: str) -> dict[str, Any]:
        """Log an injected fault; returns the entry."""
        entry = {
            "kind": self.plan.faults[index].kind,
            "sim_time": round(float(sim_time), 4),
            "site": site,
            "detail": detail,
        }
        self.log.append(entry)
        return entry

    def report(self) -> list[dict[str, Any]]:
        """The injected faults, in order (for the report's ``injected_faults``)."""
        return [dict(e) for e in self.log]
