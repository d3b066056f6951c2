"""Episode figures: harvest success per difficulty, cycle time per hard truss, speed.

    python benchmarks/bench_episodes.py --seeds 5 --perceiver color --out bench.json

Each seed runs one episode of one truss per difficulty on the generated scene (noise
on) with the CoPickVLM tree, and the numbers are computed from the reports: success
per class (harvested = detached, held, placed in the bin per the simulator), median
cycle time of the harvested trusses and of all, and simulated / wall time.

``--speed`` instead times whole episodes as the issue's figure counts them (perception
and recording included): the demo's episode (``harvest-bt demo``: mixed, seed 0, colour
perceiver, a Rerun recording to a file) and hard episodes (``--speed-seeds``, default
0) with a recording, ``--repeat`` times each, interleaved. Each run's wall and process
CPU time cover ``run_episode`` and closing the recorder (the rows it still buffers are
written then); the executor's control steps are timed apart (``Executor.step``), so the
rest (tree, perception, rendering, recording) shows on its own::

    python benchmarks/bench_episodes.py --speed --repeat 3 [--speed-seeds 0,1,2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode


def timed_episode(difficulty: str, seed: int, rrd: Path | None) -> dict[str, Any]:
    """One episode as ``harvest-bt demo`` runs it; times, outcomes and the executor's share.

    Args:
        difficulty: ``mixed`` (the demo's scene), ``easy``, ``moderate`` or ``hard``.
        seed: Scene seed.
        rrd: Write a Rerun recording here, or None for no recording.
    """
    from harvest_bt.recording import Recorder

    world = MujocoWorld(seed, difficulty)
    config = EpisodeConfig(seed=seed, difficulty=difficulty, max_sim_time_s=300.0)
    spent = [0.0, 0.0]  # wall, CPU of this thread in Executor.step
    step = world.executor.step

    def timed_step() -> None:
        w, c = time.perf_counter(), time.thread_time()
        step()
        spent[0] += time.perf_counter() - w
        spent[1] += time.thread_time() - c

    world.executor.step = timed_step  # type: ignore[method-assign]
    load = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    recorder = Recorder.create(rrd=rrd) if rrd is not None else None
    try:
        report = run_episode(world, config, recorder=recorder).report
    finally:
        if recorder is not None:
            recorder.close()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    sim = float(report.totals.sim_time_s)
    return {
        "difficulty": difficulty,
        "seed": seed,
        "recording": rrd is not None,
        "outcomes": [t.outcome for t in report.trusses],
        "sim_s": sim,
        "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3),
        "x_real_time_wall": round(sim / wall, 2),
        "x_real_time_cpu": round(sim / cpu, 2),
        "executor_step_wall_s": round(spent[0], 3),
        "executor_step_cpu_s": round(spent[1], 3),
        "rest_cpu_s": round(cpu - spent[1], 3),
        "rrd_mb": round(rrd.stat().st_size / 1e6, 2) if rrd is not None else None,
        "load_1min": round(load, 2),
    }


def speed(args: argparse.Namespace) -> int:
    """The ``--speed`` figures: real-time factors of the demo's and hard episodes."""
    cases = [("mixed", 0)] + [("hard", int(s)) for s in args.speed_seeds.split(",") if s]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeat):
            for difficulty, seed in cases:
                rrd = None if args.no_rrd else Path(tmp) / f"{difficulty}{seed}_{r}.rrd"
                rows.append(timed_episode(difficulty, seed, rrd))
                print(json.dumps(rows[-1]), flush=True)
    print(
        "| episode | sim s | wall s | x real time (wall) | CPU s | x real time (CPU) | "
        "executor steps CPU s | rest CPU s | load |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for difficulty, seed in cases:
        rs = [r for r in rows if (r["difficulty"], r["seed"]) == (difficulty, seed)]
        best = min(rs, key=lambda r: r["wall_s"])
        med_cpu = statistics.median(r["cpu_s"] for r in rs)
        label = "demo (mixed 0)" if difficulty == "mixed" else f"{difficulty} {seed}"
        print(
            f"| {label} | {best['sim_s']:.1f} | {best['wall_s']:.2f} (best of {len(rs)}) | "
            f"{best['sim_s'] / best['wall_s']:.1f} | {med_cpu:.2f} (median) | "
            f"{best['sim_s'] / med_cpu:.1f} | "
            f"{statistics.median(r['executor_step_cpu_s'] for r in rs):.2f} | "
            f"{statistics.median(r['rest_cpu_s'] for r in rs):.2f} | "
            f"{min(r['load_1min'] for r in rs):.1f}-{max(r['load_1min'] for r in rs):.1f} |"
        )
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"rows": rows}, f, indent=2)
    return 0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--perceiver", default="color")
    ap.add_argument("--tree", default="copick")
    ap.add_argument("--difficulties", default="easy,moderate,hard")
    ap.add_argument("--max-sim", type=float, default=90.0)
    ap.add_argument("--out", default=None)
    ap.add_argument("--speed", action="store_true", help="time the demo's and hard episodes")
    ap.add_argument("--speed-seeds", default="0", help="hard seeds for --speed (e.g. 0,1,2)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each --speed episode")
    ap.add_argument("--no-rrd", action="store_true", help="--speed without a recording")
    args = ap.parse_args()
    if args.speed:
        return speed(args)
    rows = []
    for difficulty in args.difficulties.split(","):
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            world = MujocoWorld(seed, difficulty)
            cfg = EpisodeConfig(
                seed=seed,
                difficulty=difficulty,
                perceiver=args.perceiver,
                tree=args.tree,
                max_sim_time_s=args.max_sim,
            )
            rep = run_episode(world, cfg).report
            t = rep.trusses[0]
            rows.append(
                {
                    "difficulty": difficulty,
                    "seed": seed,
                    "outcome": t.outcome,
                    "reason": t.reason,
                    "cycle_time_s": t.cycle_time_s,
                    "sim_s": rep.totals.sim_time_s,
                    "wall_s": rep.totals.wall_time_s,
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    summary = {}
    for difficulty in args.difficulties.split(","):
        rs = [r for r in rows if r["difficulty"] == difficulty]
        ok = [r for r in rs if r["outcome"] == "harvested"]
        cycles = [r["cycle_time_s"] for r in ok]
        every = [r["cycle_time_s"] for r in rs if r["cycle_time_s"] is not None]
        summary[difficulty] = {
            "episodes": len(rs),
            "harvested": len(ok),
            "success": len(ok) / len(rs) if rs else 0.0,
            "median_cycle_s_harvested": statistics.median(cycles) if cycles else None,
            "median_cycle_s_all": statistics.median(every) if every else None,
            "real_time_factor": sum(r["sim_s"] for r in rs)
            / max(sum(r["wall_s"] for r in rs), 1e-9),
            "reasons": {k: sum(r["reason"] == k for r in rs) for k in {r["reason"] for r in rs}},
        }
    print(json.dumps(summary, indent=2))
    print("| class | episodes | harvested | success | cycle s (harvested) | x real time |")
    print("|---|---|---|---|---|---|")
    for difficulty, row in summary.items():
        cyc = row["median_cycle_s_harvested"]
        print(
            f"| {difficulty} | {row['episodes']} | {row['harvested']} | {row['success']:.0%} | "
            f"{'-' if cyc is None else f'{cyc:.1f}'} | {row['real_time_factor']:.1f} |"
        )
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"rows": rows, "summary": summary}, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
