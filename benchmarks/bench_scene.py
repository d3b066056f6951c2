"""Scene figures: generate+compile a one-plant scene, head camera RGB+depth at 640x480."""

from __future__ import annotations

import statistics
import time

from harvest_bt.scene import HeadCamera, generate


def _median_ms(fn, n: int) -> float:  # noqa: ANN001
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def main() -> None:
    generate(0, "easy")  # GL context and first render context
    rows = []
    for diff in ("easy", "moderate", "hard"):
        seeds = iter(range(100, 200))

        def one(seeds=seeds, diff=diff) -> None:  # noqa: ANN001
            generate(next(seeds), diff)

        rows.append((f"generate+compile 1 plant ({diff})", _median_ms(one, 15), 300.0))
    scene = generate(3, "hard")
    data = scene.make_data()
    clean = HeadCamera(scene.model, noise=False)
    noisy = HeadCamera(scene.model, noise=True)
    clean.observe(data)
    rows.append(
        (
            "head camera RGB+depth 640x480, no noise",
            _median_ms(lambda: clean.observe(data), 30),
            20.0,
        )
    )  # noqa: E501
    rows.append(
        ("head camera RGB+depth 640x480, noise", _median_ms(lambda: noisy.observe(data), 30), 20.0)
    )  # noqa: E501
    print(f"{'figure':48s} {'median ms':>10s} {'target ms':>10s}")
    for name, ms, target in rows:
        print(f"{name:48s} {ms:10.1f} {target:10.1f}")


if __name__ == "__main__":
    main()
