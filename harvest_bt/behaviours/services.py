"""What the nodes are given at ``setup(**kwargs)``: executor, perceiver, clock, ...

py_trees hands the same ``kwargs`` to every node's ``setup``. The runtime passes

- ``executor``: the primitive executor (``primitives.executor.Executor`` or a fake);
- ``perceiver``: a ``harvest_bt.perception.Perceiver``;
- ``observe``: a callable that renders the head camera now and returns an
  ``Observation`` (only rendered images plus calibration);
- ``clock``: the shared :class:`~harvest_bt.behaviours.clock.SimClock`;
- ``channel``: the :class:`~harvest_bt.behaviours.channel.PrimitiveChannel`;
- ``arms``: the :class:`~harvest_bt.behaviours.arms.ArmRegistry`;
- ``decisions``: the :class:`DecisionLog`;
- ``recorder``: the Rerun recorder, or None.

Nodes fetch what they need with :func:`need`, which names the node and the missing
key in its error.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from harvest_bt.behaviours.clock import SimClock
from harvest_bt.behaviours.errors import SetupError


def need(kwargs: dict[str, Any], node: str, *keys: str) -> list[Any]:
    """Fetch ``keys`` from ``setup(**kwargs)``; raise naming the node when one is missing."""
    missing = [k for k in keys if kwargs.get(k) is None]
    if missing:
        given = sorted(k for k in kwargs if kwargs[k] is not None)
        raise SetupError(f"{node}: setup() needs {missing}; keys given: {given}")
    return [kwargs[k] for k in keys]


@dataclass
class Decision:
    """One question a node asked perception, and the answer.

    Attributes:
        tick: Tree tick.
        node: Node class name (``OcclusionCheck``, ...).
        truss: Id of the truss asked about, or "".
        question: ``find_trusses``, ``occlusion``, ``leaf_grasp_point``, ``cut_point``.
        answer: The answer's ``to_json()`` (plus node-added keys), or ``{"error": ...}``.
        latency_ms: The perceiver's reported latency in [ms].
        sim_time: Simulated time in [s].
    """

    tick: int
    node: str
    truss: str
    question: str
    answer: dict[str, Any]
    latency_ms: float
    sim_time: float
    raw: Any = field(default=None, repr=False, compare=False)

    def to_report(self) -> dict[str, Any]:
        """The report's entry: ``tick, node, truss, question, answer, latency_ms``."""
        return {
            "tick": self.tick,
            "node": self.node,
            "truss": self.truss,
            "question": self.question,
            "answer": self.answer,
            "latency_ms": round(float(self.latency_ms), 4),
        }


@dataclass
class DecisionLog:
    """Every perception question of an episode, in order.

    Args:
        clock: The shared clock (tick and sim time of each decision).
    """

    clock: SimClock
    decisions: list[Decision] = field(default_factory=list)
    listeners: list[Callable[[Decision], None]] = field(default_factory=list)
    perception_wall_s: float = 0.0

    def ask(
        self,
        node: str,
        truss: str,
        question: str,
        call: Callable[[], Any],
        extra: dict[str, Any] | None = None,
    ) -> Any:
        """Call the perceiver, log the decision, return the answer.

        Errors from the perceiver are logged as ``{"error": message}`` and re-raised.
        """
        t0 = time.perf_counter()
        try:
            answer = call()
        except Exception as exc:
            self.perception_wall_s += time.perf_counter() - t0
            self.add(node, truss, question, {"error": str(exc)}, 0.0)
            raise
        self.perception_wall_s += time.perf_counter() - t0
        payload = answer.to_json() if hasattr(answer, "to_json") else dict(answer)
        payload.pop("latency_ms", None)
        if extra:
            payload.update(extra)
        self.add(
            node, truss, question, payload, float(getattr(answer, "latency_ms", 0.0)), raw=answer
        )
        return answer

    def add(
        self,
        node: str,
        truss: str,
        question: str,
        answer: dict[str, Any],
        latency_ms: float,
        raw: Any = None,
    ) -> Decision:
        """Append a decision (and tell the listeners, e.g. the recorder).

        ``raw`` is the perceiver's answer object (evidence, images), kept for listeners.
        """
        decision = Decision(
            tick=self.clock.tick,
            node=node,
            truss=truss,
            question=question,
            answer=answer,
            latency_ms=latency_ms,
            sim_time=self.clock.now(),
            raw=raw,
        )
        self.decisions.append(decision)
        for listener in self.listeners:
            listener(decision)
        decision.raw = None  # listeners had it; do not keep every answer's images
        return decision

    def report(self) -> list[dict[str, Any]]:
        """The report's ``decisions`` list."""
        return [d.to_report() for d in self.decisions]
