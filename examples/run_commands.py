"""Feed a JSON command file to the executor on the default scene.

    python examples/run_commands.py examples/commands/<file>.json
    python examples/run_commands.py --headless --steps 3000 FILE
    python examples/run_commands.py --generated --seed 3 --difficulty hard FILE

The files in ``examples/commands/`` are written for the default scene (the fixed row of
``scenes/default/``, seed 0); ``--generated`` runs on a generated one-plant scene instead.
The whole file is checked (schema and robot limits) before anything moves.
"""

from __future__ import annotations

import argparse
import json

from primitives.exceptions import HarvestBTError


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file")
    parser.add_argument("--seed", type=int, default=0, help="scene seed")
    parser.add_argument(
        "--generated", action="store_true", help="a generated one-plant scene, not the default"
    )
    parser.add_argument("--difficulty", default="easy", help="class of --generated")
    parser.add_argument("--headless", action="store_true", help="no viewer (always true here)")
    parser.add_argument("--steps", type=int, default=30000, help="most control steps (x 10 ms)")
    args = parser.parse_args()
    from harvest_bt.episode import MujocoWorld
    from harvest_bt.scene import default_scene
    from primitives.executor import Executor

    if args.generated:
        executor = MujocoWorld(args.seed, args.difficulty).executor
    else:
        scene = default_scene(args.seed)
        executor = Executor(scene.model, scene.make_data())
    try:
        results = executor.run(args.file, max_sim_s=args.steps * executor.control_dt)
    except HarvestBTError as exc:
        print(f"{args.file}: {exc}")
        return 1
    for r in results:
        print(json.dumps(r.to_json()))
    return 0 if results and all(r.ok for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
