"""Unit tests of the reach timing: minimum jerk, two-phase speed, pre-grasp, slerp."""

import numpy as np
import pytest

from primitives.executor.trajectory import (
    FAR_FACTOR,
    NEAR_FACTOR,
    NEAR_RADIUS_M,
    PREGRASP_DISTANCE_M,
    SpeedProfile,
    StopPlan,
    TrajectoryError,
    make_segment,
    min_jerk,
    plan_reach,
    quat_angle,
    slerp,
)

Q0 = np.array([1.0, 0.0, 0.0, 0.0])


def _speeds(plan, n=2000):
    ts = np.linspace(0.0, plan.duration, n)
    ps = np.array([plan.sample(t)[0] for t in ts])
    v = np.linalg.norm(np.diff(ps, axis=0), axis=1) / np.diff(ts)
    return ts, ps, v


def test_min_jerk_endpoints_and_symmetry():
    assert min_jerk(0.0) == 0.0 and min_jerk(1.0) == 1.0
    assert min_jerk(-1.0) == 0.0 and min_jerk(2.0) == 1.0
    assert min_jerk(0.5) == pytest.approx(0.5)
    assert min_jerk(0.2) == pytest.approx(1.0 - min_jerk(0.8))


def test_two_phase_mean_speeds():
    prof = SpeedProfile(nominal=0.2)
    start, target = np.zeros(3), np.array([1.0, 0.0, 0.0])
    plan = plan_reach(start, Q0, target, Q0, prof)
    ts, ps, v = _speeds(plan)
    dist = np.linalg.norm(ps[1:] - target, axis=1)
    # Time spent in each phase gives its mean speed.
    far = dist > NEAR_RADIUS_M + 0.05
    near = dist < NEAR_RADIUS_M - 0.05
    dt = np.diff(ts)
    far_mean = np.sum(v[far] * dt[far]) / np.sum(dt[far])
    near_mean = np.sum(v[near] * dt[near]) / np.sum(dt[near])
    # Minimum jerk slows both ends, so compare the ratio and loose absolute bands.
    assert far_mean / near_mean == pytest.approx(FAR_FACTOR / NEAR_FACTOR, rel=0.35)
    assert 0.6 * FAR_FACTOR * 0.2 < far_mean < 1.6 * FAR_FACTOR * 0.2
    assert near_mean < 1.2 * NEAR_FACTOR * 0.2
    # Velocity is continuous: sampled at the 100 Hz control rate the acceleration
    # stays small (no jump at the phase boundary).
    t100 = np.arange(0.0, plan.duration, 0.01)
    p100 = np.array([plan.sample(t)[0] for t in t100])
    v100 = np.linalg.norm(np.diff(p100, axis=0), axis=1) / 0.01
    assert np.max(np.abs(np.diff(v100))) / 0.01 < 3.0  # [m/s^2]; a jump gives > 10


def test_speed_scales_duration():
    a = plan_reach(np.zeros(3), Q0, np.array([0.5, 0, 0]), Q0, SpeedProfile(0.2, scale=1.0))
    b = plan_reach(np.zeros(3), Q0, np.array([0.5, 0, 0]), Q0, SpeedProfile(0.2, scale=0.5))
    assert b.duration == pytest.approx(2 * a.duration, rel=1e-6)


def test_tool_speed_cap_holds():
    prof = SpeedProfile(nominal=1.0, scale=1.25, cap=1.0)
    plan = plan_reach(np.zeros(3), Q0, np.array([1.5, 0.3, 0.2]), Q0, prof)
    _, _, v = _speeds(plan, 4000)
    assert v.max() <= 1.0 + 1e-3
    assert v.max() > 0.9  # the cap binds, it does not slow everything


def test_pregrasp_then_straight_approach():
    target = np.array([0.6, 0.0, 1.0])
    approach = np.array([1.0, 0.0, 0.0])
    plan = plan_reach(np.array([0.1, -0.3, 0.8]), Q0, target, Q0, SpeedProfile(), approach)
    assert len(plan.segments) == 2
    pre = plan.segments[0].p1
    np.testing.assert_allclose(pre, target - PREGRASP_DISTANCE_M * approach)
    # Along the last segment the tool stays on the approach line.
    t0 = plan.segments[0].duration
    for t in np.linspace(t0, plan.duration, 20):
        p, _ = plan.sample(t)
        off = (p - target) - np.dot(p - target, approach) * approach
        assert np.linalg.norm(off) < 1e-9
    np.testing.assert_allclose(plan.sample(plan.duration + 1)[0], target)


def test_orientation_slerp_and_angular_speed():
    q1 = np.array([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])  # 90 deg about z
    prof = SpeedProfile()
    seg = make_segment(np.zeros(3), np.zeros(3), Q0, q1, np.zeros(3), prof)
    assert seg.duration >= 1.875 * (np.pi / 2) / prof.angular - 1e-9
    _, qm = seg.sample(seg.duration / 2)
    assert np.degrees(quat_angle(Q0, qm)) == pytest.approx(45.0, abs=1e-6)
    np.testing.assert_allclose(slerp(Q0, q1, 1.0), q1, atol=1e-12)


def test_stop_plan_is_smooth_and_stops():
    v0 = np.array([0.5, 0.0, 0.0])
    stop = StopPlan.from_state(np.zeros(3), v0, Q0, max_decel=3.0)
    ts = np.linspace(0, stop.duration, 500)
    ps = np.array([stop.sample(t)[0] for t in ts])
    v = np.diff(ps[:, 0]) / np.diff(ts)
    assert v[0] == pytest.approx(0.5, rel=0.02)
    assert abs(v[-1]) < 1e-3
    assert np.max(np.abs(np.diff(v) / np.diff(ts)[1:])) <= 3.0 * 1.05
    np.testing.assert_allclose(stop.sample(10.0)[0], stop.end_position)


def test_bad_inputs_raise():
    with pytest.raises(TrajectoryError, match="nominal must be > 0"):
        SpeedProfile(nominal=0.0)
    with pytest.raises(TrajectoryError, match="no direction"):
        plan_reach(np.zeros(3), Q0, np.ones(3), Q0, SpeedProfile(), np.zeros(3))
