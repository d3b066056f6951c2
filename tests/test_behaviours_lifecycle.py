"""Preemption, retraction, sim-time timeouts, the channel's refusals, the safety guard."""

from __future__ import annotations

import time
from pathlib import Path

import py_trees
import pytest
from fakes import FakeExecutor, FakePerceiver, FakeWorld, fake_runtime

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.channel import PrimitiveChannel, contract_validator
from harvest_bt.behaviours.clock import SimClock, SimTimeout
from harvest_bt.behaviours.errors import PrimitiveRefusedError, SetupError
from harvest_bt.behaviours.grasp_leaf import GraspLeaf
from harvest_bt.behaviours.home import Home
from harvest_bt.behaviours.primitive_action import PrimitiveAction
from harvest_bt.behaviours.trees import build_tree

GOLDEN = Path(__file__).parent / "golden" / "copick_tree.txt"


class Flag(py_trees.behaviour.Behaviour):
    """SUCCESS once ``raised`` is set (a higher-priority branch taking over)."""

    def __init__(self) -> None:
        super().__init__("Flag")
        self.raised = False

    def update(self):
        return py_trees.common.Status.SUCCESS if self.raised else py_trees.common.Status.FAILURE


def test_preemption_cancels_primitive_and_retracts_over_several_ticks():
    flag = Flag()
    root = py_trees.composites.Selector("root", memory=False)
    grasp = GraspLeaf()
    root.add_children([flag, grasp])
    rt, world, ex, per = fake_runtime([[0.6]], root=root, steps_per_tick=1)
    blackboard.reset(target=per.find_trusses(None).trusses[0], occluded=True)
    for _ in range(10):
        rt.tick()
    assert grasp.status == py_trees.common.Status.RUNNING
    assert rt.arms.owner("right") == "leaf"
    grasp_handle = rt.channel.sent[0].handle
    flag.raised = True
    rt.tick()  # preempts GraspLeaf
    assert grasp.status == py_trees.common.Status.INVALID
    assert ex.cancelled == [grasp_handle]
    assert rt.arms.phase("right") == "stopping"
    busy_ticks = 0
    while not rt.arms.is_free("right"):
        rt.tick()
        busy_ticks += 1
        assert busy_ticks < 200
    assert busy_ticks > 5  # decelerate, then go home: not a jump
    assert rt.channel.sent[0].result.status == "cancelled"
    assert [r.json["action"] for r in rt.channel.sent] == ["grasp", "home"]
    assert rt.channel.sent[1].json["id"] == "retract-right"
    assert rt.arms.retractions == [("right", "GraspLeaf preempted")]


def test_arm_held_by_another_branch_makes_node_wait():
    rt, world, ex, per = fake_runtime([[]], root=Home(arm="left"), steps_per_tick=1)
    assert rt.arms.acquire("left", "someone else")
    for _ in range(5):
        rt.tick()
    assert rt.tree.root.status == py_trees.common.Status.RUNNING
    assert "waiting for the left arm (someone else)" in rt.tree.root.feedback_message
    assert ex.submitted == []
    rt.arms.release("left", "someone else")
    for _ in range(40):
        if rt.tick() == py_trees.common.Status.SUCCESS:
            break
    assert rt.tree.root.status == py_trees.common.Status.SUCCESS
    assert ex.submitted == [{"arm": "left", "action": "home", "speed": 1.0}]


def test_sim_time_timeout_counts_simulated_not_wall_seconds(monkeypatch):
    home = Home(arm="right")  # takes 30 control steps = 0.30 s sim
    root = SimTimeout("Timeout", home, duration=0.1)
    rt, world, ex, per = fake_runtime([[]], root=root, steps_per_tick=1)
    # wall time racing ahead must not matter
    monkeypatch.setattr(time, "monotonic", lambda: 1e9)
    ticks = 0
    while root.status != py_trees.common.Status.FAILURE:
        rt.tick()
        ticks += 1
        assert ticks < 100
    assert 10 <= ticks <= 12  # 0.1 s at 10 ms per tick
    assert root.feedback_message == "timed out after 0.1 s (sim)"
    assert ex.cancelled == [rt.channel.sent[0].handle]


@pytest.mark.parametrize("pause", [True, False])
def test_sim_timeout_does_not_count_the_arms_retraction(pause):
    """A leaf attempt's window starts when its hand is free: retraction time is paused."""
    home = Home(arm="right")  # 30 control steps = 0.30 s sim once the arm is free
    root = SimTimeout(
        "Timeout", home, duration=0.45, pause_while_retracting="right" if pause else None
    )
    rt, world, ex, per = fake_runtime([[]], root=root, steps_per_tick=1)
    rt.arms.acquire("right", "earlier branch")
    rt.arms.retract("right", "earlier branch", "earlier branch failed")  # 0.30 s home
    for _ in range(200):
        if rt.tick() != py_trees.common.Status.RUNNING:
            break
    assert rt.arms.retractions[0] == ("right", "earlier branch failed")
    # 0.3 s retracting + 0.3 s of Home exceeds 0.45 s; paused, only Home's 0.3 s counts.
    expected = py_trees.common.Status.SUCCESS if pause else py_trees.common.Status.FAILURE
    assert root.status == expected, root.feedback_message


def test_sim_timeout_passes_through_a_quick_child():
    root = SimTimeout("Timeout", Home(arm="right"), duration=5.0)
    rt, *_ = fake_runtime([[]], root=root, steps_per_tick=1)
    for _ in range(40):
        if rt.tick() != py_trees.common.Status.RUNNING:
            break
    assert root.status == py_trees.common.Status.SUCCESS


def test_sim_timeout_rejects_bad_duration():
    with pytest.raises(SetupError, match="duration must be a finite number > 0"):
        SimTimeout("t", Home(), duration=-1)


class BadGrasp(PrimitiveAction):
    def plan(self):
        bad = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.3}
        return [bad]


def test_channel_refuses_invalid_primitive_and_node_fails_with_message():
    node = BadGrasp("BadGrasp")
    rt, world, ex, per = fake_runtime([[]], root=node)
    rt.tick()
    assert node.status == py_trees.common.Status.FAILURE
    assert "grip_width: 0.3 is greater than the maximum of 0.08" in node.feedback_message
    assert ex.submitted == []
    assert rt.channel.sent == []
    assert rt.channel.refused[0].problems == ["grip_width: 0.3 is greater than the maximum of 0.08"]


def test_channel_refuses_out_of_workspace_shifted_by_rail():
    world = FakeWorld([[]])
    ex = FakeExecutor(world)
    rail = {"y": 0.0}
    ch = PrimitiveChannel(ex, validator=contract_validator(), rail_source=lambda: rail["y"])
    p = {"arm": "left", "action": "cut_and_grip", "target": [0.55, 0.9, 1.1]}
    with pytest.raises(PrimitiveRefusedError, match="outside the left arm's workspace"):
        ch.send(p, node="Test")
    rail["y"] = 0.5
    ch.send(p, node="Test")  # within reach once the base moved along the row
    assert ex.submitted == [p]


def test_channel_refuses_unknown_action_listing_valid_ones():
    ch = PrimitiveChannel(FakeExecutor(FakeWorld([[]])), validator=contract_validator())
    with pytest.raises(PrimitiveRefusedError) as err:
        ch.send({"arm": "right", "action": "wave"}, node="Test")
    assert "grasp" in str(err.value) and "cut_and_grip" in str(err.value)


def test_channel_refuses_what_the_executor_refuses():
    world = FakeWorld([[]])
    ex = FakeExecutor(world)
    ch = PrimitiveChannel(ex, validator=contract_validator())
    ch.send({"arm": "right", "action": "home"}, node="A")
    with pytest.raises(PrimitiveRefusedError, match="executor refused: right arm busy"):
        ch.send({"arm": "right", "action": "home"}, node="B")
    assert len(ch.sent) == 1


def test_safety_guard_arm_arm_contact_cancels_retracts_and_fails_truss():
    rt, world, ex, per = fake_runtime([[], []], script={"cut_and_grip": ["arm_arm"]})
    assert rt.run(max_sim_time=120)
    outs = blackboard.read("outcomes")
    first_cut = next(r for r in rt.channel.sent if r.json["action"] == "cut_and_grip")
    other = ({"truss0", "truss1"} - {first_cut.truss}).pop()
    assert (outs[first_cut.truss].outcome, outs[first_cut.truss].reason) == (
        "failed",
        "arm-arm contact",
    )
    assert outs[other].outcome == "harvested"
    guard = rt.tree.root.children[0]
    assert guard.faults and guard.faults[0]["reason"].startswith("arm-arm contact")
    assert first_cut.json["action"] == "cut_and_grip"
    assert first_cut.result.status == "cancelled"
    assert ("left", guard.faults[0]["reason"]) in rt.arms.retractions
    left = [r.json.get("id") for r in rt.channel.sent if r.arm == "left"]
    assert "retract-left" in left


def test_safety_guard_joint_limit_and_executor_error():
    hits = {"on": False}
    rt, world, ex, per = fake_runtime(
        [[0.6]], joint_limits=lambda: ["right/elbow"] if hits["on"] else []
    )
    for _ in range(8):
        rt.tick()
    hits["on"] = True
    rt.tick()
    hits["on"] = False
    assert rt.run(max_sim_time=120)
    outs = blackboard.read("outcomes")
    assert (outs["truss0"].outcome, outs["truss0"].reason) == ("failed", "joint limit")
    rt2, *_ = fake_runtime([[]])
    rt2.channel.report_error("step: simulation unstable")
    rt2.tick()
    guard = rt2.tree.root.children[0]
    assert guard.faults[0]["reason"] == "executor error: step: simulation unstable"


def test_setup_without_services_names_the_node_and_key():
    node = Home()
    with pytest.raises(SetupError, match=r"Home\[right\]: setup\(\) needs \['channel', 'arms'\]"):
        node.setup(clock=SimClock(lambda: 0.0))


def test_unknown_tree_lists_valid_names():
    with pytest.raises(SetupError, match="valid trees: \\['copick', 'no_reevaluate'"):
        build_tree("nope")


def test_golden_tree_drawing():
    drawn = py_trees.display.ascii_tree(build_tree("copick"))
    assert drawn == GOLDEN.read_text(encoding="utf-8"), (
        "the copick tree changed shape; regenerate tests/golden/copick_tree.txt with "
        "`harvest-bt tree --format ascii > tests/golden/copick_tree.txt` if intended"
    )


def test_perceiver_is_never_asked_without_a_frame():
    world = FakeWorld([[0.6]])
    per = FakePerceiver(world)
    assert per.asked == []


# --- the runtime's lean tick and status log ------------------------------------------------
def _toy_tree() -> py_trees.behaviour.Behaviour:
    """Composites and leaves whose statuses change every few ticks."""
    root = py_trees.composites.Selector("root", memory=False)
    for i in range(3):
        seq = py_trees.composites.Sequence(f"seq{i}", memory=i == 1)
        seq.add_children(
            [
                py_trees.behaviours.SuccessEveryN(f"every{i}", n=3 + i),
                py_trees.behaviours.Periodic(f"periodic{i}", n=2 + i),
                py_trees.behaviours.Running(f"running{i}"),
            ]
        )
        root.add_child(seq)
    return root


def test_walk_lists_the_nodes_in_iterate_order():
    from harvest_bt.behaviours.runtime import walk

    for root in (build_tree("copick"), _toy_tree(), py_trees.behaviours.Success("leaf")):
        assert [n.id for n in walk(root)] == [n.id for n in root.iterate()]


def test_lean_tree_ticks_as_py_trees_does():
    """Same statuses every tick, same count and handler calls; with a visitor, py_trees'."""
    from harvest_bt.behaviours.runtime import LeanBehaviourTree

    plain = py_trees.trees.BehaviourTree(_toy_tree())
    lean = LeanBehaviourTree(_toy_tree())
    calls: dict[str, list[int]] = {"plain": [], "lean": []}
    plain.add_post_tick_handler(lambda t: calls["plain"].append(t.count))
    lean.add_post_tick_handler(lambda t: calls["lean"].append(t.count))
    for _ in range(40):
        plain.tick()
        lean.tick()
        assert [n.status for n in lean.root.iterate()] == [n.status for n in plain.root.iterate()]
    assert lean.count == plain.count == 40
    assert calls["lean"] == calls["plain"]
    visitor = py_trees.visitors.SnapshotVisitor()
    lean.visitors.append(visitor)
    lean.tick()
    assert len(visitor.visited) >= 2  # visitors are run as py_trees runs them


def test_status_log_lists_every_change_as_a_full_comparison_does():
    """The runtime skips unchanged ticks; its log equals comparing every node every tick."""
    rt, world, ex, per = fake_runtime([[0.6], []], script={"lift": ["leaf_overstretched"]})
    reference: list[tuple[int, dict[str, str]]] = []
    last: dict[str, str] = {}

    def full(tree: py_trees.trees.BehaviourTree) -> None:
        nonlocal last
        statuses = {node.name: node.status.value for node in tree.root.iterate()}
        changed = {k: v for k, v in statuses.items() if last.get(k) != v}
        if changed:
            reference.append((rt.clock.tick, changed))
        last = statuses

    rt.tree.add_post_tick_handler(full)
    assert rt.run(max_sim_time=200)
    assert len(rt.status_log) > 10
    assert rt.status_log == reference
    assert rt.statuses() == last


def test_joint_limit_monitor_names_joints_beyond_their_range():
    import math

    mujoco = pytest.importorskip("mujoco")
    from harvest_bt.behaviours.safety import joint_limit_monitor

    model = mujoco.MjModel.from_xml_string(
        """<mujoco><compiler angle="radian"/><worldbody>
        <body name="l"><joint name="left/elbow" type="hinge" range="-1 1"/>
          <geom size="0.1"/>
          <body name="r"><joint name="right/wrist_1" type="hinge" range="-2 2"/>
            <geom size="0.1"/>
            <body name="c"><joint name="left/claw" type="hinge" range="0 0.1"/>
              <geom size="0.1"/></body></body></body>
        </worldbody></mujoco>"""
    )
    data = mujoco.MjData(model)
    check = joint_limit_monitor(model, data, margin=0.01)
    assert check() == []
    data.qpos[:] = [1.005, -2.005, 0.5]  # within the margin; the claw is not an arm joint
    assert check() == []
    data.qpos[:] = [1.02, -2.02, 0.0]
    assert check() == ["left/elbow", "right/wrist_1"]
    data.qpos[:] = [math.nan, 0.0, 0.0]
    assert check() == ["left/elbow"]


@pytest.mark.parametrize(
    ("outcomes", "status", "homes"),
    [
        (["collision"], py_trees.common.Status.SUCCESS, ["home", "home"]),
        (["ik_stalled", "ik_stalled"], py_trees.common.Status.FAILURE, ["home"] * 3),
        (["timeout"], py_trees.common.Status.FAILURE, ["home"] * 2),
    ],
)
def test_home_that_stopped_short_is_tried_once_more(outcomes, status, homes):
    """Fake executor (a node's logic): a ``home`` ending ``collision`` or ``ik_stalled``
    is sent once more; a second such end, or another reason, fails the node (and the
    arm is retracted: one more ``home``, ``retract-right``)."""
    rt, world, ex, per = fake_runtime(
        [[]], script={"home": outcomes}, root=Home(arm="right"), steps_per_tick=1
    )
    for _ in range(200):
        if rt.tick() != py_trees.common.Status.RUNNING:
            break
    assert rt.tree.root.status == status
    assert [p["action"] for p in ex.submitted] == homes
    if status == py_trees.common.Status.FAILURE:
        assert ex.submitted[-1]["id"] == "retract-right"
