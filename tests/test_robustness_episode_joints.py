"""Joint speeds over whole tree episodes: every arm joint, every 10 ms control period.

The measured qpos change of each arm joint over one period must stay within its
speed limit (3.14 rad/s) times the period, x1.15 (``QPOS_STEP_MARGIN``, as in
``tests/test_executor.py``). :class:`~harvest_bt.faults.joint_speed.JointSpeedWatch`
measures it inside real episodes (MuJoCo + mink, oracle perceiver, moderate scenes)
and names the primitive and the contacts of every violation.

Measured (oracle moderate seeds 0-7, 90 s limit): seeds 1, 3, 4 and 7 stay within
the bound (worst 1.13x, 1.00x, 1.14x, 1.10x); seeds 0, 2, 5 and 6 do not (4.4x,
8.2x, 1.95x, 8.5x), always while an arm touches a truss: see the xfail below and
``python -m harvest_bt.faults.joint_speed --seeds 0-7``.
"""

from __future__ import annotations

import os

import pytest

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


@pytest.mark.xfail(
    strict=True,
    reason=(
        "executor: the right hand's 'home' after ReleaseLeaf sweeps its finger into the truss "
        "the left claws hold; the idle left wrist_1 (28 N m servo) is pushed 0.78 rad off its "
        "servo target, then springs back at 4.4x its speed limit (t=11.0-11.2 s) when the "
        "finger slides off. Fix in primitives/executor (lead): an idle arm's servo target "
        "kept within the tracking bound of the measured joint, and/or the held truss in the "
        "other arm's collision set."
    ),
)
def test_a_held_truss_pushed_by_the_other_hand_does_not_snap_the_wrist():
    """Moderate seed 0: the violation measured, with what caused it."""
    watch, result = measure(0, "moderate", "oracle", max_sim_time_s=90.0)
    worst = max(watch.violations, key=lambda v: v.ratio, default=None)
    if worst is not None:
        # The cause as measured: keep the xfail honest about what it waits for.
        assert worst.joint == "left/wrist_1" and worst.primitives == ("right home",), worst
        assert any("right/finger" in c and "truss" in c for c in worst.contacts), worst
    assert watch.worst()[1] <= QPOS_STEP_MARGIN, [v.line() for v in watch.violations]
