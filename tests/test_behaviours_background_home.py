"""HomeInBackground: an arm sent home while its branch goes on (the delivery's hand)."""

from __future__ import annotations

from typing import Any

import py_trees
from fakes import fake_runtime

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.home import HomeIfAway, HomeInBackground
from harvest_bt.behaviours.node import HarvestNode
from harvest_bt.behaviours.primitive_action import PrimitiveAction


class Away(PrimitiveAction):
    """The right hand out of its home pose (a ``move``)."""

    def plan(self) -> list[dict[str, Any]]:
        return [{"arm": "right", "action": "move", "target": [0.45, 0.1, 1.2]}]


class Mark(HarvestNode):
    """Notes the simulated time it ran at, and succeeds."""

    def __init__(self, name: str, marks: dict[str, float]) -> None:
        super().__init__(name)
        self.marks = marks

    def update(self) -> py_trees.common.Status:
        self.marks.setdefault(self.name, self.service("clock").now())
        return py_trees.common.Status.SUCCESS


def _tree(marks: dict[str, float]) -> py_trees.behaviour.Behaviour:
    seq = py_trees.composites.Sequence(name="seq", memory=True)
    seq.add_children(
        [
            Away(name="Away", arm="right", owner="leaf"),
            HomeInBackground(name="Hand home", arm="right"),
            Mark("sent", marks),
            HomeIfAway(name="Clear view[right]", arm="right"),
            Mark("home", marks),
            py_trees.behaviours.SetBlackboardVariable(
                name="done", variable_name="/harvest/row_done", variable_value=True, overwrite=True
            ),
        ]
    )
    return seq


def _home_span(rt: Any) -> tuple[float, float]:
    (rec,) = [r for r in rt.channel.sent if r.json["action"] == "home"]
    return rec.sim_time, rec.sim_time + float(rec.result.sim_duration_s)


def test_the_branch_goes_on_while_the_arm_goes_home_and_the_next_user_waits():
    marks: dict[str, float] = {}
    rt, world, ex, per = fake_runtime([[]], root=_tree(marks))
    ex.steps["home"] = 100  # 1 s
    assert rt.run(max_sim_time=30)
    start, end = _home_span(rt)
    # one home, sent under the node's name, and not counted as a retraction
    homes = [r for r in rt.channel.sent if r.json["action"] == "home"]
    assert [r.node for r in homes] == ["Hand home"]
    assert rt.arms.retractions == []
    # the branch went on at once, a second before the arm was home ...
    assert marks["sent"] <= start + 0.06
    assert marks["sent"] < end - 0.9
    # ... and the next node that wants the arm waited for it (and sent no second home)
    assert marks["home"] >= end - 1e-9
    assert rt.arms.is_free("right")


def test_an_arm_already_home_is_not_sent_again():
    marks: dict[str, float] = {}
    seq = py_trees.composites.Sequence(name="seq", memory=True)
    seq.add_children(
        [
            HomeInBackground(name="Hand home", arm="right"),
            Mark("sent", marks),
            py_trees.behaviours.SetBlackboardVariable(
                name="done", variable_name="/harvest/row_done", variable_value=True, overwrite=True
            ),
        ]
    )
    rt, world, ex, per = fake_runtime([[]], root=seq)
    assert rt.run(max_sim_time=5)
    assert ex.submitted == []
    assert marks["sent"] == 0.0


def test_a_guard_stop_during_the_way_home_sends_the_arm_home_again():
    marks: dict[str, float] = {}
    rt, world, ex, per = fake_runtime([[]], root=_tree(marks))
    ex.steps["home"] = 100
    for _ in range(200):
        rt.tick()
        if marks.get("sent") is not None:
            break
    rt.tick()
    assert rt.arms.phase("right") == "retracting"
    # the safety guard's stop: everything cancelled, both arms retract
    rt.channel.cancel_all()
    rt.arms.retract_all("arm-arm contact")
    assert rt.run(max_sim_time=30)
    homes = [r for r in rt.channel.sent if r.json["action"] == "home" and r.arm == "right"]
    assert [r.node for r in homes] == ["Hand home", "Retract[right]"]
    assert str(homes[0].result.status) == "cancelled"
    assert str(homes[1].result.status) == "succeeded"
    assert ("right", "arm-arm contact") in rt.arms.retractions
    assert rt.arms.is_free("right")
    assert blackboard.read("row_done")


def test_the_copick_delivery_sends_the_hand_home_in_the_background():
    rt, world, ex, per = fake_runtime([[0.6]])
    assert rt.run(max_sim_time=60)
    assert blackboard.read("outcomes")["truss0"].outcome == "harvested"
    (home,) = [r for r in rt.channel.sent if r.node == "Hand home"]
    (release,) = [r for r in rt.channel.sent if r.node == "ReleaseLeaf"]
    # sent on the tick the release ended, not counted as a retraction
    assert home.sim_time <= release.sim_time + float(release.result.sim_duration_s) + 0.06
    assert rt.arms.retractions == []
