"""Tick-by-tick tests of the leaf side's shortcuts: a lift that stopped short, a leaf at
its limit, and a grasp that stopped on its way in (the hand backs off, not home)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fakes import FakeExecutor, FakePerceiver, FakeWorld

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.grasp_leaf import LEAF_AT_LIMIT, RETREAT_M
from harvest_bt.behaviours.runtime import TreeRuntime
from harvest_bt.behaviours.trees import build_tree
from harvest_bt.perception.answers import PointAnswer
from harvest_bt.perception.errors import PerceptionError


class ShortLiftExecutor(FakeExecutor):
    """A fake executor whose scripted ``short`` lift stops ``lift_error_mm`` short.

    The hand keeps the leaf (the leaf's hinge held it back); ``short_clear`` does the
    same but the leaf has turned far enough to uncover the truss.
    """

    def __init__(self, world, script=None, lift_error_mm=3.0):
        super().__init__(world, script)
        self.lift_error_mm = lift_error_mm
        self.errors: dict[int, float] = {}

    def _finish(self, job):
        p = job.primitive
        if p["action"] == "lift" and job.outcome in ("short", "short_clear"):
            job.status, job.reason = "failed", "ik_stalled"
            job.held = self.held["right"]
            self.errors[job.handle] = self.lift_error_mm
            if job.outcome == "short_clear" and job.held:
                tid, leaf = job.held.split("/leaf")
                self._truss(tid).lifted.add(int(leaf))
            return
        super()._finish(job)

    def poll(self, handle):
        result = super().poll(handle)
        if handle in self.errors:
            result = replace(result, final_error_mm=self.errors[handle])
        return result


class HeldLeafEye(FakePerceiver):
    """Q2 sees the leaf the hand holds where the hand took it (its last lift's target)."""

    def __init__(self, world, executor):
        super().__init__(world)
        self.executor = executor

    def leaf_grasp_point(self, obs, truss):
        answer = super().leaf_grasp_point(obs, truss)
        if self.executor.held["right"] is None:
            return answer
        lifts = [p for p in self.executor.submitted if p["action"] == "lift"]
        return PointAnswer(latency_ms=0.3, pixel=answer.pixel, point=tuple(lifts[-1]["target"]))


def runtime(leaves, script, executor_cls=ShortLiftExecutor, eye_cls=FakePerceiver, **kw):
    world = FakeWorld([list(leaves)])
    executor = executor_cls(world, script, **kw)
    eye = eye_cls(world, executor) if eye_cls is HeldLeafEye else eye_cls(world)
    rt = TreeRuntime(build_tree("copick"), executor, eye, world.observe, steps_per_tick=5)
    return rt, world, executor, eye


def run(rt, max_ticks=4000):
    for _ in range(max_ticks):
        if rt.done:
            break
        rt.tick()
    assert rt.done


def sent(rt, arm=None):
    """(node, action, status) of every primitive in the report, move_base left out."""
    return [
        (p["node"], p["json"]["action"], p["status"])
        for p in rt.channel.report()
        if p["json"]["action"] != "move_base" and (arm is None or p["json"]["arm"] == arm)
    ]


def outcome():
    return blackboard.read("outcomes")["truss0"]


def test_a_lift_that_stops_a_few_mm_short_with_the_leaf_held_goes_on_to_look_again():
    rt, world, ex, _ = runtime([0.6], {"lift": ["short_clear"]})
    run(rt)
    o = outcome()
    assert (o.outcome, o.leaf_attempts) == ("harvested", 1)
    # one grasp and one lift: no release, retraction home and second grasp
    assert sent(rt, "right")[:2] == [
        ("GraspLeaf", "grasp", "succeeded"),
        ("GraspLeaf", "lift", "failed"),
    ]
    assert [a for _, a, _ in sent(rt, "right")].count("grasp") == 1
    assert not any(n.startswith("Retract") for n, _, _ in sent(rt))
    assert rt.arms.retractions == []


def test_a_lift_that_stops_far_short_still_fails_the_attempt():
    rt, world, ex, _ = runtime([0.6], {"lift": ["short_clear"]}, lift_error_mm=40.0)
    run(rt)
    # the 40 mm short lift is a failed attempt: the hand lets go and goes home
    assert sent(rt, "right")[1:4] == [
        ("GraspLeaf", "lift", "failed"),
        ("Retract[right]", "release", "succeeded"),
        ("Retract[right]", "home", "succeeded"),
    ]


def test_a_leaf_at_its_limit_ends_the_loop_and_the_cutter_goes_in_with_it_held():
    # the lift stops short and the truss stays hidden; Q2 then points at the held leaf
    rt, world, ex, eye = runtime([0.6], {"lift": ["short"]}, eye_cls=HeldLeafEye)
    run(rt)
    right = sent(rt, "right")
    assert right[:2] == [("GraspLeaf", "grasp", "succeeded"), ("GraspLeaf", "lift", "failed")]
    # no second grasp and no further lift of a leaf that turns no further
    assert [a for _, a, _ in right].count("grasp") == 1
    assert [a for _, a, _ in right].count("lift") == 1
    # the cut goes ahead with the leaf still held up, then the hand lets it go
    actions = [(n, a) for n, a, _ in sent(rt)]
    cut = actions.index(("CutAndGrip", "cut_and_grip"))
    assert ("ReleaseLeaf", "release") in actions[cut:]
    assert all(a not in ("release", "home") for _, a in actions[2:cut])
    assert blackboard.read("uncover_gave_up") in (LEAF_AT_LIMIT, None)
    assert rt.arms.retractions == []
    o = outcome()
    assert o.outcome == "harvested"


def test_a_grasp_that_stops_on_its_way_in_backs_off_and_comes_in_another_way():
    rt, world, ex, eye = runtime([0.6], {"grasp": ["ik_stalled"]})
    run(rt)
    right = [p["json"] for p in rt.channel.report() if p["json"]["arm"] == "right"]
    first, back, second = right[0], right[1], right[2]
    assert (first["action"], back["action"], second["action"]) == ("grasp", "move", "grasp")
    # the hand backs off along its approach to the pre-grasp pose, not home
    a = np.asarray(first["approach"]) / np.linalg.norm(first["approach"])
    assert back["target"] == pytest.approx(
        list(np.asarray(first["target"]) - RETREAT_M * a), abs=1e-4
    )
    assert not any(n.startswith("Retract") for n, _, _ in sent(rt, "right")[:3])
    # the same grasp point (Q2 asked once: the hand stood in front of the leaf), another way in
    assert len([q for q in eye.asked if q == "leaf_grasp_point"]) == 2  # PositionBase, GraspLeaf
    assert second["target"] == first["target"]
    assert second["approach"] != first["approach"]
    o = outcome()
    assert (o.outcome, o.leaf_attempts) == ("harvested", 2)


def test_after_backed_off_grasps_the_loop_gives_up_and_the_empty_hand_goes_home_first():
    rt, world, ex, eye = runtime([0.6], {"grasp": ["ik_stalled"] * 3})
    run(rt)
    actions = [(n, a) for n, a, _ in sent(rt)]
    assert [a for n, a in actions if n == "GraspLeaf"] == [
        "grasp",
        "move",
        "grasp",
        "move",
        "grasp",
        "move",
    ]
    cut = actions.index(("CutAndGrip", "cut_and_grip"))
    # the hand waiting in front of the leaf goes home before the cutter goes in
    assert ("Hand home (cut through)", "home") in actions[:cut]
    assert blackboard.read("uncover_gave_up") == "3 failed leaf attempts"
    assert outcome().outcome == "harvested"


def test_a_back_off_that_fails_retracts_the_hand_and_the_next_attempt_asks_q2_again():
    rt, world, ex, eye = runtime([0.6], {"grasp": ["ik_stalled"], "move": ["collision"]})
    run(rt)
    right = sent(rt, "right")
    assert right[:3] == [
        ("GraspLeaf", "grasp", "failed"),
        ("GraspLeaf", "move", "failed"),
        ("Retract[right]", "home", "succeeded"),
    ]
    assert rt.arms.retractions[0][0] == "right"
    # from home the camera sees the leaf again: Q2 on a new frame
    assert [d.node for d in rt.decisions.decisions if d.question == "leaf_grasp_point"] == [
        "PositionBase",
        "GraspLeaf",
        "GraspLeaf",
    ]
    assert outcome().outcome == "harvested"


def test_the_empty_hand_home_for_a_cut_through_is_free_for_a_backhand_base_move():
    # the truss hangs towards the cutter: after the leaf loop the cutter comes in
    # backhand from another base, which waits for both arms to be free
    rt, world, ex, eye = runtime([0.6], {"grasp": ["ik_stalled"] * 3})
    x, y, z = world.trusses[0].position
    axis = (0.0, 0.8, -0.6)  # stem to truss, towards +y
    cut = eye.cut_point

    def cut_point(obs, truss):
        answer = cut(obs, truss)
        return replace(answer, axis=axis)

    eye.cut_point = cut_point
    run(rt)
    assert rt.arms.phase("right") == "free"
    actions = [(n, a) for n, a, _ in sent(rt)]
    assert ("Hand home (cut through)", "home") in actions
    # the base moved for the backhand cut (it would wait for ever on a held arm)
    every = [(p["node"], p["json"]["action"]) for p in rt.channel.report()]
    home = every.index(("Hand home (cut through)", "home"))
    assert every[home + 1 : home + 3] == [
        ("CutAndGrip", "move_base"),
        ("CutAndGrip", "cut_and_grip"),
    ]
    assert outcome().outcome == "harvested"


def test_after_a_retraction_with_the_leaf_held_the_next_attempt_does_not_lift_from_home():
    # Q2 fails once while the hand holds the lifted leaf (after a lift that left the
    # truss hidden): the node fails and the hand retracts, letting the leaf go
    rt, world, ex, eye = runtime([0.6, 0.6], {"lift": ["slip"]})
    q2 = eye.leaf_grasp_point
    calls = []

    def leaf_grasp_point(obs, truss):
        calls.append(ex.held["right"])
        if ex.held["right"] is not None and len(calls) == 3:
            raise PerceptionError("fake", "leaf_grasp_point", "scripted failure")
        return q2(obs, truss)

    eye.leaf_grasp_point = leaf_grasp_point
    run(rt)
    right = [(n, a) for n, a, _ in sent(rt, "right")]
    retract = right.index(("Retract[right]", "home"))
    # the first primitive after the retraction is a new grasp, not a lift from home
    assert right[retract + 1] == ("GraspLeaf", "grasp")


def test_q2_on_the_held_leaf_a_few_cm_from_the_hand_lifts_it_on_instead_of_letting_go():
    # the lift turns the leaf but uncovers too little; Q2 then picks a point on the held
    # leaf 8 cm from the hand, up and towards the robot (colour: 6.5-11 cm)
    rt, world, ex, eye = runtime([0.6], {"lift": ["slip"]}, eye_cls=HeldLeafEye)
    lifted = []

    def leaf_grasp_point(obs, truss):
        answer = HeldLeafEye.leaf_grasp_point(eye, obs, truss)
        if ex.held["right"] is None:
            return answer
        lifted.append(answer.point)
        point = tuple(np.asarray(answer.point) + [-0.07, 0.0, 0.04])
        return PointAnswer(latency_ms=0.3, pixel=answer.pixel, point=point)

    eye.leaf_grasp_point = leaf_grasp_point
    run(rt)
    right = [a for _, a, _ in sent(rt, "right")]
    assert lifted, "Q2 was never asked with the leaf held"
    # the held leaf is turned further, not let go and grasped again
    assert right[:3] == ["grasp", "lift", "lift"]
