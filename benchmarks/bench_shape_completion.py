"""Shape completion accuracy on generated hard scenes (noise on).

Prints (1) fruit centre error [mm] against the true visible fraction (bins), and
(2) cut-point error [mm] on hard trusses: Eq. 7 with completion, the same rule on the
visible points only, and the colour perceiver's own Q3 answer.

    python benchmarks/bench_shape_completion.py --seeds 100 130
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from harvest_bt.perception import ColorPerceiver, PerceptionError
from harvest_bt.perception.shape_completion import (
    complete_truss,
    disc_mask,
    visible_only_cut_point,
)
from harvest_bt.scene import CameraRenderer, generate, render_observation


def truss_box(refs, truss):
    mean = np.array(truss.fruit_centres).mean(axis=0)
    refs = sorted(refs, key=lambda r: np.linalg.norm(np.array(r.position) - mean))
    p0 = np.array(refs[0].position)
    boxes = [r.box for r in refs if np.linalg.norm(np.array(r.position) - p0) < 0.12]
    near = min(refs, key=lambda r: np.linalg.norm(np.array(r.position) - mean))
    box = tuple(f(b[i] for b in boxes) for i, f in enumerate((min, min, max, max)))
    return box, near


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs=2, default=(100, 130))
    args = ap.parse_args()
    fruit_rows, cut_rows, times = [], [], []
    perceiver = ColorPerceiver()
    for seed in range(*args.seeds):
        scene = generate(seed, "hard")
        data = scene.make_data()
        obs = render_observation(scene.model, data, noise=True, rng=np.random.default_rng(seed))
        seg, _ = CameraRenderer(scene.model, "head/rgbd", 640, 480).segmentation(data)
        truss = scene.manifest.trusses[0]
        refs = perceiver.find_trusses(obs).trusses
        if not refs:
            continue
        box, near = truss_box(refs, truss)
        truth = np.array(truss.cut_point)
        row = {}
        try:
            shape = complete_truss(obs, box)
            times.append(shape.latency_ms)
            row["completion"] = np.linalg.norm(np.array(shape.cut_point) - truth)
            centres = np.array(truss.fruit_centres)
            for fit in shape.fruits:
                k = int(np.argmin(np.linalg.norm(centres - fit.centre, axis=1)))
                gid = scene.model.geom(truss.fruit_geoms[k]).id
                disc = disc_mask(obs, centres[k], truss.fruit_radii[k])
                vis = float((seg == gid).sum() / max(1, disc.sum()))
                err = float(np.linalg.norm(centres[k] - np.array(fit.centre)))
                fruit_rows.append((vis, err, fit.visible_fraction))
        except PerceptionError:
            row["completion"] = np.nan
        try:
            row["visible_only"] = np.linalg.norm(visible_only_cut_point(obs, box)[1] - truth)
        except PerceptionError:
            row["visible_only"] = np.nan
        try:
            row["color_q3"] = np.linalg.norm(np.array(perceiver.cut_point(obs, near).point) - truth)
        except PerceptionError:
            row["color_q3"] = np.nan
        cut_rows.append(row)
    f = np.array(fruit_rows)
    print(
        f"fruit centre error vs true visible fraction ({len(f)} fitted fruits, "
        f"seeds {args.seeds[0]}-{args.seeds[1] - 1}, hard, noise on)"
    )
    print("| visible | n | median mm | p90 mm | |est - true| visible |")
    print("|---|---|---|---|---|")
    for lo in np.arange(0.0, 1.0, 0.2):
        s = f[(f[:, 0] >= lo) & (f[:, 0] < lo + 0.2)]
        if len(s):
            print(
                f"| {lo:.1f}-{lo + 0.2:.1f} | {len(s)} | {1000 * np.median(s[:, 1]):.1f} | "
                f"{1000 * np.percentile(s[:, 1], 90):.1f} | "
                f"{np.median(abs(s[:, 2] - s[:, 0])):.2f} |"
            )
    print(f"\ncut point error on hard trusses ({len(cut_rows)} trusses)")
    print("| method | answered | median mm | p90 mm | within 20 mm |")
    print("|---|---|---|---|---|")
    for key in ("completion", "visible_only", "color_q3"):
        e = np.array([r[key] for r in cut_rows], dtype=float)
        ok = e[np.isfinite(e)]
        print(
            f"| {key} | {len(ok)}/{len(e)} | {1000 * np.median(ok):.1f} | "
            f"{1000 * np.percentile(ok, 90):.1f} | {np.mean(ok < 0.02):.0%} |"
        )
    print(f"\ncompletion latency: median {np.median(times):.0f} ms")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"wall {time.perf_counter() - t0:.0f} s")
