"""Clean stops on SIGINT and SIGTERM: arms decelerate and hold, outputs stay intact.

:class:`GracefulStop` is a context manager for a command's main loop. Inside it, the
first SIGINT (Ctrl-C) or SIGTERM only sets :attr:`GracefulStop.requested`; the loop
checks it at a safe point (between control periods or tree ticks), cancels the
running primitives (the executor decelerates the arms and holds them, never a jump),
lets the arms settle (:meth:`GracefulStop.settle`), flushes and closes the
recording and writes the report so far, marked ``"interrupted": true`` with the
signal's name. A second signal while stopping raises ``KeyboardInterrupt`` at once.
On leaving the context the previous handlers are restored.

Exit codes of an interrupted command (the shell's convention, 128 + signal number):
:data:`EXIT_SIGINT` (130) and :data:`EXIT_SIGTERM` (143).

:func:`terminate_as_interrupt` makes SIGTERM raise ``KeyboardInterrupt`` (as Ctrl-C
does), for code that already stops cleanly on ``KeyboardInterrupt`` (``harvest-bt
eval``, whose run directory resumes).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

import numpy as np

#: Exit code after SIGINT (128 + 2).
EXIT_SIGINT = 128 + int(signal.SIGINT)
#: Exit code after SIGTERM (128 + 15).
EXIT_SIGTERM = 128 + int(signal.SIGTERM)

#: Signals a :class:`GracefulStop` handles.
STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)

#: The arms count as still below this joint speed [rad/s].
SETTLED_RAD_S = 0.01


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


class GracefulStop:
    """Turn SIGINT/SIGTERM into a stop request checked by the caller's loop.

    Outside the main thread (where Python cannot install handlers) it installs
    nothing and :attr:`requested` stays False unless :meth:`request` is called.

    Args:
        signals: The signals to handle.
    """

    def __init__(self, signals: tuple[signal.Signals, ...] = STOP_SIGNALS) -> None:
        self.signals = signals
        self.signum: int | None = None
        self._previous: dict[int, Any] = {}

    # ----------------------------------------------------------------- handlers
    def __enter__(self) -> GracefulStop:
        if _in_main_thread():
            for s in self.signals:
                self._previous[int(s)] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def release(self) -> None:
        """Restore the previous handlers now (idempotent); e.g. before serving until Ctrl-C."""
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        self._previous.clear()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt(f"second signal {signal.Signals(signum).name} while stopping")
        self.signum = int(signum)

    def request(self, signum: int = int(signal.SIGINT)) -> None:
        """Ask for a stop as if ``signum`` had arrived (tests, GUIs)."""
        if self.signum is None:
            self.signum = int(signum)

    # ----------------------------------------------------------------- state
    @property
    def requested(self) -> bool:
        """True once a stop signal arrived."""
        return self.signum is not None

    @property
    def signal_name(self) -> str | None:
        """``SIGINT`` or ``SIGTERM`` once one arrived, else None."""
        return None if self.signum is None else signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """The documented exit code of the stop (0 when none was requested)."""
        if self.signum is None:
            return 0
        return 128 + self.signum

    def mark(self, report: dict[str, Any]) -> dict[str, Any]:
        """Add ``interrupted`` (and ``signal`` when stopped) to a report dict, in place."""
        report["interrupted"] = self.requested
        if self.requested:
            report["signal"] = self.signal_name
        return report

    # ----------------------------------------------------------------- helpers
    def episode_hook(
        self, config: Any, then: Callable[[Any], None] | None = None
    ) -> Callable[[Any], None]:
        """An ``on_tick`` for :func:`harvest_bt.episode.run_episode` that stops it.

        After a tick on which a stop was requested, it cancels every running
        primitive (the arms decelerate and hold) and ends the episode there: it sets
        ``config.max_sim_time_s`` to the current simulated time, the limit the
        episode loop checks before its next tick, so the episode builds its report
        (``finished`` false) as on a time limit. Call :meth:`settle` afterwards.

        Args:
            config: The episode's :class:`~harvest_bt.episode.EpisodeConfig`.
            then: Another ``on_tick`` to call first, or None.
        """

        def on_tick(runtime: Any) -> None:
            if then is not None:
                then(runtime)
            if self.requested:
                runtime.channel.cancel_all()
                config.max_sim_time_s = min(config.max_sim_time_s, runtime.clock.now())

        return on_tick

    def settle(
        self, executor: Any, max_s: float = 2.0, on_step: Callable[[], None] | None = None
    ) -> float:
        """After a stop, step until the arms are still (they decelerate after a cancel).

        Does nothing when no stop was requested.

        Args:
            executor: The executor whose primitives were cancelled.
            max_s: Most simulated time to step [s].
            on_step: Called after every control period (e.g. to log poses).

        Returns:
            Simulated time stepped [s].
        """
        if not self.requested:
            return 0.0
        return settle_arms(executor, max_s=max_s, on_step=on_step)


def settle_arms(
    executor: Any, max_s: float = 2.0, on_step: Callable[[], None] | None = None
) -> float:
    """Step until every arm joint is slower than :data:`SETTLED_RAD_S` (or ``max_s``).

    Cancel the running primitives first (``executor.cancel``): the arms then
    decelerate smoothly and hold.

    Args:
        executor: A :class:`primitives.executor.Executor`.
        max_s: Most simulated time to step [s].
        on_step: Called after every control period.

    Returns:
        Simulated time stepped [s].
    """
    data = executor.data
    dofs = np.concatenate([executor.ik.arms[a].dofadr for a in ("left", "right")])
    t0 = float(executor.sim_time)
    while float(executor.sim_time) - t0 < max_s:
        executor.step()
        if on_step is not None:
            on_step()
        if float(np.max(np.abs(data.qvel[dofs]))) < SETTLED_RAD_S:
            break
    return float(executor.sim_time) - t0


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises ``KeyboardInterrupt`` (as SIGINT does).

    Outside the main thread it changes nothing.
    """
    if not _in_main_thread():
        yield
        return

    def _raise(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


__all__ = [
    "EXIT_SIGINT",
    "EXIT_SIGTERM",
    "STOP_SIGNALS",
    "GracefulStop",
    "settle_arms",
    "terminate_as_interrupt",
]
