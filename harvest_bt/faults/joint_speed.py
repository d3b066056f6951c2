"""Joint- and tool-speed watch over whole episodes: every arm joint and tool site, every period.

:class:`JointSpeedWatch` wraps an executor (the real one, or a
:class:`~harvest_bt.faults.executor.FaultyExecutor`) and after each ``step()``
measures the change of every arm joint's qpos over that period as a ratio to the
joint's speed limit times the control period. A ratio above ``margin`` (1.15 by
default, the measured-joint margin of the executor's own tests) is a
:class:`Violation`: it records the time, the joint, the primitive each arm ran, and
the bodies the arms touched in the periods just before (what pushed the joint).

It also measures each arm's tool site (``{arm}/tcp``): its displacement over the
period divided by the period, in the world and relative to the robot's base (the rail
carries the base; the arms hold still while it moves). A speed above the arm's tool
speed cap (``max_tool_speed_m_s``, 1 m/s) in the base frame is a :class:`ToolViolation`,
with the speeds of the reach's reference and of the commanded joints' tool over the
same period (what the IK asked for, against what the servos did).

Run it as a script to measure episodes (a repro of every violation it finds)::

    python -m harvest_bt.faults.joint_speed --demo                # mixed 0, colour
    python -m harvest_bt.faults.joint_speed --seeds 0-7           # oracle moderate
"""

from __future__ import annotations

import argparse
import collections
import os
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from harvest_bt.faults.world import WorldWrapper

#: Measured joints may overshoot their commanded speed a little (servo dynamics) [1].
QPOS_STEP_MARGIN = 1.15
#: A joint this far behind its command is noted (an onset of lag) [rad].
LAG_WATCH_RAD = 0.1
#: Control periods of contact history a violation keeps [1].
CONTACT_HISTORY = 10

ARMS = ("left", "right")


@dataclass(frozen=True)
class Violation:
    """One arm joint moving faster than its limit over one control period.

    Attributes:
        sim_time: Simulated time at the end of the period [s].
        joint: Joint name (``left/wrist_1``).
        step_rad: Its qpos change over the period [rad].
        ratio: ``step_rad`` over the limit times the period [1].
        lag_rad: Command minus measured position before the period [rad] (how far
            the servo had fallen behind its command).
        servo_lag_rad: Servo target (``ctrl``) minus measured position before the
            period [rad] (what the position servo pulled the joint towards).
        primitives: ``arm action`` of every primitive running in the period.
        contacts: Bodies in contact with an arm over the last periods, as
            ``arm part <-> other body`` strings, most frequent first (a tool against
            its own arm's links included, e.g. ``left/forearm_link <-> left/cutter``).
        leaf_hinges: Leaf hinges at (within 0.02 rad of) their range, ``name=q``.
    """

    sim_time: float
    joint: str
    step_rad: float
    ratio: float
    lag_rad: float
    servo_lag_rad: float
    primitives: tuple[str, ...]
    contacts: tuple[str, ...]
    leaf_hinges: tuple[str, ...]

    def line(self) -> str:
        """One-line description."""
        return (
            f"t={self.sim_time:.2f} s {self.joint}: {self.step_rad:.3f} rad in one period "
            f"({self.ratio:.2f}x its limit; command lag {self.lag_rad:+.3f} rad, servo "
            f"{self.servo_lag_rad:+.3f} rad) during "
            f"{list(self.primitives)}; contacts {list(self.contacts)}; "
            f"leaf hinges at a limit {list(self.leaf_hinges)}"
        )


@dataclass(frozen=True)
class ToolViolation:
    """One tool site moving faster than its arm's tool speed cap over one period.

    Attributes:
        sim_time: Simulated time at the end of the period [s].
        arm: ``left`` or ``right``.
        speed: Measured tool-site speed relative to the robot's base [m/s].
        commanded: Speed of the commanded joints' tool site [m/s].
        reference: Speed of the running reach's reference (its plan) [m/s]; NaN
            when the arm follows no Cartesian plan (a joint path, a stop).
        primitives: ``arm action`` of every primitive running in the period.
        contacts: Bodies in contact with an arm over the last periods.
    """

    sim_time: float
    arm: str
    speed: float
    commanded: float
    reference: float
    primitives: tuple[str, ...]
    contacts: tuple[str, ...]

    def line(self) -> str:
        """One-line description."""
        return (
            f"t={self.sim_time:.2f} s {self.arm} tool {self.speed:.3f} m/s (commanded "
            f"{self.commanded:.3f}, reference {self.reference:.3f}) during "
            f"{list(self.primitives)}; contacts {list(self.contacts)}"
        )


#: Body names (after the arm prefix) of the tools' parts.
_TOOL_PARTS = ("hand", "finger", "cutter", "blade", "claw")


def _is_tool(body: str) -> bool:
    """Whether an arm body (``left/claw_a_link``) is a part of its tool."""
    return body.partition("/")[2].startswith(_TOOL_PARTS)


def _name(model: mujoco.MjModel, obj: Any, i: int) -> str:
    return mujoco.mj_id2name(model, obj, i) or f"#{i}"


class JointSpeedWatch:
    """Wraps an executor; measures each arm joint's speed every control period.

    Args:
        executor: The executor the tree drives (``step`` is watched).
        margin: Ratio to the speed limit above which a step is a violation [1].

    Attributes:
        tool_worst: Per arm, the largest tool-site speed relative to the base [m/s].
        tool_worst_world: Per arm, the largest tool-site speed in the world [m/s].
        tool_violations: Every :class:`ToolViolation`, in order.
        history: Per period ``(sim_time [s], running primitives, body the right hand
            holds or None)``.
        violations: Every :class:`Violation`, in order.
        lag_onsets: ``(sim_time, joint, lag)`` when a joint first falls more than
            :data:`LAG_WATCH_RAD` behind its command after being within it.
        contact_periods: Per ``arm part <-> other body`` contact, the periods it lasted
            over the whole episode.
    """

    def __init__(self, executor: Any, margin: float = QPOS_STEP_MARGIN) -> None:
        self.wrapped = executor
        real = executor
        while hasattr(real, "inner"):
            real = real.inner
        self.real = real
        self.model, self.data = real.model, real.data
        self.margin = float(margin)
        self.qadr = np.concatenate([real.ik.arms[a].qadr for a in ARMS])
        self.acts = np.concatenate([real.ik.arms[a].actuators for a in ARMS])
        self.per_period = (
            np.concatenate([real.joint_speed_limit(a) for a in ARMS]) * real.control_dt
        )
        by_qadr = {int(self.model.jnt_qposadr[j]): j for j in range(self.model.njnt)}
        self.joint_names = [
            _name(self.model, mujoco.mjtObj.mjOBJ_JOINT, by_qadr[int(q)]) for q in self.qadr
        ]
        arm_geoms = set()
        for a in ARMS:
            arm_geoms.update(int(g) for g in real.ik.arms[a].geoms)
        self._is_arm = np.zeros(self.model.ngeom, dtype=bool)
        self._is_arm[list(arm_geoms)] = True
        # Arm bodies include the tools (fingers, claws): classify by name prefix.
        for g in range(self.model.ngeom):
            b = _name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[g]))
            if b.startswith(("left/", "right/")):
                self._is_arm[g] = True
        self._leaf_hinges = [
            j
            for j in range(self.model.njnt)
            if _name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j).endswith("/hinge")
            and "leaf" in _name(self.model, mujoco.mjtObj.mjOBJ_JOINT, j)
        ]
        self.last = self.data.qpos[self.qadr].copy()
        self._sites = {a: int(real.ik.arms[a].site) for a in ARMS}
        self._base = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "base")
        self.tool_cap = {a: float(real.profile.arm(a).max_tool_speed_m_s) for a in ARMS}
        self._tool_last = self._tool_positions()
        self._cmd_last = {a: real.commanded_tool_pose(a)[0] for a in ARMS}
        self._ref_last: dict[str, tuple[Any, np.ndarray] | None] = dict.fromkeys(ARMS)
        self.tool_worst = dict.fromkeys(ARMS, 0.0)
        self.tool_worst_world = dict.fromkeys(ARMS, 0.0)
        self.tool_violations: list[ToolViolation] = []
        self.worst_ratio = np.zeros(len(self.qadr))
        self.violations: list[Violation] = []
        self.periods = 0
        self.history: list[tuple[float, tuple[str, ...], str | None]] = []
        self.lag_onsets: list[tuple[float, str, float, tuple[str, ...]]] = []
        self._lagging = np.zeros(len(self.qadr), dtype=bool)
        self.contact_periods: collections.Counter[str] = collections.Counter()
        self._contacts: collections.deque[frozenset[str]] = collections.deque(
            maxlen=CONTACT_HISTORY
        )

    def __getattr__(self, name: str) -> Any:
        return getattr(self.__dict__["wrapped"], name)

    @property
    def sim_time(self) -> float:
        """Simulated time [s]."""
        return float(self.wrapped.sim_time)

    def _running(self) -> tuple[str, ...]:
        out = []
        for a in ARMS:
            run = self.real._running.get(a)
            if run is not None:
                out.append(f"{a} {run.handle.action}")
        return tuple(out)

    def _arm_contacts(self) -> frozenset[str]:
        d, m = self.data, self.model
        found = set()
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist > 0.0:
                continue
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            a1, a2 = self._is_arm[g1], self._is_arm[g2]
            if not (a1 or a2):
                continue
            if a2 and not a1:
                g1, g2 = g2, g1
            b1 = _name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g1]))
            b2 = _name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g2]))
            if b1.split("/")[0] == b2.split("/")[0] and a2 and _is_tool(b1) and _is_tool(b2):
                continue  # within one tool (finger pads on each other)
            found.add(f"{b1} <-> {b2}")
        return frozenset(found)

    def _hinges_at_limit(self) -> tuple[str, ...]:
        m, d = self.model, self.data
        out = []
        for j in self._leaf_hinges:
            q = float(d.qpos[m.jnt_qposadr[j]])
            lo, hi = m.jnt_range[j]
            if q < lo + 0.02 or q > hi - 0.02:
                out.append(f"{_name(m, mujoco.mjtObj.mjOBJ_JOINT, j)}={q:+.2f}")
        return tuple(out)

    def _tool_positions(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per arm, the tool site in the world and in the base frame [m]."""
        d = self.data
        rot = d.xmat[self._base].reshape(3, 3)
        origin = d.xpos[self._base]
        out = {}
        for a, s in self._sites.items():
            p = d.site_xpos[s].copy()
            out[a] = (p, rot.T @ (p - origin))
        return out

    def _reference(self, arm: str) -> tuple[Any, np.ndarray] | None:
        """The running reach's plan and its reference position now, or None."""
        reach = self.real.ctx[arm].reach
        if reach is None:
            return None
        return reach, reach.plan.sample(self.sim_time - reach.t0)[0]

    def _measure_tools(self, running: tuple[str, ...]) -> None:
        dt = float(self.real.control_dt)
        now = self._tool_positions()
        for a in ARMS:
            world = float(np.linalg.norm(now[a][0] - self._tool_last[a][0])) / dt
            base = float(np.linalg.norm(now[a][1] - self._tool_last[a][1])) / dt
            cmd = self.real.commanded_tool_pose(a)[0]
            cmd_speed = float(np.linalg.norm(cmd - self._cmd_last[a])) / dt
            self._cmd_last[a] = cmd
            ref = self._reference(a)
            last_ref = self._ref_last[a]
            ref_speed = float("nan")
            if ref is not None and last_ref is not None and ref[0] is last_ref[0]:
                ref_speed = float(np.linalg.norm(ref[1] - last_ref[1])) / dt
            self._ref_last[a] = ref
            self.tool_worst[a] = max(self.tool_worst[a], base)
            self.tool_worst_world[a] = max(self.tool_worst_world[a], world)
            if base > self.tool_cap[a]:
                seen = collections.Counter(c for period in self._contacts for c in period)
                self.tool_violations.append(
                    ToolViolation(
                        sim_time=round(self.sim_time, 4),
                        arm=a,
                        speed=round(base, 4),
                        commanded=round(cmd_speed, 4),
                        reference=round(ref_speed, 4),
                        primitives=running,
                        contacts=tuple(c for c, _ in seen.most_common(6)),
                    )
                )
        self._tool_last = now

    def step(self) -> None:
        """Step the wrapped executor, then measure the period."""
        running = self._running()
        cmd = np.concatenate([self.real.q_cmd[a] for a in ARMS])
        lag = cmd - self.last
        servo = self.data.ctrl[self.acts] - self.last
        try:
            self.wrapped.step()
        finally:
            q = self.data.qpos[self.qadr].copy()
            ratio = np.abs(q - self.last) / self.per_period
            self.worst_ratio = np.maximum(self.worst_ratio, ratio)
            contacts = self._arm_contacts()
            self._contacts.append(contacts)
            self.contact_periods.update(contacts)
            self.history.append(
                (round(self.sim_time, 4), running, self.real.holds.held_name("right"))
            )
            lagging = np.abs(lag) > LAG_WATCH_RAD
            for k in np.flatnonzero(lagging & ~self._lagging):
                self.lag_onsets.append(
                    (
                        round(self.sim_time, 4),
                        self.joint_names[k],
                        round(float(lag[k]), 3),
                        tuple(sorted(contacts)),
                    )
                )
            self._lagging = lagging
            for k in np.flatnonzero(ratio > self.margin):
                seen = collections.Counter(c for period in self._contacts for c in period)
                self.violations.append(
                    Violation(
                        sim_time=round(self.sim_time, 4),
                        joint=self.joint_names[k],
                        step_rad=round(float(abs(q[k] - self.last[k])), 4),
                        ratio=round(float(ratio[k]), 3),
                        lag_rad=round(float(lag[k]), 4),
                        servo_lag_rad=round(float(servo[k]), 4),
                        primitives=running,
                        contacts=tuple(c for c, _ in seen.most_common(6)),
                        leaf_hinges=self._hinges_at_limit(),
                    )
                )
            self._measure_tools(running)
            self.last = q
            self.periods += 1

    def worst(self) -> tuple[str, float]:
        """The joint with the largest ratio so far, and that ratio."""
        k = int(np.argmax(self.worst_ratio))
        return self.joint_names[k], float(self.worst_ratio[k])

    def worst_tool(self) -> tuple[str, float]:
        """The arm whose tool site moved fastest (base frame) so far, and that speed [m/s]."""
        arm = max(ARMS, key=lambda a: self.tool_worst[a])
        return arm, float(self.tool_worst[arm])


class WatchedWorld(WorldWrapper):
    """A world whose executor is wrapped in a :class:`JointSpeedWatch`.

    Args:
        world: A world (:class:`harvest_bt.episode.MujocoWorld` or a
            :class:`~harvest_bt.faults.world.FaultyWorld`).
        margin: The watch's margin.
    """

    def __init__(self, world: Any, margin: float = QPOS_STEP_MARGIN) -> None:
        self.world = world
        self.executor = JointSpeedWatch(world.executor, margin)
        self.watch = self.executor


def measure(
    seed: int, difficulty: str, perceiver: str, max_sim_time_s: float = 90.0
) -> tuple[JointSpeedWatch, Any]:
    """Run one episode with a joint-speed watch; returns the watch and the result."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    world = WatchedWorld(MujocoWorld(seed, difficulty))
    config = EpisodeConfig(
        seed=seed, difficulty=difficulty, perceiver=perceiver, max_sim_time_s=max_sim_time_s
    )
    result = run_episode(world, config)
    return world.watch, result


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        if not part.strip():
            continue
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def main(argv: list[str] | None = None) -> int:
    """Measure episodes and print every violation."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demo", action="store_true", help="the default demo (mixed 0, color)")
    parser.add_argument("--seeds", default="", help="oracle moderate seeds, e.g. 0-7")
    parser.add_argument("--max-sim-time", type=float, default=90.0)
    args = parser.parse_args(argv)
    runs = [(0, "mixed", "color", 300.0)] if args.demo else []
    runs += [(s, "moderate", "oracle", args.max_sim_time) for s in _seeds(args.seeds or "")]
    if not runs:
        parser.error("give --demo and/or --seeds")
    for seed, difficulty, perceiver, limit in runs:
        watch, result = measure(seed, difficulty, perceiver, limit)
        rep = result.report.to_json()
        joint, ratio = watch.worst()
        arm, tool = watch.worst_tool()
        outcomes = [(t["outcome"], t["reason"]) for t in rep["trusses"]]
        print(
            f"{difficulty} seed {seed} {perceiver}: {watch.periods} periods, "
            f"{rep['totals']['sim_time_s']} s sim, {outcomes}; worst {joint} {ratio:.2f}x; "
            f"{len(watch.violations)} violations > {watch.margin}x; fastest tool {arm} "
            f"{tool:.3f} m/s, {len(watch.tool_violations)} periods over its cap",
            flush=True,
        )
        for v in watch.violations:
            print("   ", v.line(), flush=True)
        for tv in watch.tool_violations:
            print("   ", tv.line(), flush=True)
        for t, joint, lag, contacts in watch.lag_onsets:
            print(f"    lag onset t={t:.2f} s {joint} {lag:+.3f} rad; contacts {list(contacts)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
