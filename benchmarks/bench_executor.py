"""Executor figures: reach accuracy, real-time factor, IK solve time, idle-hold step time.

Run ``python benchmarks/bench_executor.py`` (``--quick`` for a short run). Figures
and their targets (issue 4):

- reach accuracy over 200 random reachable targets per arm (tool position error at
  the end of each successful ``move``): median <= 1 mm, p95 <= 2 mm;
- simulated seconds per wall second for dual-arm reaches with IK every 10 ms (both
  arms reach out, then home), robot + greenhouse scene: >= 40x; the same on the
  default plant scene (more bodies and contacts, for information);
- IK solve time per control period (both arms driven): <= 0.3 ms;
- per-step time over a long idle hold (MuJoCo slows several times when a still model
  decays into denormal floats): first vs last tenth of the hold.

The bare loop (physics only, and one mink ``solve_ik`` + physics) is printed as the
reference the executor's overhead is measured against. Wall-clock figures depend on
what else runs on the machine; the per-CPU-second figure of the same run does less.
``--interleaved N`` runs only N rounds of physics alone, the issue's bare
``mink.solve_ik`` + physics loop (with and without the collision limit) and the
executor's reach, one after the other, so the executor is read against the reference
loops in the same phase of the machine (whose speed drifts 2x within the hour).
``--profile`` splits the CPU time of one dual-arm control step by part (physics, IK
collision rows, frame tasks, QP, commands, observation, actions, polls): 40x real time
allows 250 us per 10 ms step. Physics took ~135-180 us of it on the robot scene until
fee78c9 (robot joints without frictionloss, floor not colliding with the robot): ~24 %
less CPU since, 28 % fewer ``mj_step`` instructions (see the README's executor row). It
also splits ``mj_step`` by MuJoCo stage (its ``data.timer`` entries) on both scenes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import mink
import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from executor_scenes import robot_only  # noqa: E402

from harvest_bt.scene import default_scene  # noqa: E402
from primitives.executor import Executor, Reason  # noqa: E402
from primitives.executor.arm import quat_from_matrix  # noqa: E402

#: Tool targets of the dual-arm reach [m] (approach +x), both reachable: until this
#: round the right arm's was (0.42, -0.25, 1.1), which its IK ends 33 mm short of
#: (``unreachable`` after 5.8 s of pushing at its limits).
DUAL_TARGETS: dict[str, list[float]] = {"right": [0.45, -0.25, 1.0], "left": [0.45, 0.25, 1.0]}


def _run(ex: Executor, handles: list, max_steps: int = 4000) -> None:  # noqa: ANN001
    for _ in range(max_steps):
        if all(ex.poll(h).done for h in handles):
            return
        ex.step()


def _scene_executor(scene: str) -> tuple[mujoco.MjModel, mujoco.MjData, Executor]:
    """Model, data and an executor on ``robot`` (the robot alone) or the default scene."""
    if scene == "robot":
        model, data = robot_only()
    else:
        sc = default_scene(0)
        model, data = sc.model, sc.make_data()
    return model, data, Executor(model, data)


def dual_reach_and_home(ex: Executor, targets: dict[str, list[float]]) -> list:
    """Both arms reach their targets at once (approach +x), then both go home.

    Returns the handles of the four primitives (reaches, then homes), all done.
    """
    hs = [
        ex.submit({"arm": a, "action": "move", "target": p, "approach": [1.0, 0.0, 0.0]})
        for a, p in targets.items()
    ]
    _run(ex, hs)
    homes = [ex.submit({"arm": a, "action": "home"}) for a in targets]
    _run(ex, homes)
    return hs + homes


def random_pose(
    ex: Executor, fk: mujoco.MjData, arm: str, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """A random tool pose of ``arm`` near its commanded joints, inside its workspace box.

    Joint offsets of +-0.25 rad, 0.1 rad inside the limits, forward kinematics on ``fk``
    (the other joints as measured); draws again until the tool lies in the box.
    """
    idx = ex.ik.arms[arm]
    lo, hi = ex.profile.arm(arm).workspace_at(0.0)
    while True:
        q = np.clip(ex.q_cmd[arm] + rng.uniform(-0.25, 0.25, 6), idx.lower + 0.1, idx.upper - 0.1)
        fk.qpos[:] = ex.data.qpos
        fk.qpos[idx.qadr] = q
        mujoco.mj_kinematics(ex.model, fk)
        pos = fk.site_xpos[idx.site].copy()
        if np.all(pos > lo) and np.all(pos < hi):
            return pos, quat_from_matrix(fk.site_xmat[idx.site].reshape(3, 3))


def reach_accuracy(arm: str, n: int, seed: int) -> dict[str, float]:
    """Errors [mm] of ``n`` successful reaches to random reachable poses of ``arm``."""
    model, data = robot_only()
    ex = Executor(model, data)
    rng = np.random.default_rng(seed)
    side = 0.2 if arm == "left" else -0.2
    start = {"arm": arm, "action": "move", "target": [0.45, side, 1.0], "approach": [1, 0, 0]}
    _run(ex, [ex.submit(start)])
    fk = mujoco.MjData(model)
    errors: list[float] = []
    failed: dict[str, int] = {}
    while len(errors) < n:
        pos, quat = random_pose(ex, fk, arm, rng)
        h = ex.submit(
            {"arm": arm, "action": "move", "target": pos.tolist(), "orientation": quat.tolist()}
        )
        _run(ex, [h])
        r = ex.poll(h)
        if r.reason is Reason.COLLISION:  # the random pose brushes the torso: not counted
            failed["collision (skipped)"] = failed.get("collision (skipped)", 0) + 1
            continue
        if not r.ok:
            failed[r.reason.value] = failed.get(r.reason.value, 0) + 1
            continue
        errors.append(r.final_error_mm)
    e = np.asarray(errors)
    return {
        "median": float(np.median(e)),
        "p95": float(np.percentile(e, 95)),
        "max": float(e.max()),
        "failed": sum(v for k, v in failed.items() if "skipped" not in k),
        "reasons": ", ".join(f"{k} {v}" for k, v in failed.items() if "skipped" not in k),
        "skipped": failed.get("collision (skipped)", 0),
    }


def dual_arm_speed(scene: str, repeats: int) -> dict[str, float]:
    """Real-time factor and IK time of dual-arm reaches (out and home) on a scene.

    ``repeats`` untimed runs give the real-time factors per wall second and per CPU
    second of this process (nothing inside the loop is timed: a CPU clock read costs
    ~5 us here). As many runs again, on the same executor, time ``mj_step`` and the IK
    solves (``time.thread_time`` and ``time.perf_counter`` around each call) for the
    physics share and the IK figures. Also the machine's 1-minute load average at the
    end (wall-clock figures depend on it).
    """
    import primitives.executor.executor as executor_module

    model, data, ex = _scene_executor(scene)
    targets = DUAL_TARGETS

    failed: list[str] = []

    def reach_and_home() -> None:
        handles = dual_reach_and_home(ex, targets)
        failed.extend(
            f"{h.arm} {h.action}: {ex.poll(h).reason.value}" for h in handles if not ex.poll(h).ok
        )

    wall = sim = cpu = 0.0
    rt_cpu = []
    for _ in range(repeats):
        s0 = ex.sim_time
        t0 = time.perf_counter()
        p0 = time.process_time()
        reach_and_home()
        wall += time.perf_counter() - t0
        dcpu = time.process_time() - p0
        cpu += dcpu
        sim += ex.sim_time - s0
        rt_cpu.append((ex.sim_time - s0) / dcpu)
    # Timed pass: physics and IK CPU (thread) time, IK wall time.
    timed = _Timed()
    ik_wall = [0.0]
    real_ik = ex.ik.driven_velocity

    def ik_timed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        t = time.perf_counter()
        try:
            return real_ik(*args, **kwargs)
        finally:
            ik_wall[0] += time.perf_counter() - t

    ex.ik.driven_velocity = ik_timed
    timed.wrap(ex.ik, "driven_velocity", "IK solve")
    saved = executor_module.mujoco
    executor_module.mujoco = _PhysicsClock(timed)
    c0, p0, s0 = ex.ik_calls, time.process_time(), ex.sim_time
    try:
        for _ in range(repeats):
            reach_and_home()
    finally:
        executor_module.mujoco = saved
        del ex.ik.driven_velocity
    timed_cpu = time.process_time() - p0
    calls = max(ex.ik_calls - c0, 1)
    physics = timed.seconds.get("physics (mj_step)", 0.0)
    steps = sim / ex.control_dt
    return {
        "rt": sim / wall,
        "rt_cpu": sim / cpu,
        "rt_cpu_median": statistics.median(rt_cpu),
        "ik_ms": 1e3 * ik_wall[0] / calls,
        "ik_cpu_ms": 1e3 * timed.seconds.get("IK solve", 0.0) / calls,
        "step_cpu_us": 1e6 * cpu / steps,
        "physics_cpu_us": 1e6 * physics / ((ex.sim_time - s0) / ex.control_dt),
        "physics_share": physics / timed_cpu,
        "load": os.getloadavg()[0],
        "sim_s": sim,
        "failed": len(failed),
    }


class _Timed:
    """Time spent in wrapped callables, per label [s], by ``clock``.

    Args:
        clock: ``time.thread_time`` (CPU time of this thread; ~5 us a read on the
            project's machine) or ``time.perf_counter`` (wall; ~0.8 us a read).
    """

    def __init__(self, clock: Callable[[], float] = time.thread_time) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.clock = clock

    def read_cost(self, n: int = 20000) -> float:
        """What one read of ``clock`` costs, by ``clock`` itself [s]."""
        clock = self.clock
        t = clock()
        for _ in range(n):
            clock()
        return (clock() - t) / n

    def wrap(self, obj: object, name: str, label: str) -> None:
        """Replace ``obj.name`` with a version that adds its time to ``label``."""
        real = getattr(obj, name)
        clock = self.clock

        def timed(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
            t = clock()
            try:
                return real(*args, **kwargs)
            finally:
                self.seconds[label] = self.seconds.get(label, 0.0) + clock() - t
                self.calls[label] = self.calls.get(label, 0) + 1

        setattr(obj, name, timed)


class _PhysicsClock:
    """Stands in for the executor module's ``mujoco``, timing ``mj_step``."""

    def __init__(self, timed: _Timed) -> None:
        self._timed = timed

    def __getattr__(self, name: str) -> object:
        return getattr(mujoco, name)

    def mj_step(self, model: mujoco.MjModel, data: mujoco.MjData, nstep: int = 1) -> None:
        """``mujoco.mj_step``, timed."""
        clock = self._timed.clock
        t = clock()
        mujoco.mj_step(model, data, nstep=nstep)
        s, n = self._timed.seconds, self._timed.calls
        s["physics (mj_step)"] = s.get("physics (mj_step)", 0.0) + clock() - t
        n["physics (mj_step)"] = n.get("physics (mj_step)", 0) + 1


def step_breakdown(repeats: int) -> tuple[float, list[tuple[str, float]]]:
    """Time per control step of the dual-arm reach (robot scene), by part [us].

    Returns the total per step and (part, us per step) rows, parts indented under
    what contains them. CPU time of this thread (``time.thread_time``, so other
    processes on the machine do not count); a read of that clock costs ~5 us on the
    project's machine, so each part's figure has its own timer reads and those of the
    parts inside it taken off (one read per call of its own, two per call inside it,
    the read cost measured first). The total is the step loop's CPU time without
    that correction's parts: see ``dual_arm_speed`` for untimed figures.
    """
    import primitives.executor.executor as executor_module

    model, data = robot_only()
    ex = Executor(model, data)
    timed = _Timed()
    timed.wrap(ex, "step", "control step (all)")
    timed.wrap(ex, "_command", "commands")
    timed.wrap(ex.ik, "driven_velocity", "IK solve")
    timed.wrap(ex.ik.collision_limit, "rows", "collision rows")
    timed.wrap(ex.ik, "_arm_frame_residual", "frame tasks")
    timed.wrap(ex, "_observe", "observe")
    timed.wrap(ex, "poll", "poll")
    targets = DUAL_TARGETS
    saved = executor_module.mujoco
    executor_module.mujoco = _PhysicsClock(timed)
    try:
        t0, steps = time.thread_time(), 0
        for _ in range(repeats):
            s0 = ex.sim_time
            dual_reach_and_home(ex, targets)
            steps += int(round((ex.sim_time - s0) / ex.control_dt))
        total = time.thread_time() - t0
    finally:
        executor_module.mujoco = saved
    read = timed.read_cost()
    inside = {
        "control step (all)": ("commands", "observe", "physics (mj_step)"),
        "commands": ("IK solve",),
        "IK solve": ("collision rows", "frame tasks"),
    }

    def reads(label: str) -> float:
        """Timer reads inside ``label``'s measured intervals."""
        n = timed.calls.get(label, 0)
        return n + sum(
            2 * timed.calls.get(c, 0) + reads(c) - timed.calls.get(c, 0)
            for c in inside.get(label, ())
        )

    def us(label: str) -> float:
        return 1e6 * (timed.seconds.get(label, 0.0) - read * reads(label)) / steps

    total -= read * sum(timed.calls.values()) * 2

    rows = [
        ("control step (all)", us("control step (all)")),
        ("  physics (mj_step, 5 substeps)", us("physics (mj_step)")),
        ("  commands (incl. IK)", us("commands")),
        ("    IK solve", us("IK solve")),
        ("      collision rows", us("collision rows")),
        ("      frame tasks", us("frame tasks")),
        (
            "      QP assembly, daqp, kinematics",
            us("IK solve") - us("collision rows") - us("frame tasks"),
        ),
        ("    commands outside the IK", us("commands") - us("IK solve")),
        ("  observe (contacts, path)", us("observe")),
        (
            "  actions (state machines, reach checks)",
            us("control step (all)") - us("commands") - us("observe") - us("physics (mj_step)"),
        ),
        ("poll (outside step)", us("poll")),
    ]
    return 1e6 * total / steps, rows


#: MuJoCo's per-stage timers shown by ``--profile`` (indented under what contains them).
_STAGES: tuple[tuple[str, str], ...] = (
    ("mjTIMER_POSITION", "position"),
    ("mjTIMER_POS_KINEMATICS", "  kinematics"),
    ("mjTIMER_POS_INERTIA", "  inertia"),
    ("mjTIMER_POS_COLLISION", "  collision"),
    ("mjTIMER_COL_BROAD", "    broad phase"),
    ("mjTIMER_COL_NARROW", "    narrow phase"),
    ("mjTIMER_POS_MAKE", "  make constraints"),
    ("mjTIMER_VELOCITY", "velocity"),
    ("mjTIMER_ACTUATION", "actuation"),
    ("mjTIMER_CONSTRAINT", "constraint solver"),
    ("mjTIMER_ADVANCE", "advance (integrator)"),
)


def physics_stages(scene: str, repeats: int) -> tuple[dict[str, float], list[tuple[str, float]]]:
    """Where ``mj_step``'s time goes in the dual-arm reach, from MuJoCo's stage timers.

    Returns the scene's constraint counts (mean rows ``nefc``, contacts ``ncon`` and
    solver iterations per step) and (stage, share of ``mjTIMER_STEP``) rows. The timers
    measure wall time: shares, not absolute figures, carry over between loads.
    """
    model, data, ex = _scene_executor(scene)
    targets = DUAL_TARGETS
    for t in data.timer:
        t.duration, t.number = 0.0, 0
    nefc = ncon = iters = 0.0
    steps = 0
    for _ in range(repeats):
        for home in (False, True):
            hs = [
                ex.submit({"arm": a, "action": "home"})
                if home
                else ex.submit({"arm": a, "action": "move", "target": p, "approach": [1, 0, 0]})
                for a, p in targets.items()
            ]
            while not all(ex.poll(h).done for h in hs):
                ex.step()
                steps += 1
                nefc += data.nefc
                ncon += data.ncon
                iters += data.solver_niter[0]
    total = data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration
    rows = [
        (label, data.timer[getattr(mujoco.mjtTimer, name)].duration / total)
        for name, label in _STAGES
    ]
    counts = {"nefc": nefc / steps, "ncon": ncon / steps, "iterations": iters / steps}
    return counts, rows


def bare_loop(steps: int) -> dict[str, float]:
    """Physics alone, and one mink.solve_ik per control period plus physics (rt factor)."""
    model, data = robot_only()
    ex = Executor(model, data)
    n = ex.n_substeps
    t = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data, nstep=n)
    physics = steps * ex.control_dt / (time.perf_counter() - t)
    s = ex.ik.arms["right"].site
    targets = {
        a: (
            data.site_xpos[ex.ik.arms[a].site] + [0.0, 0.0, 0.01],
            quat_from_matrix(data.site_xmat[ex.ik.arms[a].site].reshape(3, 3)),
        )
        for a in ("left", "right")
    }
    del s
    t = time.perf_counter()
    for _ in range(steps):
        ex.ik.solve_reference(data.qpos, targets)
        mujoco.mj_step(model, data, nstep=n)
    mink_loop = steps * ex.control_dt / (time.perf_counter() - t)
    t = time.perf_counter()
    for _ in range(steps):
        ex.ik.solve(data.qpos, targets)
        mujoco.mj_step(model, data, nstep=n)
    fast_loop = steps * ex.control_dt / (time.perf_counter() - t)
    return {"physics": physics, "mink": mink_loop, "fast": fast_loop}


def interleaved(rounds: int) -> list[dict[str, float]]:
    """Real-time factors of the reference loops and the executor, round by round.

    Each round runs, one after the other (so they see the same phase of the machine):
    physics alone; the issue's bare IK + physics loop (``mink.solve_ik`` with the two
    frame tasks and the posture task, the configuration and velocity limits, daqp, the
    passive dofs frozen, both tool targets 1 cm up, 600 periods); the same with the
    collision limit (:meth:`DualArmIK.solve_reference`); then two of the executor's
    dual-arm reach and home. The machine's own speed drifts by 2x within the hour
    (README): the executor's figure is read against the reference loops of its round.
    """
    model, data, ex = _scene_executor("robot")
    dual_reach_and_home(ex, DUAL_TARGETS)  # warm

    def reference(kind: str, steps: int = 600) -> float:
        m, d = robot_only()
        e = Executor(m, d)
        ik = e.ik
        targets = {
            a: (
                d.site_xpos[ik.arms[a].site] + [0.0, 0.0, 0.01],
                quat_from_matrix(d.site_xmat[ik.arms[a].site].reshape(3, 3)),
            )
            for a in ("left", "right")
        }
        tasks: list = [ik.posture_task]
        for a, (pos, quat) in targets.items():
            task = ik.frame_tasks[a]
            task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3(quat), pos))
            tasks.append(task)
        limits = [lim for lim in ik.limits if lim is not ik.collision_limit]
        frozen = [ik._freezer(frozenset(targets))]
        cfg = ik.configuration
        t = time.perf_counter()
        for _ in range(steps):
            if kind == "mink":
                cfg.data.qpos[:] = d.qpos
                mujoco.mj_kinematics(m, cfg.data)
                mujoco.mj_comPos(m, cfg.data)
                mink.solve_ik(
                    cfg,
                    tasks,
                    e.control_dt,
                    "daqp",
                    damping=1e-3,
                    limits=limits,
                    constraints=frozen,
                )
            elif kind == "mink_collision":
                ik.solve_reference(d.qpos, targets)
            mujoco.mj_step(m, d, nstep=e.n_substeps)
        return steps * e.control_dt / (time.perf_counter() - t)

    out = []
    for _ in range(rounds):
        row = {
            "physics": reference("physics", 1500),
            "mink": reference("mink"),
            "mink_collision": reference("mink_collision"),
        }
        s0, t = ex.sim_time, time.perf_counter()
        for _ in range(2):
            dual_reach_and_home(ex, DUAL_TARGETS)
        row["executor"] = (ex.sim_time - s0) / (time.perf_counter() - t)
        row["load"] = os.getloadavg()[0]
        out.append(row)
    return out


def idle_hold(sim_s: float) -> dict[str, float]:
    """Per-step time [ms] in the first and last tenth of an idle hold on the default scene."""
    sc = default_scene(0)
    data = sc.make_data()
    ex = Executor(sc.model, data)
    blocks = int(round(sim_s / ex.control_dt)) // 100
    tenth = max(blocks // 10, 1)
    times = []  # CPU time per step, per block of 100 steps [s]
    for _ in range(blocks):
        t = time.process_time()
        for _ in range(100):
            ex.step()
        times.append((time.process_time() - t) / 100)
    return {
        "first_ms": 1e3 * statistics.median(times[:tenth]),
        "last_ms": 1e3 * statistics.median(times[-tenth:]),
        "sim_s": sim_s,
    }


def main(argv: list[str] | None = None) -> int:
    """Print the figures as a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer targets and repeats")
    parser.add_argument(
        "--profile", action="store_true", help="also split the CPU time of a control step by part"
    )
    parser.add_argument(
        "--interleaved",
        type=int,
        default=0,
        metavar="N",
        help="only N interleaved rounds of the reference loops and the executor's reach",
    )
    args = parser.parse_args(argv)
    if args.interleaved:
        print("| round | physics | mink.solve_ik | + collision limit | executor | load |")
        print("|---|---|---|---|---|---|")
        for k, r in enumerate(interleaved(args.interleaved)):
            print(
                f"| {k} | {r['physics']:.1f}x | {r['mink']:.1f}x | {r['mink_collision']:.1f}x "
                f"| **{r['executor']:.1f}x** | {r['load']:.1f} |"
            )
        return 0
    n = 30 if args.quick else 200
    rows: list[tuple[str, str, str, str]] = []

    def ok(flag: bool) -> str:
        return "yes" if flag else "NO"

    for arm, seed in (("left", 7), ("right", 8)):
        acc = reach_accuracy(arm, n, seed)
        rows.append(
            (
                f"reach error, {arm} arm, {n} targets: median / p95 / max [mm]",
                f"{acc['median']:.2f} / {acc['p95']:.2f} / {acc['max']:.2f}",
                "<= 1 / <= 2",
                ok(acc["median"] <= 1.0 and acc["p95"] <= 2.0),
            )
        )
        rows.append(
            (
                f"  {arm}: failed reaches / skipped (collision with the robot's body)",
                f"{acc['failed']} ({acc['reasons'] or 'none'}) / {acc['skipped']}",
                "0 / -",
                ok(acc["failed"] == 0),
            )
        )
    for scene in ("robot", "default"):
        sp = dual_arm_speed(scene, 3 if args.quick else 10)
        rows.append(
            (
                f"dual-arm reach, {scene} scene: sim s per wall s (IK at 100 Hz)"
                + (f" [{sp['failed']} primitives failed]" if sp["failed"] else ""),
                f"{sp['rt']:.1f}x",
                ">= 40x" if scene == "robot" else "-",
                ok(sp["rt"] >= 40.0) if scene == "robot" else "-",
            )
        )
        rows.append(
            (
                f"  same, sim s per CPU s of this process ({scene} scene): all / median",
                f"{sp['rt_cpu']:.1f}x / {sp['rt_cpu_median']:.1f}x",
                "-",
                "-",
            )
        )
        rows.append(
            (
                f"  CPU per 10 ms step, of which physics (mj_step) [us] ({scene} scene)",
                f"{sp['step_cpu_us']:.0f}, {sp['physics_cpu_us']:.0f}"
                f" ({100 * sp['physics_share']:.0f} %)",
                "<= 250 (40x)" if scene == "robot" else "-",
                ok(sp["step_cpu_us"] <= 250.0) if scene == "robot" else "-",
            )
        )
        rows.append(
            (f"  load average (1 min) at the end ({scene} scene)", f"{sp['load']:.1f}", "-", "-")
        )
        rows.append(
            (
                f"  IK solve per control period, {scene} scene: wall / CPU [ms]",
                f"{sp['ik_ms']:.3f} / {sp['ik_cpu_ms']:.3f}",
                "<= 0.3",
                ok(sp["ik_ms"] <= 0.3),
            )
        )
    bare = bare_loop(300 if args.quick else 2000)
    rows.append(("bare loop: physics only (sim s per wall s)", f"{bare['physics']:.1f}x", "-", "-"))
    rows.append(("bare loop: mink.solve_ik + physics", f"{bare['mink']:.1f}x", "-", "-"))
    rows.append(("bare loop: executor's reduced QP + physics", f"{bare['fast']:.1f}x", "-", "-"))
    idle = idle_hold(20.0 if args.quick else 120.0)
    slow = idle["last_ms"] / idle["first_ms"]
    rows.append(
        (
            f"idle hold {idle['sim_s']:.0f} s, default scene: CPU ms/step first / last tenth",
            f"{idle['first_ms']:.3f} / {idle['last_ms']:.3f} ({slow:.2f}x)",
            "no slow-down (< 1.5x)",
            ok(slow < 1.5),
        )
    )
    if args.profile:
        total, parts = step_breakdown(2 if args.quick else 5)
        rows.append(
            (
                "CPU per control step (timer reads taken off), dual-arm reach, robot scene [us]",
                f"{total:.0f} ({1e4 / total:.1f}x)",
                "<= 250 (40x)",
                ok(total <= 250.0),
            )
        )
        for name, us in parts:
            rows.append((f"  {name}", f"{us:.0f} ({100 * us / total:.0f} %)", "-", "-"))
        for scene in ("robot", "default"):
            counts, stages = physics_stages(scene, 1 if args.quick else 2)
            rows.append(
                (
                    f"mj_step by stage, {scene} scene (share of its time; per step: "
                    f"{counts['nefc']:.0f} constraint rows, {counts['ncon']:.1f} contacts, "
                    f"{counts['iterations']:.1f} solver iterations)",
                    "",
                    "-",
                    "-",
                )
            )
            for name, share in stages:
                rows.append((f"  {name}", f"{100 * share:.0f} %", "-", "-"))
    width = max(len(r[0]) for r in rows)
    print(f"{'figure':<{width}}  {'measured':>26}  {'target':>22}  met")
    for name, value, target, met in rows:
        print(f"{name:<{width}}  {value:>26}  {target:>22}  {met}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
