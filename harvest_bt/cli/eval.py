"""``harvest-bt eval``: many seeded episodes in parallel, with a summary table and plot.

Runs ``--episodes`` seeds (from ``--seed-start``) per difficulty per method on a local
process pool or Ray, appends each report to ``DIR/results.jsonl`` as it finishes and
writes ``summary.json``, ``summary.md`` and ``summary.png``. Run the same command
again to resume an interrupted run.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from typing import Any

from harvest_bt.episode import APPROACHES, PERCEIVERS
from primitives.exceptions import HarvestBTError


def register(subparsers: Any) -> None:
    """Add the ``eval`` sub-command."""
    from harvest_bt.evaluation.backends import BACKENDS
    from harvest_bt.evaluation.methods import METHODS

    methods = ", ".join(f"{m.name} ({m.description})" for m in METHODS.values())
    p = subparsers.add_parser(
        "eval",
        help="run many seeded episodes (local pool or Ray), write results and a summary",
        description="Run seeded episodes per difficulty and method in parallel with a "
        "progress bar; write DIR/results.jsonl (one report per episode, as each finishes), "
        "summary.json, summary.md and summary.png. The same command resumes an "
        "interrupted run. Methods: " + methods + ".",
    )
    p.add_argument("--episodes", type=int, default=10, help="seeds per difficulty per method")
    p.add_argument("--difficulty", default="easy,moderate,hard", help="comma list")
    p.add_argument("--seed-start", type=int, default=0)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--backend", choices=BACKENDS, default="local")
    p.add_argument("--ray-address", default=None, help="join this Ray cluster (ray backend)")
    p.add_argument(
        "--start-method",
        choices=("spawn", "forkserver"),
        default="spawn",
        help="local pool's worker start method",
    )
    p.add_argument(
        "--max-tasks-per-child",
        type=int,
        default=50,
        help="local pool: fresh worker after this many episodes (bounds memory); 0: never",
    )
    p.add_argument("--perceiver", choices=PERCEIVERS, default="color")
    p.add_argument(
        "--tree", default="copick", help=f"comma list of methods; valid: {','.join(METHODS)}"
    )
    p.add_argument("--approach", choices=APPROACHES, default="normal")
    p.add_argument("--max-sim-time", type=float, default=90.0, help="[s] per episode")
    p.add_argument("--max-leaf-attempts", type=int, default=4)
    p.add_argument("--plants", type=int, default=1, help="plants (one truss each) per scene")
    p.add_argument("--no-noise", action="store_true", help="sensor noise off")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--out", required=True, help="run directory (resumed if it holds results)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the evaluation.

    Returns:
        0 when every episode has a report, 1 if some failed, 130 if interrupted (SIGINT
        or SIGTERM), 2 on bad options.
    """
    from harvest_bt.evaluation import (
        EvalSettings,
        check_settings,
        make_backend,
        make_plan,
        parse_difficulties,
        parse_methods,
        run_evaluation,
    )

    try:
        settings = EvalSettings(
            perceiver=args.perceiver,
            approach=args.approach,
            max_sim_time_s=args.max_sim_time,
            max_leaf_attempts=args.max_leaf_attempts,
            n_plants=args.plants,
            noise=not args.no_noise,
        )
        methods = parse_methods(args.tree)
        check_settings(settings, methods)
        plan = make_plan(
            args.episodes, parse_difficulties(args.difficulty), methods, args.seed_start, settings
        )
        backend = make_backend(
            args.backend,
            args.workers,
            args.ray_address,
            start_method=args.start_method,
            max_tasks_per_child=args.max_tasks_per_child or None,
        )
        command = "harvest-bt eval " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        from harvest_bt.signals import terminate_as_interrupt

        with terminate_as_interrupt():  # SIGTERM stops like Ctrl-C: summary written, resumable
            result = run_evaluation(
                plan, args.out, backend, progress=not args.no_progress, command=command
            )
    except HarvestBTError as exc:
        print(f"harvest-bt eval: {exc}", file=sys.stderr)
        return 2
    md = (result.summary_paths[1]).read_text(encoding="utf-8")
    print(md)
    print(
        f"{len(result.records)}/{result.planned} episodes done ({result.resumed} resumed, "
        f"{result.ran} run now in {result.wall_s:.1f} s, {len(result.errors)} errors)"
    )
    for key, err in list(result.errors.items())[:10]:
        print(f"  error {key}: {err}", file=sys.stderr)
    print("written: " + ", ".join(str(p) for p in result.summary_paths))
    if result.interrupted:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    return 0 if result.complete and not result.errors else 1
