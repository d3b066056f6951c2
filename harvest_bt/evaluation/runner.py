"""Run a plan into a directory: progress bar, durable results, resume, summary.

:func:`run_evaluation` reads what ``DIR/results.jsonl`` already holds, runs only the
planned episodes whose keys are missing, appends each report the moment it finishes
(flush + fsync), and writes the summary of the plan's finished episodes at the end,
also after an interrupt. Run it again with the same options to resume: every episode
ends up in ``results.jsonl`` exactly once. An episode that raised is logged in
``errors.jsonl`` and retried by the next run.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from harvest_bt.evaluation.backends import Backend
from harvest_bt.evaluation.errors import EvaluationError
from harvest_bt.evaluation.plan import EpisodeSpec
from harvest_bt.evaluation.results import RunDir
from harvest_bt.evaluation.summary import build_summary, write_summary
from harvest_bt.evaluation.task import EpisodeFn, EpisodeOutcome, run_spec


@dataclass
class RunReport:
    """What a call of :func:`run_evaluation` did.

    Attributes:
        planned: Episodes in the plan.
        resumed: Planned episodes already in ``results.jsonl`` at the start.
        ran: Episodes finished (with a report) by this call.
        errors: Episodes that raised in this call (keys and messages).
        interrupted: True when stopped by KeyboardInterrupt before the plan was done.
        wall_s: Wall time of this call [s].
        records: The plan's reports, by key (resumed and new).
        summary_paths: The summary files written.
    """

    planned: int
    resumed: int
    ran: int = 0
    errors: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    wall_s: float = 0.0
    records: dict[str, dict[str, Any]] = field(default_factory=dict)
    summary_paths: list[Path] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        """True when every planned episode has a report."""
        return len(self.records) == self.planned


def _success(records: dict[str, dict[str, Any]]) -> tuple[int, int]:
    harvested = trusses = 0
    for rec in records.values():
        for t in rec.get("trusses", []):
            trusses += 1
            harvested += t.get("outcome") == "harvested"
    return harvested, trusses


def run_evaluation(
    plan: list[EpisodeSpec],
    out_dir: str | Path,
    backend: Backend,
    episode_fn: EpisodeFn = run_spec,
    progress: bool = True,
    command: str | None = None,
) -> RunReport:
    """Run the plan's missing episodes into ``out_dir`` and summarise the plan.

    Args:
        plan: Episodes (distinct keys, one settings object).
        out_dir: Run directory (created; resumed when it holds results).
        backend: Where episodes run.
        episode_fn: The episode function (module level, picklable); the real one by
            default.
        progress: Show a tqdm bar on stderr (ETA and running success rate).
        command: The command line, recorded in the summary.

    Raises:
        EvaluationError: Duplicate keys, mixed settings, a directory holding another
            run's settings or locked by another run, an unreadable results line.
    """
    keys = [s.key for s in plan]
    if len(set(keys)) != len(keys):
        raise EvaluationError("the plan holds duplicate episode keys")
    if len({s.settings for s in plan}) > 1:
        raise EvaluationError("every episode of a plan must share one EvalSettings")
    settings = plan[0].settings.to_json() if plan else {}
    t0 = time.perf_counter()
    with RunDir(out_dir) as run_dir:
        run_dir.check_settings(settings)
        held = run_dir.load()
        planned_keys = set(keys)
        records = {k: v for k, v in held.items() if k in planned_keys}
        todo = [s for s in plan if s.key not in records]
        report = RunReport(planned=len(plan), resumed=len(records), records=records)
        bar = _progress(len(plan), len(records), backend, progress)
        try:
            for outcome in backend.run(episode_fn, todo):
                _store(run_dir, outcome, report)
                if bar is not None:
                    h, n = _success(records)
                    bar.set_postfix_str(
                        f"success {100 * h / n:.0f}% of {n} trusses"
                        + (f", {len(report.errors)} errors" if report.errors else ""),
                        refresh=False,
                    )
                    bar.update(1)
        except KeyboardInterrupt:
            report.interrupted = True
        finally:
            if bar is not None:
                bar.close()
        report.wall_s = time.perf_counter() - t0
        ordered = [records[k] for k in keys if k in records]
        summary = build_summary(
            ordered,
            settings,
            planned=len(plan),
            errors=len(report.errors),
            command=command,
            extra={
                "backend": backend.name,
                "workers": backend.workers,
                "outside_plan": len(held) - report.resumed,
                "this_call": {
                    "ran": report.ran,
                    "wall_s": round(report.wall_s, 2),
                    "episodes_per_min": round(60.0 * report.ran / report.wall_s, 2)
                    if report.wall_s > 0
                    else None,
                },
            },
        )
        report.summary_paths = write_summary(run_dir.path, summary)
    return report


def _store(run_dir: RunDir, outcome: EpisodeOutcome, report: RunReport) -> None:
    """Append a finished report (or log an error); never store a key twice."""
    if outcome.key in report.records:
        return
    if outcome.record is not None:
        try:
            run_dir.append(outcome.record)
        except (TypeError, ValueError) as exc:  # not JSON (NaN, objects)
            outcome = EpisodeOutcome(outcome.key, None, f"report is not JSON: {exc}")
        else:
            report.records[outcome.key] = outcome.record
            report.ran += 1
            return
    report.errors[outcome.key] = outcome.error or "unknown error"
    run_dir.append_error(
        {
            "key": outcome.key,
            "error": outcome.error,
            "traceback": outcome.traceback,
            "time": time.time(),
        }
    )


def _progress(total: int, done: int, backend: Backend, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=done,
        unit="ep",
        desc=f"eval ({backend.name}, {backend.workers} worker{'s' if backend.workers > 1 else ''})",
        file=sys.stderr,
        dynamic_ncols=True,
        smoothing=0.1,
    )
