"""Joint speeds over whole tree episodes: every arm joint, every 10 ms control period.

The measured qpos change of each arm joint over one period must stay within its
speed limit (3.14 rad/s) times the period, x1.15 (``QPOS_STEP_MARGIN``, as in
``tests/test_executor.py``). :class:`~harvest_bt.faults.joint_speed.JointSpeedWatch`
measures it inside real episodes (MuJoCo + mink, oracle perceiver, moderate scenes)
and names the primitive and the contacts of every violation.

Measured before the executor's commands yielded to pushes (oracle moderate seeds 0-7):
seeds 0, 2, 5 and 6 went over the bound (4.4x, 8.2x, 1.95x, 8.5x), always while an arm
touched a truss; with a held arm yielding, 3.4x, 3.3x, 1.5x; with the servo window and
the push governor of ``primitives.executor.compliance`` (moving arms too), see the README
robustness table. ``python -m harvest_bt.faults.joint_speed --seeds 0-7`` measures it.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.faults.joint_speed import QPOS_STEP_MARGIN, measure  # noqa: E402


def test_joint_speeds_hold_over_a_whole_harvest_episode():
    """Moderate seed 3: leaf grasp, lift, cut, release, home, place, home, rail."""
    watch, result = measure(3, "moderate", "oracle", max_sim_time_s=90.0)
    report = result.report.to_json()
    assert [t["outcome"] for t in report["trusses"]] == ["harvested"]
    actions = {p["json"]["action"] for p in report["primitives"]}
    assert {"grasp", "lift", "cut_and_grip", "place", "home", "move_base"} <= actions
    assert watch.periods == round(report["totals"]["sim_time_s"] / 0.01)
    joint, worst = watch.worst()
    assert 0.5 < worst <= QPOS_STEP_MARGIN, (joint, worst, [v.line() for v in watch.violations])
    assert watch.violations == []


def test_a_held_truss_pushed_by_the_other_hand_does_not_snap_the_held_arm():
    """Moderate seed 0: the right hand's way home pushes the truss the left claws hold.

    It used to push the idle left wrist_1 0.78 rad off its servo target, which then
    sprang back at 4.4x its speed limit; a held arm's command now yields to a push
    (``HOLD_YIELD_RAD``), so the held arm stays within the bound.
    """
    watch, result = measure(0, "moderate", "oracle", max_sim_time_s=90.0)
    assert [t["outcome"] for t in result.report.to_json()["trusses"]] == ["harvested"]
    left = [v for v in watch.violations if v.joint.startswith("left/") and v.sim_time < 12.0]
    assert left == [], [v.line() for v in left]


def test_whole_episode_with_truss_contacts_keeps_the_joint_speed_bound():
    """Moderate seed 4, every joint, every period, an arm pushing a truss.

    A hand's finger on a truss used to leave a wrist joint 0.2 rad behind its command,
    then snap back at 3.4x its speed limit when it slid off (moderate seed 0, before
    the hand went home while the cutter carried the truss to the bin: that seed has no
    push now); the servo window (``primitives.executor.compliance``) keeps the servo
    target near the measured joint, so the freed joint catches up at its limit.
    Oracle moderate seeds 0-9 at 70d92fb: pushes in 8. Since the cutter's arm is kept
    off the truss it cuts and the fingers off every truss (2026-12-24), seeds 0-10
    pushed in 5 (seed 1, this test's until then, in none); with the rachis watched too
    (2026-12-25), seeds 3, 4 and 12 of 0-12 still push; with a carried truss kept off
    the arms, seeds 4 and 12 (seed 3, this test's until then, in none); with the cut
    after letting go of the leaf planned, seed 12 is no longer harvested; this one is
    harvested with 1 push period (the hand's finger), worst 0.88x.
    """
    watch, result = measure(4, "moderate", "oracle", max_sim_time_s=90.0)
    assert [t["outcome"] for t in result.report.to_json()["trusses"]] == ["harvested"]
    # Pushes: an arm part other than the claws that hold it touching a truss.
    pushes = [c for c in watch.contact_periods if "truss" in c and "claw" not in c]
    assert pushes, "no arm pushed a truss: the test measures nothing"
    assert watch.worst()[1] <= QPOS_STEP_MARGIN, [v.line() for v in watch.violations]
