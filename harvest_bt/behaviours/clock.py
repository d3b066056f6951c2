"""One simulation clock behind every timer of the tree, and a sim-time timeout.

py_trees' own :class:`py_trees.decorators.Timeout` reads ``time.monotonic()`` (wall
time). A tree that drives a simulator must time out in *simulated* seconds, or a slow
machine fails runs that a fast one passes. :class:`SimClock` reads the executor's
``sim_time`` and counts tree ticks; :class:`SimTimeout` is the sim-time decorator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import py_trees
from py_trees import common

from harvest_bt.behaviours.errors import SetupError


class SimClock:
    """Simulated time and tick count, shared by every node of one tree.

    Args:
        source: Callable returning the simulated time in [s] (usually
            ``lambda: executor.sim_time``).
    """

    def __init__(self, source: Callable[[], float]) -> None:
        if not callable(source):
            raise SetupError(f"SimClock source must be callable, got {type(source).__name__}")
        self._source = source
        self.tick = 0

    @classmethod
    def from_executor(cls, executor: Any) -> SimClock:
        """A clock that reads ``executor.sim_time`` in [s]."""
        if not hasattr(executor, "sim_time"):
            raise SetupError(
                f"executor {type(executor).__name__} has no 'sim_time' attribute; "
                "an Executor (primitives.executor) or a FakeExecutor is expected"
            )
        return cls(lambda: float(executor.sim_time))

    def now(self) -> float:
        """Simulated time in [s]."""
        return float(self._source())


def clock_from(kwargs: dict[str, Any], node: str) -> SimClock:
    """Fetch the clock from ``setup(**kwargs)`` or raise naming the node."""
    clock = kwargs.get("clock")
    if not isinstance(clock, SimClock):
        raise SetupError(
            f"{node}: setup() needs clock=SimClock(...), got {type(clock).__name__}; "
            f"keys given: {sorted(kwargs)}"
        )
    return clock


class SimTimeout(py_trees.decorators.Decorator):
    """Fail the child when it runs longer than ``duration`` simulated seconds.

    The child is stopped with INVALID (its primitives are cancelled by its own
    ``terminate``) and the decorator returns FAILURE with ``feedback_message``
    ``"timed out after D s (sim)"``.

    With ``pause_while_retracting``, time during which that arm is still retracting
    from an earlier branch (``ArmRegistry`` phase ``stopping`` or ``retracting``) does
    not count: a leaf attempt's window starts when its hand is free to move.

    Args:
        name: Node name.
        child: The decorated behaviour or subtree.
        duration: Time limit in [s] of simulated time, > 0.
        pause_while_retracting: An arm whose retraction pauses the window, or None.
    """

    def __init__(
        self,
        name: str,
        child: py_trees.behaviour.Behaviour,
        duration: float,
        pause_while_retracting: str | None = None,
    ) -> None:
        super().__init__(name=name, child=child)
        if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
            raise SetupError(f"{name}: duration must be a finite number > 0 [s], got {duration!r}")
        self.duration = float(duration)
        self.clock: SimClock | None = None
        self.start_time = 0.0
        self.pause_arm = pause_while_retracting
        self.arms: Any = None
        self._elapsed = 0.0
        self._last = 0.0

    def setup(self, **kwargs: Any) -> None:
        """Take the shared :class:`SimClock` from ``kwargs['clock']`` (and ``arms``)."""
        self.clock = clock_from(kwargs, self.name)
        self.arms = kwargs.get("arms")

    def initialise(self) -> None:
        """Start the sim-time window."""
        if self.clock is None:
            raise SetupError(f"{self.name}: setup(clock=...) was not called before ticking")
        self.start_time = self.clock.now()
        self._last = self.start_time
        self._elapsed = 0.0
        self.feedback_message = ""

    def _paused(self) -> bool:
        if self.pause_arm is None or self.arms is None:
            return False
        return self.arms.phase(self.pause_arm) in ("stopping", "retracting")

    def update(self) -> common.Status:
        """Fail on timeout, else mirror the child's status."""
        if self.clock is None:
            raise SetupError(f"{self.name}: setup(clock=...) was not called before ticking")
        now = self.clock.now()
        if not self._paused():
            self._elapsed += now - self._last
        self._last = now
        elapsed = self._elapsed
        if self.decorated.status == common.Status.RUNNING and elapsed > self.duration:
            self.feedback_message = f"timed out after {self.duration:g} s (sim)"
            self.decorated.stop(common.Status.INVALID)
            return common.Status.FAILURE
        if self.decorated.status == common.Status.RUNNING:
            self.feedback_message = f"{self.duration - elapsed:.2f} s (sim) left"
        return self.decorated.status
