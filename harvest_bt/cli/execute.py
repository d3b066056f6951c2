"""``harvest-bt execute FILE``: perform a command file on a scene, write a report.

The whole file is checked (schema and robot limits, as ``harvest-bt validate`` does)
before anything moves. Primitives are then performed in file order by the MuJoCo +
mink executor; the first one that fails ends the run (later ones depend on it).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

_DESCRIPTION = """\
Perform a JSON command file on a scene with the MuJoCo + mink executor.

The file is validated first (schema and robot limits, then no target inside a
rigid part of the scene or the robot's body): when it is invalid, nothing moves,
the problems are printed as 'FILE: json/path: reason' lines and the exit code is
that of 'harvest-bt validate' (1 invalid, 2 unreadable). Primitives run in file
order; the first failure ends the run.

Exit codes: 0 every primitive succeeded; 1 / 2 invalid / unreadable file (nothing
moved); 3 a primitive failed (the report says which and why); 4 the scene cannot be
loaded; 130 / 143 stopped by SIGINT / SIGTERM (the arm decelerated and holds, the
recording and the report, marked "interrupted", were written).
"""

#: Exit code when a primitive failed.
EXIT_PRIMITIVE_FAILED = 3
#: Exit code when the scene cannot be loaded.
EXIT_BAD_SCENE = 4


def register(subparsers: Any) -> None:
    """Add the ``execute`` sub-command."""
    parser = subparsers.add_parser(
        "execute",
        help="perform a command file on a scene (exit 0 ok, 1/2 invalid file, 3 failed)",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", metavar="FILE", help="command file")
    parser.add_argument(
        "--scene",
        default="default",
        metavar="default|PATH",
        help="'default' (the generated demo row) or an MJCF scene file (default: default)",
    )
    parser.add_argument(
        "--seed", type=int, default=0, metavar="N", help="seed of the default scene (default 0)"
    )
    parser.add_argument("--rrd", type=Path, default=None, metavar="PATH", help="write a recording")
    parser.add_argument(
        "--report", type=Path, default=None, metavar="PATH", help="write the JSON report"
    )
    parser.set_defaults(func=run)


def _scene(name: str, seed: int) -> Any:
    from harvest_bt.scene import default_scene, load_scene

    return default_scene(seed) if name == "default" else load_scene(name)


def _truss_reports(scene: Any, ex: Any) -> list[dict[str, Any]]:
    """Per truss of the scene's manifest: where it ended (harvested = in the bin)."""
    manifest = scene.manifest
    if manifest is None:
        return []
    out = []
    model, data = ex.model, ex.data
    for t in manifest.trusses:
        body = model.body(t.id).id
        weld = model.equality(t.weld).id if t.weld else -1
        attached = weld >= 0 and bool(data.eq_active[weld])
        held = t.id in (ex.holds.held_name("left"), ex.holds.held_name("right"))
        if not attached and not held and ex.in_place("bin", body):
            outcome, reason = "harvested", ""
        elif not attached and not held:
            outcome, reason = "dropped", "cut, not in the bin"
        elif not attached:
            outcome, reason = "failed", "cut and still held"
        else:
            outcome, reason = "skipped", "not cut"
        out.append(
            {
                "id": t.id,
                "difficulty": t.difficulty,
                "occlusion_ratio": float(t.cut_occlusion),
                "cut_point_true": list(t.cut_point),
                "cut_point_estimated": None,
                "outcome": outcome,
                "reason": reason,
                "leaf_attempts": 0,
                "cycle_time_s": None,
            }
        )
    return out


def run(args: argparse.Namespace) -> int:
    """Validate, then perform the file; returns the exit code.

    SIGINT/SIGTERM stop it cleanly (:mod:`harvest_bt.signals`): the running primitive
    is cancelled, the arms settle, the recording and the report (``interrupted``) are
    written; exit 130 / 143.
    """
    from harvest_bt.signals import GracefulStop

    with GracefulStop() as stop:
        return _perform(args, stop)


def _perform(args: argparse.Namespace, stop: Any) -> int:
    """Validate, then perform the file until done or ``stop.requested``."""
    from primitives.exceptions import CommandFileError
    from primitives.executor import Executor
    from primitives.profile import RobotProfile
    from primitives.validation import load_command_file

    profile = RobotProfile.default()
    try:
        command_file = load_command_file(Path(args.file), profile)
    except CommandFileError as err:
        for line in err.lines():
            print(line, file=sys.stderr)
        return err.exit_code
    try:
        scene = _scene(args.scene, args.seed)
    except Exception as err:  # noqa: BLE001 - any load failure is reported the same way
        print(f"{args.scene}: cannot load the scene: {err}", file=sys.stderr)
        return EXIT_BAD_SCENE
    from harvest_bt.recording import Recorder

    data = scene.make_data()
    ex = Executor(scene.model, data, profile=profile)
    from primitives.keepout import keepout_issues_for_file

    inside = keepout_issues_for_file(Path(args.file), command_file, scene.model, data)
    if inside:  # a target inside a stem, the bin or the robot: nothing moves
        for issue in inside:
            print(f"{args.file}: {issue}", file=sys.stderr)
        return 1
    recorder = Recorder.create(application_id="harvest-bt-execute", rrd=args.rrd)
    recorder.log_model(scene.model, data)
    wall0 = time.perf_counter()
    tick = 0
    rows: list[dict[str, Any]] = []
    failed = False
    collisions = {"arm_arm": 0, "arm_plant": 0, "arm_fruit": 0}
    for p in command_file.primitives:
        if stop.requested:
            break
        recorder.set_time(tick=tick, sim_time=ex.sim_time)
        recorder.log_primitive(p.arm, p)
        sent_tick = tick
        handle = ex.submit(p)
        while not ex.poll(handle).done:
            if stop.requested:
                ex.cancel(handle)  # decelerates and holds
            ex.step()
            tick += 1
            recorder.set_time(tick=tick, sim_time=ex.sim_time)
            recorder.log_body_poses(scene.model, data)
        result = ex.poll(handle)
        recorder.log_result(p.arm, result)
        for k in collisions:
            collisions[k] += int(result.contacts[k])
        err = result.final_error_mm
        rows.append(
            {
                "tick": sent_tick,
                "json": p.to_json(),
                "status": result.status.value,
                "reason": result.reason.value,
                "sim_duration_s": float(result.sim_duration_s),
                "final_error_mm": None if err != err else float(err),
                "orientation_error_deg": None
                if result.orientation_error_deg != result.orientation_error_deg
                else float(result.orientation_error_deg),
                "path_length_m": float(result.path_length_m),
                "contacts": dict(result.contacts),
                "held": result.held,
                "detail": result.detail,
            }
        )
        print(
            f"{p.arm:5s} {p.action:12s} {result.status.value:9s} {result.reason.value:18s} "
            f"{result.sim_duration_s:6.2f} s  err {err:7.2f} mm  {result.detail}"
        )
        if not result.ok:
            failed = True
            break
    stop.settle(ex, on_step=lambda: recorder.log_body_poses(scene.model, data))
    recorder.log_body_poses(scene.model, data, force=True)
    trusses = _truss_reports(scene, ex)
    report = {
        "seed": int(args.seed),
        "difficulty": "mixed",
        "perceiver": "none",
        "tree": "none",
        "command_file": str(args.file),
        "scene": str(args.scene),
        "trusses": trusses,
        "primitives": rows,
        "decisions": [],
        "totals": {
            "sim_time_s": float(ex.sim_time),
            "wall_time_s": time.perf_counter() - wall0,
            "harvested": sum(t["outcome"] == "harvested" for t in trusses),
            "trusses": len(trusses),
            "collisions": collisions,
            "primitives": len(command_file.primitives),
            "performed": len(rows),
        },
    }
    stop.mark(report)
    recorder.log_report(report)
    recorder.close()
    if args.report is not None:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(report, indent=1) + "\n")
    if stop.requested:
        return stop.exit_code
    return EXIT_PRIMITIVE_FAILED if failed else 0
