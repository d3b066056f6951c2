"""Scene figures: generate+compile a one-plant scene, head camera RGB+depth at 640x480.

``python benchmarks/bench_scene.py`` prints the medians (with the load average, the
machine being shared); ``--frames N`` sets the frames per camera figure (default 200),
``--profile`` splits the noisy frame into its stages. ``--sweep`` generates seeds 0-29
of every class (easy, moderate, hard, the mixed list, the seeded mix) for 1-3 plants x
1-2 trusses per plant and checks the measured occlusion of every truss against its
class (``--plants 3 --trusses 2`` for one combination only).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable

import mujoco
import numpy as np

from harvest_bt.scene import HeadCamera, NoiseModel, SceneError, generate, in_class

CLASSES = ("easy", "moderate", "hard", "mixed", "seeded-mix")


def _median_ms(fn: Callable[[], object], n: int) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load {one:.2f} {five:.2f} {fifteen:.2f}"


def figures(frames: int, profile: bool) -> None:
    """Generation and camera medians."""
    generate(0, "easy")  # GL context and first render context
    rows = []
    for diff in ("easy", "moderate", "hard"):
        seeds = iter(range(100, 200))

        def one(seeds=seeds, diff=diff) -> None:  # noqa: ANN001
            generate(next(seeds), diff)

        rows.append((f"generate+compile 1 plant ({diff})", _median_ms(one, 15), 300.0))
    scene = generate(3, "hard")
    data = scene.make_data()
    cameras = {
        "head camera RGB+depth 640x480, no noise": HeadCamera(scene.model, noise=False),
        "head camera RGB+depth 640x480, noise": HeadCamera(scene.model, noise=True),
        "  the same with 4x anti-aliasing (samples=None)": HeadCamera(
            scene.model, noise=True, samples=None
        ),
    }
    times: dict[str, list[float]] = {name: [] for name in cameras}
    for cam in cameras.values():
        cam.observe(data)
    # Interleaved, so that all see the same machine load.
    for _ in range(frames):
        for name, cam in cameras.items():
            t = time.perf_counter()
            cam.observe(data)
            times[name].append((time.perf_counter() - t) * 1000)
    for name, ts in times.items():
        rows.append((name, statistics.median(ts), 20.0))
    noisy = cameras["head camera RGB+depth 640x480, noise"]
    if profile:
        r = noisy.renderer
        option = mujoco.MjvOption()
        rgb, depth = r.rgbd(data)
        nm, rng = NoiseModel(), np.random.default_rng(0)
        stages = {
            "  render + read pixels": lambda: r._render(data, option, False),
            "  flip + linear depth": lambda: (np.flipud(r._rgb).copy(), r._linear_depth()),
            "  colour noise": lambda: nm.apply_color(rgb, rng),
            "  depth noise": lambda: nm.apply_depth(depth, rng),
        }
        for name, fn in stages.items():
            rows.append((name, _median_ms(fn, frames), float("nan")))
    print(f"{'figure':48s} {'median ms':>10s} {'target ms':>10s}   ({_load()}, {frames} frames)")
    for name, ms, target in rows:
        print(f"{name:48s} {ms:10.2f} {target:10.1f}")


def sweep(plants: list[int], trusses: list[int], seeds: range) -> int:
    """Generate every combination; returns the number of failures."""
    failures = 0
    for n_plants in plants:
        for per_plant in trusses:
            n = n_plants * per_plant
            times, attempts, fallback = [], [], 0
            for cls in CLASSES:
                for seed in seeds:
                    if cls == "mixed":
                        diff = [("easy", "moderate", "hard")[k % 3] for k in range(n)]
                    else:
                        diff = None if cls == "seeded-mix" else cls
                    t = time.perf_counter()
                    try:
                        scene = generate(seed, diff, n_plants=n_plants, trusses_per_plant=per_plant)
                    except SceneError as exc:
                        failures += 1
                        print(f"FAIL {n_plants}x{per_plant} {cls} seed {seed}: {exc}")
                        continue
                    times.append(time.perf_counter() - t)
                    attempts.append(scene.manifest.attempts)
                    fallback += scene.manifest.attempts > 60
                    for truss in scene.manifest.trusses:
                        ratios = (truss.cut_occlusion, truss.fruit_occlusion)
                        if not in_class(truss.difficulty, *ratios):
                            failures += 1
                            print(f"OUT OF CLASS {n_plants}x{per_plant} {cls} {seed} {truss.id}")
            print(
                f"{n_plants} plants x {per_plant} trusses: {len(times)}/{len(CLASSES) * len(seeds)}"
                f" generated, fallback used {fallback}, attempts max {max(attempts, default=0)},"
                f" s median {statistics.median(times or [0]):.2f} max {max(times or [0]):.2f}"
                f" ({_load()})",
                flush=True,
            )
    return failures


def main() -> None:
    """Parse the arguments and run the figures or the sweep."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--sweep", action="store_true")
    parser.add_argument("--plants", type=int, nargs="*", default=[1, 2, 3])
    parser.add_argument("--trusses", type=int, nargs="*", default=[1, 2])
    parser.add_argument("--seeds", type=int, default=30)
    args = parser.parse_args()
    if args.sweep:
        raise SystemExit(1 if sweep(args.plants, args.trusses, range(args.seeds)) else 0)
    figures(args.frames, args.profile)


if __name__ == "__main__":
    main()
