"""Episode figures: harvest success per difficulty, cycle time per hard truss, speed.

    python benchmarks/bench_episodes.py --seeds 5 --perceiver color --out bench.json

Each seed runs one episode of one truss per difficulty on the generated scene (noise
on) with the CoPickVLM tree, and the numbers are computed from the reports: success
per class (harvested = detached, held, placed in the bin per the simulator), median
cycle time of the harvested trusses and of all, and simulated / wall time.
"""

from __future__ import annotations

import argparse
import json
import statistics

from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--perceiver", default="color")
    ap.add_argument("--tree", default="copick")
    ap.add_argument("--difficulties", default="easy,moderate,hard")
    ap.add_argument("--max-sim", type=float, default=90.0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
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
