"""Same seed and inputs, same report (timings aside): two runs, with and without faults.

The eval engineer's backend test checks outcome identity between the local pool and
Ray; this checks whole reports of two local runs in one process, the colour
perceiver with sensor noise on, and a seeded fault plan.
"""

from __future__ import annotations

import os
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode  # noqa: E402
from harvest_bt.faults import FaultPlan, FaultSpec, run_faulty_episode  # noqa: E402

#: Keys holding wall-clock timings (they differ between runs by nature).
TIMING_KEYS = ("wall_time_s", "perception_wall_s", "latency_ms")


def strip_timings(value: Any) -> Any:
    """The value without wall-clock timings (keys named or ending as TIMING_KEYS)."""
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items() if not str(k).endswith(TIMING_KEYS)}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def _report(seed: int, plan: FaultPlan | None = None) -> dict[str, Any]:
    world = MujocoWorld(seed, "easy", noise=True)
    config = EpisodeConfig(seed=seed, difficulty="easy", perceiver="color", max_sim_time_s=40.0)
    if plan is None:
        return run_episode(world, config).report.to_json()
    return run_faulty_episode(world, config, plan).report.to_json()


def test_two_runs_give_identical_reports():
    a, b = _report(0), _report(0)
    assert a["primitives"], "the episode did something"
    assert strip_timings(a) == strip_timings(b)


def test_two_runs_with_a_seeded_fault_plan_give_identical_reports():
    plan = FaultPlan(
        (
            FaultSpec("perceiver_raises", question="occlusion", probability=0.5, times=3),
            FaultSpec("step_raises", after_s=0.5, probability=0.02, times=2),
        ),
        seed=4,
    )
    a, b = _report(0, plan), _report(0, plan)
    assert a["injected_faults"], "the plan fired"
    assert strip_timings(a) == strip_timings(b)
