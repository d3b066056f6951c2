"""An opening tool stops short of the other arm (the fingers are no IK joints).

Real MuJoCo physics and mink IK on the robot-only scene: the cutter is brought as close
to the closed right hand as the collision limit lets it (20 mm + 3 mm), on the side
its finger_b opens towards; a ``release`` then opens the hand.
"""

from __future__ import annotations

import mujoco
import numpy as np
from executor_scenes import robot_only

from primitives.executor import Executor, Reason

FINGER = "right/finger_b_link"


def _run(ex, h, max_steps=3000):
    for _ in range(max_steps):
        if ex.poll(h).done:
            break
        ex.step()
    return ex.poll(h)


def _settle_tool(ex, actuator, value, periods=80):
    ex.set_tool(actuator, value)
    for _ in range(periods):
        ex.step()


def _finger_geom(model):
    return next(g for g in range(model.ngeom) if model.body(model.geom_bodyid[g]).name == FINGER)


def _cutter_beside_the_closed_hand():
    model, data = robot_only()
    ex = Executor(model, data)
    front = [1.0, 0.0, 0.0]
    hand = [0.45, -0.05, 1.1]
    h = ex.submit({"arm": "right", "action": "move", "target": hand, "approach": front})
    _run(ex, h)
    g = _finger_geom(model)
    _settle_tool(ex, "right/grip", 0.08)
    opened = data.geom_xpos[g].copy()
    _settle_tool(ex, "right/grip", 0.0)
    closed = data.geom_xpos[g].copy()
    way = (opened - closed) / np.linalg.norm(opened - closed)  # where finger_b opens to
    target = closed + 0.045 * way
    h = ex.submit({"arm": "left", "action": "move", "target": target.tolist(), "approach": front})
    _run(ex, h)  # stops at the collision limit
    return model, data, ex


def _closest_to_the_finger(model, data, ex):
    fromto = np.zeros(6)
    g = _finger_geom(model)
    return min(
        mujoco.mj_geomDistance(model, data, a, g, 0.2, fromto) for a in ex.ik.arms["left"].geoms
    )


def test_release_beside_the_cutter_stops_opening_before_the_minimum_distance():
    model, data, ex = _cutter_beside_the_closed_hand()
    before = _closest_to_the_finger(model, data, ex)
    assert 0.020 < before < 0.026, before  # the IK's minimum (+ its 3 mm margin)
    h = ex.submit({"arm": "right", "action": "release"})
    closest = before
    while not ex.poll(h).done:
        ex.step()
        closest = min(closest, _closest_to_the_finger(model, data, ex))
    r = ex.poll(h)
    assert r.reason is Reason.COLLISION, r
    assert "stopped opening" in r.detail and "right/finger_b_link" in r.detail, r.detail
    assert closest > 0.0195, closest
    width = data.actuator_length[ex.actuator_id("right/grip")]
    assert width < 0.01, width  # it did not open through the cutter


def test_release_away_from_the_other_arm_opens_fully():
    model, data = robot_only()
    ex = Executor(model, data)
    _settle_tool(ex, "right/grip", 0.0)
    r = _run(ex, ex.submit({"arm": "right", "action": "release"}))
    assert r.ok, r
    assert abs(data.actuator_length[ex.actuator_id("right/grip")] - 0.08) < 1e-3


def test_release_of_a_tool_already_wider_than_asked_has_let_go():
    # a held leaf can push the hand's pads apart past the asked opening (colour moderate
    # seed 48: 98 mm); such a release has let go at once, it does not close the fingers
    # down to the asked width nor time out waiting to get there
    model, data = robot_only()
    ex = Executor(model, data)
    _settle_tool(ex, "right/grip", 0.08)
    h = ex.submit({"arm": "right", "action": "release", "grip_width": 0.05})
    r = _run(ex, h)
    assert r.ok, r
    assert r.sim_duration_s <= 2 * ex.control_dt + 1e-9, r.sim_duration_s
    assert data.actuator_length[ex.actuator_id("right/grip")] > 0.075
