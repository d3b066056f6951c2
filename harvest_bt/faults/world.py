"""Running an episode with a fault plan, without touching the episode code.

:class:`FaultyWorld` wraps a :class:`~harvest_bt.episode.SimWorld`: its executor is a
:class:`~harvest_bt.faults.executor.FaultyExecutor` and its perceivers are wrapped in
a :class:`~harvest_bt.faults.perceiver.FaultyPerceiver`, both sharing one
:class:`~harvest_bt.faults.plan.FaultState`. :func:`run_faulty_episode` runs
:func:`harvest_bt.episode.run_episode` on it and adds to the report

- ``injected_faults``: every fault injected (kind, sim time, site, what it did);
- ``fault_plan``: the plan, as JSON;
- ``max_joint_step_rad``: the largest change of any arm joint over one control
  period (a jump would show here), and ``joint_step_bound_rad``: the bound it must
  stay under (the fastest arm joint's speed limit times the control period, x1.5).

The guard's own ``faults`` list and every truss's ``outcome``/``reason`` say how the
tree reacted.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harvest_bt.faults.executor import FaultyExecutor
from harvest_bt.faults.perceiver import FaultyPerceiver
from harvest_bt.faults.plan import FaultPlan, FaultState

#: Margin on the per-period joint-speed bound for "no jump" [1].
JUMP_MARGIN = 1.5


class JointStepMonitor:
    """Largest per-control-period change of the arm joints, measured after each step.

    Args:
        executor: The real executor (``model``, ``data``, ``ik.arms``, ``control_dt``).
    """

    def __init__(self, executor: Any) -> None:
        self.executor = executor
        self.qadr = np.concatenate([executor.ik.arms[a].qadr for a in ("left", "right")])
        self.last = executor.data.qpos[self.qadr].copy()
        self.max_step = 0.0
        limits = np.concatenate([executor.joint_speed_limit(a) for a in ("left", "right")])
        self.bound = float(np.max(limits) * executor.control_dt * JUMP_MARGIN)

    def __call__(self) -> None:
        """Measure the step just taken."""
        q = self.executor.data.qpos[self.qadr]
        self.max_step = max(self.max_step, float(np.max(np.abs(q - self.last))))
        self.last = q.copy()


class _MonitoredExecutor(FaultyExecutor):
    """A FaultyExecutor that measures joint steps after every control period."""

    def __init__(self, inner: Any, plan: FaultPlan, state: FaultState) -> None:
        super().__init__(inner, plan, state)
        self.monitor = JointStepMonitor(inner)

    def step(self) -> None:
        """Step (faults first), then measure."""
        try:
            super().step()
        finally:
            self.monitor()


class WorldWrapper:
    """A simulated world that delegates to a wrapped one (for wrappers of its parts).

    Subclasses set ``self.world`` and replace the parts they wrap (``executor``,
    :meth:`make_perceiver`); everything else is the wrapped world's.
    """

    world: Any

    def __getattr__(self, name: str) -> Any:
        return getattr(self.__dict__["world"], name)

    @property
    def trusses(self) -> Any:
        """Ground truth of the wrapped world (scoring only)."""
        return self.world.trusses

    @property
    def working_positions(self) -> Any:
        """Rail positions of the wrapped world."""
        return self.world.working_positions

    def observe(self) -> Any:
        """Render the wrapped world's head camera."""
        return self.world.observe()

    def truss_state(self, truss_id: str) -> str:
        """The wrapped world's truss state (scoring only)."""
        return str(self.world.truss_state(truss_id))

    def make_perceiver(self, name: str) -> Any:
        """The wrapped world's perceiver ``name``."""
        return self.world.make_perceiver(name)


class FaultyWorld(WorldWrapper):
    """A simulated world whose executor and perceivers inject a plan's faults.

    Args:
        world: The real world (e.g. :class:`harvest_bt.episode.MujocoWorld`).
        plan: The fault plan.
    """

    def __init__(self, world: Any, plan: FaultPlan) -> None:
        self.world = world
        self.plan = plan
        self.state = FaultState(plan)
        self.executor = _MonitoredExecutor(world.executor, plan, self.state)
        self.perceivers: list[FaultyPerceiver] = []

    def make_perceiver(self, name: str) -> FaultyPerceiver:
        """The wrapped world's perceiver ``name``, wrapped to inject the plan's faults."""
        perceiver = FaultyPerceiver(self.world.make_perceiver(name), self.plan, self.state)
        self.perceivers.append(perceiver)
        return perceiver

    def close(self) -> None:
        """Close what the perceivers opened (the VLM timeout's socket)."""
        for p in self.perceivers:
            p.close()


def run_faulty_episode(
    world: Any,
    config: Any,
    plan: FaultPlan,
    recorder: Any = None,
    on_tick: Any = None,
    wrap: Any = None,
) -> Any:
    """Run an episode with the plan's faults; the report says what was injected.

    Args:
        world: The real world.
        config: :class:`harvest_bt.episode.EpisodeConfig`.
        plan: The fault plan.
        recorder: Rerun recorder, or None.
        on_tick: Called after every tick with the runtime.
        wrap: Called with the faulty world; the episode runs on what it returns (e.g.
            :class:`harvest_bt.faults.joint_speed.WatchedWorld`, to watch every joint).

    Returns:
        The :class:`harvest_bt.episode.EpisodeResult`, its report with the keys above.
    """
    from harvest_bt.episode import run_episode
    from harvest_bt.report import Report

    faulty = FaultyWorld(world, plan)
    try:
        run_on = faulty if wrap is None else wrap(faulty)
        result = run_episode(run_on, config, recorder=recorder, on_tick=on_tick)
    finally:
        faulty.close()
    monitor = faulty.executor.monitor
    data = result.report.to_json()
    data["injected_faults"] = faulty.state.report()
    data["fault_plan"] = plan.to_json()
    data["max_joint_step_rad"] = round(monitor.max_step, 6)
    data["joint_step_bound_rad"] = round(monitor.bound, 6)
    result.report = Report.model_validate(data)
    return result
