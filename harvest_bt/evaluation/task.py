"""The episode function every backend runs, and the wrapper that never lets it raise.

:func:`run_spec` builds the seeded scene (:class:`harvest_bt.episode.MujocoWorld`),
runs the method's tree with its perceiver (:func:`harvest_bt.episode.run_episode`)
and returns the report in the DESIGN format, with the plan of the episode added
(``key``, ``method``, ``episode``) and what the worker measured (``worker``).
:func:`call_episode` runs any such function and turns an exception into an error
outcome, so one broken episode cannot stop a run.
"""

from __future__ import annotations

import os
import resource
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from harvest_bt.evaluation.plan import EpisodeSpec

#: An episode function: a planned episode in, its report (a JSON dict) out.
EpisodeFn = Callable[[EpisodeSpec], dict[str, Any]]


@dataclass(frozen=True)
class EpisodeOutcome:
    """What came back from one episode.

    Attributes:
        key: The episode's key.
        record: Its report (with ``key``, ``method``, ``episode``), or None on error.
        error: ``"ExceptionType: message"`` when the episode raised, else None.
        traceback: The formatted traceback when it raised, else None.
    """

    key: str
    record: dict[str, Any] | None
    error: str | None = None
    traceback: str | None = None

    @property
    def ok(self) -> bool:
        """True when the episode returned a report."""
        return self.record is not None


def max_rss_mb() -> float:
    """Peak resident memory of this process so far [MiB]."""
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024.0 * 1024.0) if sys.platform == "darwin" else rss / 1024.0


def run_spec(spec: EpisodeSpec) -> dict[str, Any]:
    """Run one planned episode on the real simulator and return its report (JSON dict).

    Sets ``MUJOCO_GL=egl`` (unless set) before MuJoCo is first imported here.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    t0, c0 = time.perf_counter(), time.process_time()
    s = spec.settings
    world = MujocoWorld(spec.seed, spec.difficulty, n_plants=s.n_plants, noise=s.noise)
    config = EpisodeConfig(
        seed=spec.seed,
        difficulty=spec.difficulty,  # type: ignore[arg-type]
        perceiver=spec.perceiver,
        tree=spec.tree,
        max_leaf_attempts=s.max_leaf_attempts,
        approach=s.approach,
        max_sim_time_s=s.max_sim_time_s,
    )
    result = run_episode(world, config)
    record = result.report.to_json()
    record["finished"] = bool(result.finished)
    return annotate(record, spec, time.perf_counter() - t0, time.process_time() - c0)


def annotate(
    record: dict[str, Any], spec: EpisodeSpec, wall_s: float, cpu_s: float | None = None
) -> dict[str, Any]:
    """Add the plan of the episode and the worker's measurements to a report dict.

    Args:
        record: The episode's report (JSON dict); changed in place and returned.
        spec: The planned episode.
        wall_s: Wall time of the whole episode, scene building included [s].
        cpu_s: CPU time of this process over the episode [s], if measured.
    """
    record["key"] = spec.key
    record["method"] = spec.method
    record["upper_bound"] = bool(record.get("upper_bound", False) or spec.upper_bound)
    record["episode"] = spec.to_json()
    record["worker"] = {
        "pid": os.getpid(),
        "episode_wall_s": round(wall_s, 4),
        "episode_cpu_s": None if cpu_s is None else round(cpu_s, 4),
        "max_rss_mb": round(max_rss_mb(), 1),
    }
    return record


def call_episode(fn: EpisodeFn, spec: EpisodeSpec) -> EpisodeOutcome:
    """Run ``fn(spec)``; an exception becomes an error outcome (never raised)."""
    try:
        record = fn(spec)
    except Exception as exc:  # noqa: BLE001 - one episode's failure must not stop the run
        return EpisodeOutcome(
            spec.key, None, f"{type(exc).__name__}: {exc}", traceback.format_exc()
        )
    if not isinstance(record, dict):
        return EpisodeOutcome(
            spec.key,
            None,
            f"TypeError: episode function returned {type(record).__name__}, expected a report dict",
        )
    record.setdefault("key", spec.key)
    if record["key"] != spec.key:
        return EpisodeOutcome(
            spec.key, None, f"ValueError: report key {record['key']!r} != planned {spec.key!r}"
        )
    return EpisodeOutcome(spec.key, record)


#: Keys whose values are wall-clock measurements (they differ between runs and
#: machines); everything else in a report depends only on the episode's spec.
WALL_CLOCK_KEYS = frozenset({"latency_ms", "wall_time_s", "perception_wall_s", "worker"})


def outcome_view(record: dict[str, Any]) -> Any:
    """A report without its wall-clock measurements (:data:`WALL_CLOCK_KEYS`).

    Two runs of the same spec, on any backend, give equal views.
    """

    def strip(obj: Any) -> Any:
        if isinstance(obj, dict):
            return {k: strip(v) for k, v in obj.items() if k not in WALL_CLOCK_KEYS}
        if isinstance(obj, list):
            return [strip(v) for v in obj]
        return obj

    return strip(record)
