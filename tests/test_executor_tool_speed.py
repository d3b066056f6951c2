"""The tool speed cap (issue 4: "tool speed at most 1 m/s"), measured on the simulated tool.

Plans peak under the cap, but the measured tool site used to pass it: an arm that a
limit held off its reference caught up faster than the reference (the IK's frame task
asks for the whole error in one period), and the left cutter folded onto its own
forearm, which stalled wrist_1 while the other joints went on. Both reaches below
did that (docs/integration_notes.md section 12).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from executor_scenes import robot_only

from primitives.executor import Executor
from primitives.executor.executor import TOOL_COMMAND_SPEED_FRACTION

#: (arm, target [m], speed): the reaches of section 12, 1.09 and 1.10 m/s before.
OVERSHOOTING_REACHES = [
    ("right", (0.6, -0.15, 1.2), 1.0),  # a tool_self row held it off; it caught up
    ("left", (0.6, 0.15, 1.2), 1.25),  # the cutter folded onto its forearm
]


def _tool_speeds(ex: Executor, arm: str, primitive: dict) -> dict[str, float]:
    """Largest per-period speeds of one primitive: measured and commanded tool, joints."""
    site = ex.ik.arms[arm].site
    qadr = ex.ik.arms[arm].qadr
    per_period = ex.joint_speed_limit(arm) * ex.control_dt
    last_tool = ex.data.site_xpos[site].copy()
    last_cmd = ex.commanded_tool_pose(arm)[0]
    last_q = ex.data.qpos[qadr].copy()
    worst = dict.fromkeys(("tool", "command", "joint"), 0.0)
    h = ex.submit(primitive)
    for _ in range(1000):
        if ex.poll(h).done:
            break
        ex.step()
        tool, cmd = ex.data.site_xpos[site].copy(), ex.commanded_tool_pose(arm)[0]
        q = ex.data.qpos[qadr].copy()
        worst["tool"] = max(worst["tool"], float(np.linalg.norm(tool - last_tool)) / ex.control_dt)
        worst["command"] = max(
            worst["command"], float(np.linalg.norm(cmd - last_cmd)) / ex.control_dt
        )
        worst["joint"] = max(worst["joint"], float(np.max(np.abs(q - last_q) / per_period)))
        last_tool, last_cmd, last_q = tool, cmd, q
    assert ex.poll(h).ok, ex.poll(h)
    return worst


@pytest.mark.parametrize(("arm", "target", "speed"), OVERSHOOTING_REACHES)
def test_reaches_that_overshot_keep_the_tool_under_its_cap(arm, target, speed):
    """The measured tool site stays under 1 m/s over every 10 ms period, joints too."""
    model, data = robot_only()
    ex = Executor(model, data)
    cap = ex.profile.arm(arm).max_tool_speed_m_s
    worst = _tool_speeds(
        ex, arm, {"arm": arm, "action": "move", "target": list(target), "speed": speed}
    )
    assert worst["tool"] <= cap, worst
    # The command's bound (linearised in the IK: within a fraction of a percent).
    assert worst["command"] <= TOOL_COMMAND_SPEED_FRACTION * cap * 1.01, worst
    assert worst["joint"] <= 1.0, worst
    # A fast reach: the bound is not met by crawling.
    assert worst["tool"] > 0.6 * cap, worst


def test_ik_tool_step_bound_holds_and_keeps_the_direction():
    """``tool_step_max`` bounds the tool site's step of the QP's solution; off, it is longer."""
    model, data = robot_only()
    ex = Executor(model, data)
    ik = ex.ik
    arm = "right"
    site = ik.arms[arm].site
    q = data.qpos.copy()
    target = data.site_xpos[site] + np.array([0.06, 0.0, 0.03])  # 67 mm: many periods away
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, data.site_xmat[site])
    jac = np.empty((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, site)
    jp = jac[:, ik.arms[arm].dofadr]
    free = ik.driven_velocity(q, {arm: (target, quat)}) * ex.control_dt
    bound = 0.009
    capped = ik.driven_velocity(q, {arm: (target, quat)}, tool_step_max={arm: bound})
    capped = capped * ex.control_dt
    step_free, step_capped = jp @ free, jp @ capped
    assert np.linalg.norm(step_free) > 1.5 * bound
    assert np.linalg.norm(step_capped) <= bound * (1 + 1e-6)
    assert np.linalg.norm(step_capped) > 0.9 * bound
    cosine = step_free @ step_capped / np.linalg.norm(step_free) / np.linalg.norm(step_capped)
    assert cosine > 0.95


def test_joint_speed_watch_measures_both_tool_sites():
    """The episode watch's tool speeds: the worst per arm, and a period over a cap."""
    from harvest_bt.faults.joint_speed import JointSpeedWatch

    model, data = robot_only()
    watch = JointSpeedWatch(Executor(model, data))
    watch.tool_cap = {"left": 1.0, "right": 0.5}  # a low cap for the right arm: periods over
    h = watch.submit({"arm": "right", "action": "move", "target": [0.6, -0.15, 1.2]})
    while not watch.poll(h).done:
        watch.step()
    assert 0.6 < watch.tool_worst["right"] <= 1.0, watch.tool_worst
    assert watch.tool_worst["left"] < 0.05, watch.tool_worst  # the left arm held
    assert watch.worst_tool()[0] == "right"
    over = watch.tool_violations
    assert over and all(v.arm == "right" and v.speed > 0.5 for v in over)
    # Each period over the cap also has its reference (a reach) and commanded speed.
    assert all(0.0 < v.reference <= 1.0 and 0.0 < v.commanded <= 1.0 for v in over), over[0]
    assert "right move" in over[0].line()


#: (seed, difficulty): oracle episodes whose tool passed 1 m/s on main at 9f816d5 (1.42
#: and 1.22 m/s): the cutter held back by the truss and its own forearm on its cut reach
#: (easy 31), an arm held by a leaf and a truss snapping after its command on the way
#: home (moderate 1).
#: Colour moderate 6: the left arm's place turned the torso (the waist, which no
#: primitive commands) by its shoulder_pan's reaction, 0.3 m/s more at the tool (1.10 m/s
#: with the governor before it counted the waist's motion, 1.31 m/s without a governor).
#: Colour hard 50: the cutter arm's cut swept its wrist into the leaf the idle right hand
#: held; the leaf's hold back-drove the right wrist past its motor (1.08 m/s before the
#: executor slowed an arm that touches a body the other hand holds).
FAST_EPISODES = [
    (31, "easy", "oracle"),
    (1, "moderate", "oracle"),
    (6, "moderate", "color"),
    (50, "hard", "color"),
]


@pytest.mark.parametrize(("seed", "difficulty", "perceiver"), FAST_EPISODES)
def test_whole_episodes_keep_both_tools_under_their_cap(seed, difficulty, perceiver):
    """Every 10 ms period of a whole tree episode, both tool sites, in the base frame.

    The executor's tool speed governor (``compliance.tool_speed_governor``) shrinks the
    servo offsets of an arm whose predicted tool step passes ``GOVERNOR_SPEED_M_S``, so
    a joint that a contact held back comes free at the tool's speed, not its own limit.
    """
    from harvest_bt.faults.joint_speed import QPOS_STEP_MARGIN, measure

    watch, result = measure(seed, difficulty, perceiver, max_sim_time_s=90.0)
    assert [t["outcome"] for t in result.report.to_json()["trusses"]] == ["harvested"]
    assert watch.tool_violations == [], [v.line() for v in watch.tool_violations]
    arm, fastest = watch.worst_tool()
    assert 0.6 < fastest <= watch.tool_cap[arm], (arm, fastest)
    assert watch.worst()[1] <= QPOS_STEP_MARGIN, watch.worst()


def test_governor_shrinks_only_offsets_predicted_over_the_speed():
    """The predicted tool step of the governed offsets is at most the bound, same direction."""
    from primitives.executor.compliance import (
        SERVO_RESPONSE_OFFSET,
        SERVO_RESPONSE_VELOCITY,
        tool_speed_governor,
    )

    model, data = robot_only()
    ex = Executor(model, data)
    arm = "left"
    idx = ex.ik.arms[arm]
    jac = np.empty((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, idx.site)
    jp = jac[:, idx.dofadr]
    dt, vmax = ex.control_dt, 0.9

    def predicted(offset, velocity):
        step = SERVO_RESPONSE_OFFSET * offset + SERVO_RESPONSE_VELOCITY * velocity * dt
        return float(np.linalg.norm(jp @ step)) / dt

    still = np.zeros(6)
    small = np.array([0.001, -0.001, 0.002, 0.0, 0.001, 0.0])  # tracking: kept as it is
    assert predicted(small, still) < vmax
    assert tool_speed_governor(small, still, jp, dt, vmax) is small
    # A wrist and a shoulder held back, their servo targets at the servo window.
    held = np.array([0.0, -0.06, 0.0, -0.035, -0.02, 0.0])
    assert predicted(held, still) > 2 * vmax
    out = tool_speed_governor(held, still, jp, dt, vmax)
    assert predicted(out, still) == pytest.approx(vmax, rel=1e-9)
    assert np.allclose(out / np.linalg.norm(out), held / np.linalg.norm(held))
    # Coasting faster than the bound (a push) along the offsets: they shrink to zero
    # (the servo brakes); against them, the offsets brake it under the bound: kept.
    coasting = held / np.linalg.norm(held)
    coasting *= 2 * vmax / predicted(still, coasting)
    assert predicted(held, -coasting) <= vmax
    assert np.array_equal(tool_speed_governor(held, coasting, jp, dt, vmax), np.zeros(6))
    assert tool_speed_governor(held, -coasting, jp, dt, vmax) is held


def test_governor_counts_the_tool_drift_of_joints_it_does_not_command():
    """A drift (the waist turning the arm) adds to the predicted step: offsets shrink more."""
    from primitives.executor.compliance import SERVO_RESPONSE_OFFSET, tool_speed_governor

    model, data = robot_only()
    ex = Executor(model, data)
    idx = ex.ik.arms["right"]
    jac = np.empty((3, model.nv))
    mujoco.mj_jacSite(model, data, jac, None, idx.site)
    jp = jac[:, idx.dofadr]
    dt, vmax, still = ex.control_dt, 0.85, np.zeros(6)
    offset = np.array([0.0, -0.03, 0.0, -0.02, -0.01, 0.0])
    offset *= 0.7 * vmax * dt / np.linalg.norm(jp @ (SERVO_RESPONSE_OFFSET * offset))
    u = jp @ (SERVO_RESPONSE_OFFSET * offset)
    assert 0.5 * vmax * dt < np.linalg.norm(u) < vmax * dt  # alone: kept
    assert tool_speed_governor(offset, still, jp, dt, vmax) is offset
    drift = 0.5 * vmax * dt * u / np.linalg.norm(u)  # the same way: over the bound
    out = tool_speed_governor(offset, still, jp, dt, vmax, drift=drift)
    step = jp @ (SERVO_RESPONSE_OFFSET * out) + drift
    assert np.linalg.norm(step) == pytest.approx(vmax * dt, rel=1e-9)
    # A drift the other way brakes the tool: the offsets are kept.
    assert tool_speed_governor(offset, still, jp, dt, vmax, drift=-drift) is offset


def test_executor_governor_bound_covers_the_waist():
    """The cheap bound on the waist's tool step is at least its Jacobian column's."""
    model, data = robot_only()
    ex = Executor(model, data)
    w = ex._waist_dof
    assert w is not None
    data.qvel[w] = 0.7
    jac = np.empty((3, model.nv))
    for arm in ("left", "right"):
        mujoco.mj_jacSite(model, data, jac, None, ex.ik.arms[arm].site)
        exact = float(np.linalg.norm(jac[:, w])) * 0.7 * ex.control_dt
        assert exact <= ex._waist_bound(arm) < 8 * exact


def test_governor_feedback_slows_an_arm_that_outruns_its_prediction():
    """The factor: measured over predicted, within [1, max]; small predictions decay it."""
    from primitives.executor.compliance import (
        GOVERNOR_FACTOR_MAX,
        GOVERNOR_FEEDBACK_MIN_M_S,
        governor_feedback,
    )

    dt = 0.01
    predicted = 0.85 * dt
    assert governor_feedback(1.0, 1.1 * predicted, predicted, dt) == pytest.approx(1.1)
    assert governor_feedback(1.3, 0.9 * predicted, predicted, dt) == 1.0  # under: none
    assert governor_feedback(1.0, 3.0 * predicted, predicted, dt) == GOVERNOR_FACTOR_MAX
    small = 0.5 * GOVERNOR_FEEDBACK_MIN_M_S * dt
    assert governor_feedback(1.4, 10 * small, small, dt) == pytest.approx(1.2)


def test_executor_governor_factor_resets_when_not_governed():
    """An arm the governor left alone for a period starts again at factor 1."""
    model, data = robot_only()
    ex = Executor(model, data)
    ex._governor_factor["right"] = 1.4
    ex._governor_last["right"] = (float(data.time) - 5 * ex.control_dt, data.qpos[:6].copy(), 1.0)
    offset = np.full(6, 1e-3)
    ex._govern("right", offset)
    assert ex._governor_factor["right"] == 1.0
    assert ex._governor_arm_step["right"] == ex._governor_step
