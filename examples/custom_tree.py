"""A single-arm baseline built from the nodes and idioms in a few lines.

The cutter alone tries to cut where the cut point is seen, leaving the leaves where
they are (no grasp-leaf, no re-evaluation). Run on the generated scene:

    python examples/custom_tree.py --difficulty moderate --seed 1
    python examples/custom_tree.py --headless --steps 200     # a short smoke run
"""

from __future__ import annotations

import argparse

import py_trees

from harvest_bt.behaviours import (
    CutAndGrip,
    OcclusionCheck,
    Place,
    PositionBase,
    TreeRuntime,
    harvest_row,
)


def single_arm_tree() -> py_trees.behaviour.Behaviour:
    pick = py_trees.composites.Sequence("Cut where seen", memory=True)
    pick.add_children(
        [
            OcclusionCheck(),
            PositionBase(goal="truss", with_leaf=False),  # cut point on the cutter's side
            CutAndGrip(),
            PositionBase(goal="place"),  # the bin within the left arm's reach
            Place(),
        ]
    )
    return harvest_row(pick, arms=("left",), name="single_arm_custom")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--difficulty", default="easy", choices=("easy", "moderate", "hard", "mixed")
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--headless", action="store_true", help="no viewer (always true here)")
    parser.add_argument("--steps", type=int, default=4000, help="most tree ticks")
    args = parser.parse_args()
    root = single_arm_tree()
    print(py_trees.display.ascii_tree(root))
    from harvest_bt.episode import MujocoWorld

    world = MujocoWorld(args.seed, args.difficulty)
    rt = TreeRuntime(root, world.executor, world.make_perceiver("color"), world.observe)
    rt.run(max_ticks=args.steps)
    from harvest_bt.behaviours import blackboard

    for key, out in blackboard.read("outcomes").items():
        print(f"{key}: {out.outcome} {out.reason} ({out.cycle_time_s:.1f} s)")
    print(f"{len(rt.channel.sent)} primitives, {rt.clock.now():.1f} s simulated")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
