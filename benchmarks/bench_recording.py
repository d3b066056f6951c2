"""Recording overhead and size on a representative episode loop.

The loop is what an episode does, minus IK and perception maths (so the overhead
percentage is an upper bound: the real demo does more work per step that recording
does not touch): the default scene's robot driven through its position actuators at a
10 ms control period (5 physics steps of 2 ms), a behaviour tree of ~20 nodes ticked
every control step with the recorder's post-tick handler, body poses offered every
step (logged at 25 Hz of sim time), one head-camera frame rendered per simulated second
(rendered in both runs: the perceiver needs it) and logged with a mask and detections,
a primitive and its result every 2 s, scalars every 0.1 s.

``--demo`` instead runs the real episode of ``harvest-bt demo`` (``run_episode`` on a
``MujocoWorld``: mink IK, colour perceiver, the CoPick tree) without and with a
recorder (``run_episode(..., recorder=...)``, as ``harvest-bt demo --rrd`` does).

Run: ``python benchmarks/bench_recording.py [--sim-s 20] [--repeat 3] [--demo]``.
Prints wall and CPU times without / with recording, the overhead, and the .rrd size.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2
import mujoco
import numpy as np
import py_trees

from harvest_bt.recording import BaseRecorder, NullRecorder, Recorder
from harvest_bt.scene.library import default_scene
from harvest_bt.scene.sensors import render_observation

CONTROL_DT = 0.01


class FakeAnswer:
    """An occlusion answer's shape (to_json, evidence, latency, images)."""

    def __init__(self, mask: np.ndarray, t: float) -> None:
        self.latency_ms = 3.0
        self.evidence = {"leaf_pixels": int(mask.sum()), "t": t}
        self.images = {"leaf_mask": mask}

    def to_json(self) -> dict:
        return {"occluded": bool(self.evidence["leaf_pixels"] > 100), "ratio": 0.5}


def build_tree() -> py_trees.behaviour.Behaviour:
    """~20 nodes whose statuses change every few ticks, like a harvesting tree."""
    trusses = []
    for i in range(4):
        trusses.append(
            py_trees.composites.Sequence(
                f"Truss{i}",
                memory=False,
                children=[
                    py_trees.behaviours.SuccessEveryN(f"OcclusionCheck{i}", n=7 + i),
                    py_trees.behaviours.Periodic(f"GraspLeaf{i}", n=5 + i),
                    py_trees.behaviours.Periodic(f"CutAndGrip{i}", n=11 + i),
                    py_trees.behaviours.Running(f"Deliver{i}"),
                ],
            )
        )
    return py_trees.composites.Selector("Harvest", memory=False, children=trusses)


def episode(recorder: BaseRecorder, sim_s: float, seed: int = 0) -> tuple[float, float]:
    """Run the loop for ``sim_s`` of simulated time; returns (wall, CPU) time in [s].

    CPU time is the whole process's (all threads, Rerun's included); on a shared
    machine it is steadier than wall time.
    """
    scene = default_scene(seed)
    model, data = scene.model, scene.make_data()
    tree = py_trees.trees.BehaviourTree(build_tree())
    tree.add_post_tick_handler(recorder.tree_post_tick_handler(sim_time=lambda: data.time))
    arm_acts = [
        a for a in range(model.nu) if model.actuator(a).name.split("/")[0] in ("left", "right")
    ]
    home = data.ctrl.copy()
    substeps = max(1, int(round(CONTROL_DT / model.opt.timestep)))
    render_observation(model, data)  # warm the renderer outside the timed loop
    t0 = time.perf_counter()
    c0 = time.process_time()
    recorder.log_model(model, data)
    steps = int(round(sim_s / CONTROL_DT))
    for k in range(steps):
        t = k * CONTROL_DT
        for a in arm_acts:
            data.ctrl[a] = home[a] + 0.3 * np.sin(0.5 * t + a)
        mujoco.mj_step(model, data, nstep=substeps)
        recorder.set_time(tick=k, sim_time=data.time)
        tree.tick()
        recorder.log_body_poses(model, data)
        if k % 10 == 0:
            recorder.log_scalar("real_time_factor", data.time / max(time.perf_counter() - t0, 1e-9))
        if k % 100 == 0:  # the perceiver looks once per simulated second
            obs = render_observation(model, data)
            near = (obs.depth < np.median(obs.depth)).astype(np.uint8)
            mask = cv2.medianBlur(near, 5).astype(bool)  # blob-like, as a leaf mask is
            recorder.log_camera(obs, leaf_mask=mask, detections={"truss0": (200, 150, 300, 260)})
            recorder.log_perception("occlusion", FakeAnswer(mask, data.time), truss="plant0/truss0")
            recorder.log_marker(
                "cut_point/estimated", [0.55, 0.0, 1.1], label="cut point (estimated)"
            )
        if k % 200 == 0:
            arm = "right" if (k // 200) % 2 else "left"
            recorder.log_primitive(
                arm, {"arm": arm, "action": "move", "target": [0.42, -0.1, 1.15]}
            )
            recorder.log_result(arm, {"status": "succeeded", "reason": "ok", "final_error_mm": 0.5})
    recorder.close()
    return time.perf_counter() - t0, time.process_time() - c0


def demo_episode(rrd: Path | None, seed: int = 0) -> tuple[float, float, float]:
    """The demo's episode with or without a recorder; (wall, CPU, sim) time in [s]."""
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    world = MujocoWorld(seed, "mixed")
    config = EpisodeConfig(seed=seed)
    t0, c0 = time.perf_counter(), time.process_time()
    if rrd is None:
        run_episode(world, config)
    else:
        recorder = Recorder.create(rrd=rrd)
        run_episode(world, config, recorder=recorder)
        recorder.close()
    return time.perf_counter() - t0, time.process_time() - c0, float(world.data.time)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-s", type=float, default=20.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each variant (min taken)")
    parser.add_argument("--demo", action="store_true", help="time the demo's real episode")
    args = parser.parse_args()
    base, rec = [], []
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "bench.rrd"
        for _ in range(args.repeat):
            if args.demo:
                base.append(demo_episode(None))
                rec.append(demo_episode(rrd))
            else:
                base.append(episode(NullRecorder(), args.sim_s))
                rec.append(episode(Recorder.create(rrd=rrd), args.sim_s))
        size = rrd.stat().st_size
    sim_s = rec[0][2] if args.demo else args.sim_s
    print(f"sim time per run:        {sim_s:.1f} s")
    for i, what in enumerate(("wall", "CPU ")):
        b, r = min(x[i] for x in base), min(x[i] for x in rec)
        runs_b = ", ".join(f"{x[i]:.3f}" for x in base)
        runs_r = ", ".join(f"{x[i]:.3f}" for x in rec)
        print(f"{what} without recording: {b:.3f} s  (runs: {runs_b})")
        print(f"{what} with recording:    {r:.3f} s  (runs: {runs_r})")
        print(f"{what} overhead:          {100.0 * (r - b) / b:.1f} %")
    print(
        f"rrd size:                {size / 1e6:.2f} MB "
        f"({size / 1e6 * 60.0 / sim_s:.2f} MB per simulated minute)"
    )


if __name__ == "__main__":
    main()
