"""Approach strategies on generated hard scenes (noise on), cut point of each truss.

Per strategy: how often the chosen approach's corridor is free in the depth image,
how often the IK reaches it, the arm's manipulability there and the latency. The
normal approach is checked the same way (corridor + IK) for comparison.

    python benchmarks/bench_approach.py --seeds 100 120
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from harvest_bt.approach import Corridor, DepthOccupancy, OneShotIK, choose_approach
from harvest_bt.approach.primitive_fields import truss_axis_from_frame
from harvest_bt.perception import ColorPerceiver
from harvest_bt.scene import generate, render_observation


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs=2, default=(100, 120))
    args = ap.parse_args()
    rows: dict[str, list[tuple[bool, bool, float, float]]] = {
        "normal": [],
        "candidates": [],
        "templates": [],
    }
    fallbacks = {"candidates": 0, "templates": 0}
    for seed in range(*args.seeds):
        scene = generate(seed, "hard")
        data = scene.make_data()
        obs = render_observation(scene.model, data, noise=True, rng=np.random.default_rng(seed))
        cut = np.array(scene.manifest.trusses[0].cut_point)
        refs = ColorPerceiver().find_trusses(obs).trusses
        box = refs[0].box if refs else None
        axis = truss_axis_from_frame(obs, box)
        occ = DepthOccupancy(obs)
        ik = OneShotIK(scene.model, "left")
        for strategy in rows:
            t0 = time.perf_counter()
            c = choose_approach(
                strategy, obs, cut, arm="left", model=scene.model, data=data, axis=axis, ik=ik
            )
            ms = 1000 * (time.perf_counter() - t0)
            d = np.array(c.direction)
            free = occ.corridor_hits(cut, d, Corridor()) == 0
            reach = ik.solve(data.qpos, cut, d)
            rows[strategy].append((free, reach.reached, reach.manipulability, ms))
            if strategy in fallbacks and "fallback" in c.evidence:
                fallbacks[strategy] += c.evidence["fallback"] == "normal"
    n = args.seeds[1] - args.seeds[0]
    print(
        f"approach to the true cut point, left arm, hard seeds {args.seeds[0]}-"
        f"{args.seeds[1] - 1} ({n} trusses, noise on)"
    )
    print(
        "| strategy | corridor free | IK reached | free and reached | median manipulability "
        "| median ms | no feasible pose |"
    )
    print("|---|---|---|---|---|---|---|")
    for strategy, r in rows.items():
        a = np.array(r, dtype=float)
        both = (a[:, 0] > 0) & (a[:, 1] > 0)
        print(
            f"| {strategy} | {a[:, 0].mean():.0%} | {a[:, 1].mean():.0%} | {both.mean():.0%} | "
            f"{np.median(a[:, 2]):.4f} | {np.median(a[:, 3]):.0f} | "
            f"{fallbacks.get(strategy, '-')} |"
        )


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"wall {time.perf_counter() - t0:.0f} s")
