"""``harvest-bt demo``: the main job — one episode on the default scene, with a report."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from harvest_bt.behaviours.trees import TREES
from harvest_bt.episode import APPROACHES, DIFFICULTIES, PERCEIVERS, EpisodeConfig, run_episode
from primitives.exceptions import HarvestBTError

#: Where ``demo`` writes its report and recording unless told otherwise.
DEFAULT_REPORT = "harvest-bt-demo.json"
DEFAULT_RRD = "harvest-bt-demo.rrd"


def register(subparsers: Any) -> None:
    """Add the ``demo`` sub-command."""
    p = subparsers.add_parser(
        "demo",
        help="generate the default scene, run the tree to the end, write a report",
        description="Generate the default greenhouse scene (a row with trusses of all "
        "three difficulties, fixed seed), run the CoPickVLM tree with the colour "
        "perceiver until the row is done, print a per-truss summary and write the report.",
    )
    p.add_argument("--difficulty", choices=DIFFICULTIES, default="mixed", help="default: mixed")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--perceiver", choices=PERCEIVERS, default="color")
    p.add_argument("--tree", choices=tuple(TREES), default="copick")
    p.add_argument("--max-leaf-attempts", type=int, default=4)
    p.add_argument("--approach", choices=APPROACHES, default="normal")
    p.add_argument("--max-sim-time", type=float, default=300.0, help="[s] of simulated time")
    p.add_argument(
        "--report", default=DEFAULT_REPORT, help=f"write the JSON report here ({DEFAULT_REPORT})"
    )
    p.add_argument(
        "--rrd", default=DEFAULT_RRD, help=f"write the Rerun recording here ({DEFAULT_RRD})"
    )
    p.add_argument("--no-rrd", action="store_true", help="do not write a recording file")
    p.add_argument("--spawn", action="store_true", help="open the Rerun viewer")
    p.add_argument(
        "--serve-web",
        action="store_true",
        help="serve the Rerun web viewer on localhost (kept up until Ctrl-C after the run)",
    )
    p.add_argument("--no-noise", action="store_true", help="sensor noise off (tests only)")
    p.set_defaults(func=run)


def summary(report: Any) -> str:
    """A per-truss table and the totals."""
    lines = [
        f"{'truss':<16} {'class':<9} {'occl':>5} {'outcome':<10} {'reason':<24} "
        f"{'leaf':>4} {'cycle s':>7} {'cut err mm':>10} {'fruit N':>8}"
    ]
    crushed = 0
    for t in report.trusses:
        extra = t.model_extra or {}
        err = extra.get("cut_error_mm")
        cycle = "-" if t.cycle_time_s is None else f"{t.cycle_time_s:.1f}"
        force = "-" if t.fruit_force_n is None else f"{t.fruit_force_n:.0f}"
        if t.fruit_crushed:
            force += "!"
            crushed += 1
        lines.append(
            f"{t.id:<16} {t.difficulty:<9} {t.occlusion_ratio:>5.2f} {t.outcome:<10} "
            f"{t.reason[:24]:<24} {t.leaf_attempts:>4} {cycle:>7} "
            f"{'-' if err is None else f'{err:.1f}':>10} {force:>8}"
        )
    tot = report.totals
    rtf = tot.sim_time_s / tot.wall_time_s if tot.wall_time_s > 0 else float("inf")
    c = tot.collisions
    lines.append(
        f"harvested {tot.harvested}/{tot.trusses}; sim {tot.sim_time_s:.1f} s in "
        f"{tot.wall_time_s:.1f} s wall ({rtf:.1f}x real time); contacts arm-arm {c.arm_arm}, "
        f"arm-plant {c.arm_plant}, arm-fruit {c.arm_fruit}; {len(report.primitives)} primitives"
    )
    if crushed:
        lines.append(
            f"fruit N: the largest force the robot kept on one of the truss's fruit; '!': "
            f"over the crush force ({crushed} with fruit crushed: not harvested)"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the episode; exit 0 when it finished, 1 when it hit the time limit, 2 on error.

    SIGINT/SIGTERM stop it cleanly (:mod:`harvest_bt.signals`): primitives cancelled,
    arms settled, recording closed, report so far written with ``interrupted``;
    exit 130 / 143.
    """
    from harvest_bt.signals import GracefulStop

    with GracefulStop() as stop:
        return _run(args, stop)


def _run(args: argparse.Namespace, stop: Any) -> int:
    """Run the episode until the row is done, the time limit or ``stop.requested``."""
    try:
        config = EpisodeConfig(
            seed=args.seed,
            difficulty=args.difficulty,
            perceiver=args.perceiver,
            tree=args.tree,
            max_leaf_attempts=args.max_leaf_attempts,
            approach=args.approach,
            max_sim_time_s=args.max_sim_time,
        )
        from harvest_bt.episode import MujocoWorld
        from harvest_bt.recording import Recorder

        world = MujocoWorld(args.seed, args.difficulty, noise=not args.no_noise)
        rrd = None if args.no_rrd or not args.rrd else args.rrd
        recorder = Recorder.create(
            application_id="harvest-bt demo", rrd=rrd, spawn=args.spawn, serve_web=args.serve_web
        )
        try:
            result = run_episode(
                world, config, recorder=recorder, on_tick=stop.episode_hook(config)
            )
            stop.settle(world.executor)
        finally:
            if not args.serve_web:
                recorder.close(serve_for_s=0.0)
            else:
                recorder.flush()
    except HarvestBTError as exc:
        print(f"harvest-bt demo: {exc}", file=sys.stderr)
        return 2
    report = result.report
    if stop.requested:
        report = type(report).model_validate(stop.mark(report.to_json()))
    label = (
        " (oracle: upper bound)"
        if getattr(world, "manifest", None) and args.perceiver == "oracle"
        else ""
    )
    print(
        f"seed {args.seed}, {args.difficulty}, perceiver {args.perceiver}{label}, tree {args.tree}"
    )
    print(summary(report))
    if args.report:
        path = report.write(args.report)
        print(f"report: {path}")
    if rrd:
        print(f"recording: {rrd} (open with: rerun {rrd})")
    if args.serve_web and not stop.requested:
        stop.release()  # Ctrl-C ends the serving, as before
        recorder.close(serve_for_s=None)  # serves the web viewer until Ctrl-C
    if stop.requested:
        return stop.exit_code
    return 0 if result.finished else 1
