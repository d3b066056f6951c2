"""CutAndGrip's blocked-cut retries on an unsure Q3 answer, with the scripted fakes."""

from __future__ import annotations

import math

import pytest
from fakes import FakeExecutor, FakePerceiver, FakeWorld

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.cut_and_grip import BLOCKED_CUT_STEP_M, CutAndGrip
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.runtime import TreeRuntime
from harvest_bt.behaviours.trees import build_tree
from harvest_bt.perception.answers import CutPointAnswer

#: The peduncle's axis Q3 reports: 0.22 rad below horizontal, stem to truss along -x.
AXIS = (-math.cos(0.22), 0.0, -math.sin(0.22))


def across(a, b, axis):
    """(distance, offset along ``axis``, height change) from point ``a`` to ``b``."""
    d = [q - p for p, q in zip(a, b, strict=True)]
    return math.dist(a, b), sum(x * y for x, y in zip(d, axis, strict=True)), d[2]


class FakeUnsurePerceiver(FakePerceiver):
    """The fake perceiver whose Q3 answers carry ``expected_error_m`` (a prior's, or a fit's)."""

    def __init__(self, world, expected_error_m: float) -> None:
        super().__init__(world)
        self.expected_error_m = expected_error_m

    def cut_point(self, obs, truss) -> CutPointAnswer:
        a = super().cut_point(obs, truss)
        return CutPointAnswer(
            latency_ms=a.latency_ms,
            pixel=a.pixel,
            point=a.point,
            axis=AXIS,
            source="rachis_prior" if self.expected_error_m > 0.008 else "peduncle_kink",
            evidence={"expected_error_m": self.expected_error_m},
        )


def run(expected_error_m: float, cuts: list[str]):
    """The copick tree on one truss behind one leaf; Q3 as sure as ``expected_error_m``."""
    world = FakeWorld([[0.6]])
    rt = TreeRuntime(
        build_tree("copick", max_leaf_attempts=4),
        FakeExecutor(world, {"cut_and_grip": cuts}),
        FakeUnsurePerceiver(world, expected_error_m),
        world.observe,
        steps_per_tick=5,
    )
    assert rt.run(max_sim_time=120)
    return rt, world


def sent_cuts(rt):
    return [p["json"] for p in rt.channel.report() if p["json"]["action"] == "cut_and_grip"]


def left_actions(rt):
    return [
        p["json"]["action"]
        for p in rt.channel.report()
        if p["json"]["arm"] == "left" and p["json"]["action"] != "move_base"
    ]


def test_blocked_cut_on_an_unsure_answer_is_tried_again_above_and_harvests():
    rt, world = run(0.02, ["cut_blocked", "ok"])
    o = blackboard.read("outcomes")["truss0"]
    assert (o.outcome, o.reason) == ("harvested", "")
    first, second = sent_cuts(rt)
    # the second cut a step above the first, across the peduncle
    dist, along, dz = across(first["target"], second["target"], AXIS)
    assert dist == pytest.approx(BLOCKED_CUT_STEP_M, abs=2e-5)
    assert along == pytest.approx(0.0, abs=2e-5)
    assert dz > 0.9 * BLOCKED_CUT_STEP_M
    acts = left_actions(rt)
    i = acts.index("cut_and_grip")
    assert acts[i : i + 2] == ["cut_and_grip", "cut_and_grip"]  # straight on, no home between
    # the report's estimate stays Q3's answer (the perception error), not the retry
    assert tuple(blackboard.read("cut_point_estimated")) == tuple(first["target"])
    assert world.trusses[0].state != "hanging"


@pytest.mark.parametrize(
    ("expected_error_m", "steps"),
    [
        (0.02, [1, -1, 2, -2]),  # a rachis prior: the tries cover 20 mm and more
        (0.05, [1, -1, 2, -2, 3, -3]),  # a stem prior: 50 mm wanted, blocked_retries=6 the bound
    ],
)
def test_blocked_retries_cover_the_expected_error_and_are_bounded(expected_error_m, steps):
    rt, world = run(expected_error_m, ["cut_blocked"] * 8)
    o = blackboard.read("outcomes")["truss0"]
    assert (o.outcome, o.reason) == ("failed", "cut_blocked")
    cuts = sent_cuts(rt)
    assert len(cuts) == 1 + len(steps)
    moved = [across(cuts[0]["target"], c["target"], AXIS) for c in cuts[1:]]
    assert [round(d, 4) for d, _, _ in moved] == [
        round(abs(k) * BLOCKED_CUT_STEP_M, 4) for k in steps
    ]
    assert all(abs(along) < 3e-5 for _, along, _ in moved)
    assert [dz > 0 for _, _, dz in moved] == [k > 0 for k in steps]  # above, then below
    assert world.trusses[0].state == "hanging"


def test_blocked_cut_on_a_sure_answer_is_tried_a_step_above_and_below_only():
    rt, world = run(0.007, ["cut_blocked"] * 8)
    o = blackboard.read("outcomes")["truss0"]
    assert (o.outcome, o.reason) == ("failed", "cut_blocked")
    cuts = sent_cuts(rt)
    assert len(cuts) == 3  # sure_blocked_retries=2
    moved = [across(cuts[0]["target"], c["target"], AXIS) for c in cuts[1:]]
    assert [round(d, 4) for d, _, _ in moved] == [round(BLOCKED_CUT_STEP_M, 4)] * 2
    assert [dz > 0 for _, _, dz in moved] == [True, False]
    assert world.trusses[0].state == "hanging"


def test_no_blocked_tries_on_a_sure_answer_when_switched_off():
    answer = CutPointAnswer(
        latency_ms=0.1,
        pixel=(1.0, 1.0),
        point=(0.5, 0.0, 1.2),
        evidence={"expected_error_m": 0.007},
    )
    primitive = {"target": [0.5, 0.0, 1.2]}
    assert len(CutAndGrip()._blocked_tries(primitive, answer, list(AXIS))) == 2
    assert CutAndGrip(sure_blocked_retries=0)._blocked_tries(primitive, answer, list(AXIS)) == []
    unknown = CutPointAnswer(latency_ms=0.1, pixel=(1.0, 1.0), point=(0.5, 0.0, 1.2))
    assert CutAndGrip()._blocked_tries(primitive, unknown, list(AXIS)) == []


def test_blocked_tries_are_across_a_tilted_peduncle():
    node = CutAndGrip(blocked_retries=2)
    axis = [math.cos(0.3), 0.0, -math.sin(0.3)]
    answer = CutPointAnswer(
        latency_ms=0.1, pixel=(1.0, 1.0), point=(0.5, 0.0, 1.2), evidence={"expected_error_m": 0.02}
    )
    tries = node._blocked_tries({"target": [0.5, 0.0, 1.2]}, answer, axis)
    for t, sign in zip(tries, (1.0, -1.0), strict=True):
        d = [a - b for a, b in zip(t["target"], [0.5, 0.0, 1.2], strict=True)]
        assert math.dist(t["target"], [0.5, 0.0, 1.2]) == pytest.approx(
            BLOCKED_CUT_STEP_M, abs=2e-5
        )
        assert sum(a * b for a, b in zip(d, axis, strict=True)) == pytest.approx(0.0, abs=2e-5)
        assert sign * d[2] > 0
    assert CutAndGrip(blocked_retries=0)._blocked_tries({"target": [0, 0, 1]}, answer, axis) == []
    # no "up" across a vertical peduncle
    assert node._blocked_tries({"target": [0, 0, 1]}, answer, [0.0, 0.0, -1.0]) == []


def test_blocked_retries_must_be_a_count():
    with pytest.raises(SetupError, match="blocked_retries"):
        CutAndGrip(blocked_retries=-1)
    with pytest.raises(SetupError, match="sure_blocked_retries"):
        CutAndGrip(sure_blocked_retries=1.5)


def test_a_larger_budget_steps_farther_for_a_stem_prior_only():
    axis = [0.6 * math.cos(0.3), 0.8 * math.cos(0.3), -math.sin(0.3)]
    p0 = [0.5, 0.0, 1.2]
    node = CutAndGrip(blocked_retries=6)

    def tries(err):
        answer = CutPointAnswer(
            latency_ms=0.1, pixel=(1.0, 1.0), point=tuple(p0), evidence={"expected_error_m": err}
        )
        return [
            across(p0, t["target"], axis) for t in node._blocked_tries({"target": p0}, answer, axis)
        ]

    k = BLOCKED_CUT_STEP_M
    near = tries(0.02)  # 2 steps a side cover 20 mm
    assert [round(d, 4) for d, _, _ in near] == [round(j * k, 4) for j in (1, 1, 2, 2)]
    stem = tries(0.05)  # 5 steps a side would cover 50 mm: the budget of 6 stops it
    assert [round(d, 4) for d, _, _ in stem] == [round(j * k, 4) for j in (1, 1, 2, 2, 3, 3)]
    assert [dz > 0 for _, _, dz in stem] == [True, False] * 3
    assert all(abs(along) < 3e-5 for _, along, _ in stem)


def test_blocked_tries_home_between_only_when_asked():
    """The next blocked try goes straight on (its reach backs out to the pre-cut pose);
    with ``home_between_blocked`` the cutter homes first."""

    class Result:
        reason = "cut_blocked"

    answer = CutPointAnswer(
        latency_ms=0.1, pixel=(1.0, 1.0), point=(0.5, 0.0, 1.2), evidence={"expected_error_m": 0.05}
    )
    primitive = {"arm": "left", "action": "cut_and_grip", "target": [0.5, 0.0, 1.2]}
    for home, actions in ((False, ["cut_and_grip"]), (True, ["home", "cut_and_grip"])):
        node = CutAndGrip(home_between_blocked=home)
        node._blocked = node._blocked_tries(primitive, answer, list(AXIS))
        assert len(node._blocked) == 6
        nxt = node.retry(primitive, Result())
        assert [p["action"] for p in nxt] == actions
        assert nxt[-1]["target"] != primitive["target"]
        assert len(node._blocked) == 5
