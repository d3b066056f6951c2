"""Generate a scene and write the head camera's view to a PNG.

python examples/show_scene.py --difficulty hard --seed 3 --out scene.png
"""

from __future__ import annotations

import argparse

import cv2

from harvest_bt.scene import generate, render_observation


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--difficulty", choices=["easy", "moderate", "hard"], default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--plants", type=int, default=1)
    parser.add_argument("--trusses", type=int, default=1)
    parser.add_argument("--out", default="scene.png")
    parser.add_argument("--no-noise", action="store_true")
    parser.add_argument("--headless", action="store_true", help="accepted; always offscreen")
    args = parser.parse_args(argv)
    scene = generate(args.seed, args.difficulty, args.plants, args.trusses)
    obs = render_observation(scene.model, scene.make_data(), noise=not args.no_noise)
    cv2.imwrite(args.out, cv2.cvtColor(obs.rgb, cv2.COLOR_RGB2BGR))
    for t in scene.manifest.trusses:
        print(
            f"{t.id}: {t.difficulty} cut occluded {t.cut_occlusion:.2f}, "
            f"fruit occluded {t.fruit_occlusion:.2f}, leaves {list(t.occluding_leaves)}"
        )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
