"""Servo window and push governor (``primitives.executor.compliance``): the logic.

The physics (a truss pushing an arm off its command inside an episode) is measured in
``tests/test_robustness_episode_joints.py``.
"""

from __future__ import annotations

import numpy as np

from primitives.executor.compliance import (
    ACCELERATION_PERIODS,
    PUSH_DECREASE,
    PUSH_MIN_SCALE,
    PUSH_RECOVER,
    SERVO_WINDOW_LEADS,
    PushGovernor,
    servo_window,
    step_bounds,
)

LEAD = np.array([0.0186, 0.0087])
LIMIT = np.array([3.14, 3.14])
BOUND = np.full(2, 0.0236)


def test_servo_window_clips_far_targets_and_keeps_near_ones():
    measured = np.array([0.5, -1.0])
    window = SERVO_WINDOW_LEADS * LEAD * LIMIT
    far = measured + np.array([0.2, -0.3])
    near = measured + 0.5 * window
    assert np.allclose(servo_window(far, measured, LEAD, LIMIT), measured + [1, -1] * window)
    assert np.array_equal(servo_window(near, measured, LEAD, LIMIT), near)


def test_servo_window_stall_torque_exceeds_the_force_limits():
    """kp x window > force limit: a blocked joint still pushes with its full torque."""
    kp = np.array([20000.0, 2000.0])
    force_limit = np.array([150.0, 28.0])
    assert np.all(kp * SERVO_WINDOW_LEADS * LEAD * LIMIT > force_limit)


def test_governor_slows_an_arm_pushed_away_from_its_command_and_recovers():
    gov = PushGovernor()
    offset = np.array([0.0, 0.08])  # wrist 0.08 rad past its command ...
    pushed = np.array([0.0, 2.5])  # ... and moving further away at 2.5 rad/s
    scales = [gov.update(offset, pushed, BOUND, LIMIT) for _ in range(10)]
    assert scales[0] == PUSH_DECREASE
    assert scales[-1] == PUSH_MIN_SCALE
    assert gov.pushed_periods == 10
    # Returning towards the command (velocity against the offset) is no push.
    back = gov.update(offset, -pushed, BOUND, LIMIT)
    assert np.isclose(back, PUSH_MIN_SCALE + PUSH_RECOVER)
    for _ in range(40):
        gov.relax()
    assert gov.scale == 1.0


def test_governor_ignores_fast_motion_on_command_and_small_offsets():
    gov = PushGovernor()
    fast = np.array([3.0, -3.0])
    assert gov.update(np.array([0.001, -0.002]), fast, BOUND, LIMIT) == 1.0
    assert gov.update(np.array([0.05, 0.0]), np.array([1.0, 0.0]), BOUND, LIMIT) == 1.0
    assert gov.pushed_periods == 0


def test_step_bounds_keep_the_command_near_the_joint_and_its_speed_up_gradual():
    dt = 0.01
    step_max = np.full(3, 0.0314)
    room = 0.0314 / ACCELERATION_PERIODS
    measured = np.zeros(3)
    commanded = np.array([0.03, -0.01, 0.0])  # joint 0 ahead by more than the bound
    previous = np.array([1.0, -2.0, 0.0])  # rad/s
    lo, hi = step_bounds(measured, commanded, np.full(3, 0.0236), previous, step_max, dt)
    assert np.all(lo <= 0.0) and np.all(hi >= 0.0)  # a QP can always stand still
    # Joint 0 (ahead of its joint, moving on at 1 rad/s): may stop, not go on; it may
    # reverse by one acceleration step only.
    assert hi[0] == 0.0 and np.isclose(lo[0], -room)
    # Joint 1 (-2 rad/s): the tracking bound is tighter than the speed it has ...
    assert np.isclose(lo[1], -0.0136) and np.isclose(hi[1], room)
    # Joint 2 (at rest): one acceleration step either way.
    assert np.isclose(hi[2], room) and np.isclose(lo[2], -room)
