"""Evaluation throughput: episodes per minute with 1 and 2 workers, memory per worker.

    python benchmarks/bench_eval.py --episodes 4 --difficulty easy,hard --tree copick \
        --max-sim 30 --workers 1,2 [--backend local|ray] [--out bench_eval.json]

Runs the same plan (real episodes: MuJoCo, mink, rendered images) once per worker
count on the chosen backend and reports, per run: wall time (pool start-up included),
episodes per minute, the steady rate (from the W-th finished episode to the last, so
worker start-up is left out), the speed-up over one worker, the peak RSS of every
worker process (from the reports) and whether every run gave the same outcomes.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.evaluation import (  # noqa: E402
    EvalSettings,
    make_backend,
    make_plan,
    outcome_view,
    parse_difficulties,
    parse_methods,
)
from harvest_bt.evaluation.task import run_spec  # noqa: E402


def measure(plan, backend) -> dict:
    t0 = time.perf_counter()
    arrivals = []
    records = {}
    errors = {}
    for outcome in backend.run(run_spec, plan):
        arrivals.append(time.perf_counter() - t0)
        if outcome.record is not None:
            records[outcome.key] = outcome.record
        else:
            errors[outcome.key] = outcome.error
    wall = time.perf_counter() - t0
    w = backend.workers
    steady = None
    if len(arrivals) > w and arrivals[-1] > arrivals[w - 1]:
        steady = 60.0 * (len(arrivals) - w) / (arrivals[-1] - arrivals[w - 1])
    rss: dict[int, float] = {}
    for r in records.values():
        pid = r["worker"]["pid"]
        rss[pid] = max(rss.get(pid, 0.0), r["worker"]["max_rss_mb"])
    return {
        "backend": backend.name,
        "workers": w,
        "episodes": len(plan),
        "errors": errors,
        "wall_s": round(wall, 2),
        "episodes_per_min": round(60.0 * len(plan) / wall, 2),
        "steady_episodes_per_min": None if steady is None else round(steady, 2),
        "episode_wall_s_mean": round(
            sum(r["worker"]["episode_wall_s"] for r in records.values()) / max(1, len(records)),
            3,
        ),
        "episode_cpu_s_mean": round(
            sum(r["worker"]["episode_cpu_s"] or 0.0 for r in records.values())
            / max(1, len(records)),
            3,
        ),
        # CPU seconds of episodes per wall second: W when W workers each had a core
        "busy_cores": round(
            sum(r["worker"]["episode_cpu_s"] or 0.0 for r in records.values()) / wall, 2
        ),
        "load_avg_1min": round(os.getloadavg()[0], 2),
        "worker_max_rss_mb": sorted(rss.values()),
        "views": {k: outcome_view(v) for k, v in records.items()},
    }


def first_difference(a, b, path=""):
    """Path and values of the first difference between two JSON values, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            d = first_difference(a.get(k), b.get(k), f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        for i, (x, y) in enumerate(zip(a, b, strict=False)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None if len(a) == len(b) else (f"{path} length", len(a), len(b))
    return None if a == b else (path, a, b)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=4, help="seeds per difficulty per method")
    ap.add_argument("--difficulty", default="easy,hard")
    ap.add_argument("--tree", default="copick")
    ap.add_argument("--perceiver", default="color")
    ap.add_argument("--max-sim", type=float, default=30.0)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--backend", default="local")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    settings = EvalSettings(perceiver=args.perceiver, max_sim_time_s=args.max_sim)
    plan = make_plan(
        args.episodes, parse_difficulties(args.difficulty), parse_methods(args.tree), 0, settings
    )
    runs = []
    for w in [int(x) for x in args.workers.split(",")]:
        run = measure(plan, make_backend(args.backend, w))
        runs.append(run)
        shown = {k: v for k, v in run.items() if k != "views"}
        print(json.dumps(shown), flush=True)
    base = runs[0]
    same = all(r["views"] == base["views"] for r in runs[1:])
    differences = {
        f"workers={r['workers']}:{k}": first_difference(base["views"][k], v)
        for r in runs[1:]
        for k, v in r["views"].items()
        if k in base["views"] and v != base["views"][k]
    }
    result = {
        "plan": {"episodes": len(plan), "settings": settings.to_json(), "tree": args.tree},
        "runs": [{k: v for k, v in r.items() if k != "views"} for r in runs],
        "speedup_vs_first": [
            round(r["episodes_per_min"] / base["episodes_per_min"], 3) for r in runs
        ],
        "steady_speedup_vs_first": [
            None
            if not (r["steady_episodes_per_min"] and base["steady_episodes_per_min"])
            else round(r["steady_episodes_per_min"] / base["steady_episodes_per_min"], 3)
            for r in runs
        ],
        "identical_outcomes": same,
        "differences": differences,
        "cpu_count": os.cpu_count(),
        "load_avg_1min_after": round(os.getloadavg()[0], 2),
    }
    print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=2))
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
