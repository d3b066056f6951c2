"""Faults injected at run time: the tree recovers, arms never jump, the report says so.

Real episodes (MuJoCo + mink, the oracle perceiver where perception is not the
point, the easy scene of seed 1) run with one fault kind each from a seeded
:class:`FaultPlan`. The leaf slip needs a lifted leaf, which the example command
file ``lift_leaf_and_cut.json`` makes on the default scene; it is tested there
through the :class:`FaultyExecutor` alone.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.episode import EpisodeConfig, MujocoWorld  # noqa: E402
from harvest_bt.faults import (  # noqa: E402
    EXECUTOR_FAULTS,
    FAULT_KINDS,
    PERCEIVER_FAULTS,
    FaultPlan,
    FaultPlanError,
    FaultSpec,
    FaultState,
    FaultyExecutor,
    JointStepMonitor,
    run_faulty_episode,
)
from primitives.executor import Reason  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "commands" / "lift_leaf_and_cut.json"
#: Easy scenes tried, in order, for one the tree harvests without faults (the faults
#: of the place and the cut need a run that gets that far).
CANDIDATE_SEEDS = (0, 2, 4, 5, 1)
#: Kinds an easy, unoccluded episode gives a chance to (no leaf is lifted there).
EPISODE_KINDS = [k for k in FAULT_KINDS if k != "leaf_slip"]


def _episode(plan: FaultPlan, seed: int, perceiver: str = "oracle"):
    world = MujocoWorld(seed, "easy", noise=False)
    config = EpisodeConfig(seed=seed, difficulty="easy", perceiver=perceiver, max_sim_time_s=60.0)
    return world, run_faulty_episode(world, config, plan)


@pytest.fixture(scope="module")
def seed():
    """The first candidate easy scene harvested without faults."""
    tried = {}
    for s in CANDIDATE_SEEDS:
        report = _episode(FaultPlan(), s)[1].report.to_json()
        tried[s] = [(t["outcome"], t["reason"]) for t in report["trusses"]]
        if tried[s] == [("harvested", "")]:
            assert report["injected_faults"] == []
            assert report["max_joint_step_rad"] < report["joint_step_bound_rad"]
            return s
    pytest.fail(f"no easy scene was harvested without faults: {tried}")


@pytest.mark.parametrize("kind", EPISODE_KINDS)
def test_episode_recovers_from_fault(seed, kind):
    world, result = _episode(FaultPlan.of(kind, seed=7), seed)
    report = result.report.to_json()
    injected = report["injected_faults"]
    assert [f["kind"] for f in injected] == [kind], injected
    # The episode completes, within its time limit, with both arms free and still.
    assert result.finished
    assert report["totals"]["sim_time_s"] < 60.0
    assert not result.runtime.channel.running()
    assert all(p["status"] != "running" for p in report["primitives"])
    # No jump: no arm joint moved more than its speed limit allows in one period.
    assert 0.0 <= report["max_joint_step_rad"] < report["joint_step_bound_rad"]
    qvel = world.data.qvel[
        np.concatenate([world.executor.ik.arms[a].dofadr for a in ("left", "right")])
    ]
    assert np.max(np.abs(qvel)) < 0.5
    # The report says what became of the truss, and why when it was not harvested.
    (truss,) = report["trusses"]
    assert truss["outcome"] in ("harvested", "failed", "skipped", "dropped", "missed")
    if truss["outcome"] != "harvested":
        assert truss["reason"]
    assert truss["leaf_attempts"] <= 4


def test_one_bad_vlm_reply_on_q1_still_harvests(seed):
    """A VLM reply that is not JSON on the first Q1 (target ordering): harvested anyway.

    (A second failure, on the OcclusionCheck's own Q1, fails the truss with the reason
    ``perception``: the tree does not ask again. bench_robustness counts such cases.)
    """
    _, result = _episode(FaultPlan((FaultSpec("vlm_not_json", question="occlusion"),)), seed)
    report = result.report.to_json()
    assert [f["kind"] for f in report["injected_faults"]] == ["vlm_not_json"]
    assert [t["outcome"] for t in report["trusses"]] == ["harvested"]
    errors = [d for d in report["decisions"] if "error" in d["answer"]]
    assert len(errors) == 1 and "vlm perceiver, occlusion" in errors[0]["answer"]["error"]


def test_slip_on_the_way_to_the_bin_is_a_dropped_truss(seed):
    _, result = _episode(FaultPlan.of("truss_slip", delay_s=0.2), seed)
    report = result.report.to_json()
    (truss,) = report["trusses"]
    assert truss["outcome"] == "dropped"
    place = [p for p in report["primitives"] if p["json"]["action"] == "place"]
    assert place and place[0]["reason"] == "dropped"


def test_unreachable_mid_motion_stops_the_arm_and_fails_the_truss(seed):
    _, result = _episode(FaultPlan.of("ik_unreachable", delay_s=0.2), seed)
    report = result.report.to_json()
    failed = [p for p in report["primitives"] if p["status"] == "failed"]
    assert failed and failed[0]["reason"] == "unreachable"
    # Retried to a harvest, or the truss failed with that reason.
    truss = report["trusses"][0]
    assert truss["outcome"] == "harvested" or truss["reason"] == "unreachable", truss


def test_step_error_is_caught_by_the_safety_guard(seed):
    _, result = _episode(FaultPlan.of("step_raises", after_s=0.5), seed)
    report = result.report.to_json()
    assert any("injected fault step_raises" in f["reason"] for f in report["faults"])
    assert report["trusses"][0]["outcome"] == "failed"


def test_leaf_slips_out_of_the_hand_mid_lift():
    """The example file's leaf lift, with the hand's hold switched off 0.2 s into it."""
    from harvest_bt.scene import default_scene
    from primitives.executor import Executor
    from primitives.validation import load_command_file

    scene = default_scene(0)
    data = scene.make_data()
    real = Executor(scene.model, data)
    ex = FaultyExecutor(real, FaultPlan.of("leaf_slip", delay_s=0.2))
    held_during_lift = []
    for p in load_command_file(EXAMPLE).primitives[:3]:  # move_base, grasp, lift
        # Joint steps measured over the lift, where the fault acts (the grasp itself
        # has a 0.098 rad wrist step in one period as the pads clamp, fault or not).
        monitor = JointStepMonitor(real)
        h = ex.submit(p)
        while not ex.poll(h).done:
            ex.step()
            monitor()
            if p.action == "lift":
                held_during_lift.append(real.holds.held_name("right"))
        result = ex.poll(h)
        if p.action == "lift":
            # Without the leaf the hand ends its lift on the arm-torso guard a few mm
            # short (the pose was planned with the leaf's pull): calm, not a failure.
            assert result.ok or (
                result.reason is Reason.COLLISION and result.final_error_mm < 5.0
            ), result
        else:
            assert result.ok, (p.action, result)
        if p.action == "grasp":
            assert real.holds.held_name("right") == "plant2/leaf1"
    assert held_during_lift[0] == "plant2/leaf1"
    assert held_during_lift[-1] is None  # the leaf slipped out and stayed out
    (entry,) = ex.state.log
    assert entry["kind"] == "leaf_slip" and "plant2/leaf1 slipped" in entry["detail"]
    assert monitor.max_step < monitor.bound


#: Moderate scene whose first leaf grasp and lift succeed (oracle perceiver). Seed 3:
#: since the first grasp comes in along +y (e42e001) the slipped leaf of seeds 0 and 5
#: comes to rest on the open hand and rides up with it (a physical outcome, not the
#: fall this test is about), and seed 1's falls back more slowly than 0.2 s.
SLIP_SEED = 3


def test_tree_recovers_when_the_leaf_slips_out_of_the_hand_mid_lift():
    """A tree episode: the leaf slips 0.12 s into the lift, falls back, the tree regrasps.

    Without the fault this episode harvests with one leaf attempt (grasp, 0.31 s lift).
    """
    from harvest_bt.faults.joint_speed import QPOS_STEP_MARGIN, WatchedWorld

    box = {}

    def watched(faulty):
        box["world"] = WatchedWorld(faulty)
        return box["world"]

    world = MujocoWorld(SLIP_SEED, "moderate")
    config = EpisodeConfig(
        seed=SLIP_SEED, difficulty="moderate", perceiver="oracle", max_sim_time_s=90.0
    )
    plan = FaultPlan.of("leaf_slip", delay_s=0.12, seed=3)
    hinge_q = []  # (sim time [s], every leaf hinge's angle [rad]) per tick
    hinges = {
        world.model.joint(j).name: world.model.jnt_qposadr[j]
        for j in range(world.model.njnt)
        if world.model.joint(j).name.endswith("/hinge") and "/leaf" in world.model.joint(j).name
    }

    def on_tick(runtime):
        hinge_q.append((world.data.time, {n: float(world.data.qpos[a]) for n, a in hinges.items()}))

    result = run_faulty_episode(world, config, plan, wrap=watched, on_tick=on_tick)
    watch = box["world"].watch
    report = result.report.to_json()
    # The report records the fault: during the right hand's lift, the leaf it held.
    (entry,) = report["injected_faults"]
    assert entry["kind"] == "leaf_slip" and entry["site"] == "right lift", entry
    t_slip = entry["sim_time"]
    before = [h for h in watch.history if h[0] <= t_slip]
    assert "right lift" in before[-1][1] and before[-1][2] is not None, before[-1]
    leaf = before[-1][2]
    assert f"{leaf} slipped" in entry["detail"]
    after = [h for h in watch.history if h[0] > t_slip]
    lift_rest = []  # the periods of that lift after the slip
    for h in after:
        if "right lift" not in h[1]:
            break
        lift_rest.append(h)
    assert lift_rest and all(h[2] is None for h in lift_rest)  # the lift went on, empty
    # The leaf fell back on its hinge (not pinched, not carried up on a finger), while
    # the regrasp lifted it (as the first lift would have) by more than 0.3 rad.
    name = f"{leaf}/hinge"
    t_end = lift_rest[-1][0]
    fallen = [q[name] for t, q in hinge_q if t_slip + 0.2 <= t <= t_end + 0.5]
    assert fallen and max(fallen) < 0.1, fallen
    assert max(q[name] for t, q in hinge_q if t > t_end + 0.5) > 0.3
    # The tree noticed: re-evaluation after that lift saw the cut point still hidden.
    looks = [d for d in report["decisions"] if d["node"] == "ReEvaluate"]
    assert looks and looks[0]["answer"]["progress"] is False, looks
    assert looks[0]["answer"]["occluded"] is True
    # ... and retried within bounds: a second grasp, of the same leaf, then the harvest
    # (or the truss was skipped with a reason).
    grasps = [p for p in report["primitives"] if p["json"]["action"] == "grasp"]
    (truss,) = report["trusses"]
    assert 2 <= truss["leaf_attempts"] <= config.max_leaf_attempts, truss
    assert len(grasps) >= 2
    assert truss["outcome"] == "harvested" or truss["reason"], truss
    assert truss["outcome"] == "harvested", truss  # measured: harvested on the retry
    assert watch.history[-1][2] is None  # the hand let go of the leaf at the end
    # The episode completed, both arms idle and still.
    assert result.finished and not result.runtime.channel.running()
    assert all(p["status"] != "running" for p in report["primitives"])
    # No jump anywhere in the episode: every arm joint within its speed limit x1.15
    # every 10 ms (the slip, the empty lift, the regrasp, the retreats).
    joint, worst = watch.worst()
    assert worst <= QPOS_STEP_MARGIN, (joint, worst, [v.line() for v in watch.violations])
    assert report["max_joint_step_rad"] < report["joint_step_bound_rad"]


# ----------------------------------------------------------------- the plan itself
def test_plan_draws_are_seeded_and_reproducible():
    plan = FaultPlan((FaultSpec("step_raises", probability=0.3, times=1000),), seed=11)
    a, b = FaultState(plan), FaultState(plan)
    draws_a = [a.draw(0, t * 0.01) for t in range(500)]
    draws_b = [b.draw(0, t * 0.01) for t in range(500)]
    assert draws_a == draws_b
    assert 100 < sum(draws_a) < 200
    other = FaultState(FaultPlan(plan.faults, seed=12))
    assert [other.draw(0, t * 0.01) for t in range(500)] != draws_a


def test_plan_timing_rules():
    state = FaultState(FaultPlan((FaultSpec("step_raises", after_s=1.0, nth=2, times=2),)))
    fired = [t for t in range(300) if state.draw(0, t * 0.01)]
    assert fired == [102, 103]  # from 1 s, after two skipped opportunities, twice


def test_plan_round_trips_and_rejects_bad_input():
    plan = FaultPlan.of("truss_slip", "vlm_timeout", seed=5, delay_s=0.4)
    assert FaultPlan.from_json(plan.to_json()) == plan
    for bad, words in [
        ({"faults": [{"kind": "meteor"}]}, "'meteor' is not a fault"),
        ({"faults": [{"kind": "no_depth", "question": "occlusion"}]}, "valid: ['leaf_grasp"),
        ({"faults": [{"kind": "step_raises", "probability": 2}]}, "probability must be in 0..1"),
        ({"faults": [{"kind": "step_raises", "after_s": float("nan")}]}, "after_s must be"),
        ({"faults": [{"kind": "step_raises", "when": 3}]}, "unknown fields ['when']"),
        ({"seed": "x"}, "seed must be an integer"),
        ({"faults": [], "extra": 1}, "unknown keys ['extra']"),
    ]:
        with pytest.raises(FaultPlanError, match=None) as info:
            FaultPlan.from_json(bad)
        assert words in str(info.value), (bad, str(info.value))
    assert set(FAULT_KINDS) == set(PERCEIVER_FAULTS) | set(EXECUTOR_FAULTS)
