"""Tick-by-tick tests of the CoPickVLM tree with the scripted fakes."""

from __future__ import annotations

import py_trees
import pytest
from fakes import fake_runtime

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.idioms import copick_loop, harvest_row
from harvest_bt.behaviours.trees import build_tree


def paper_protocol(max_leaf_attempts=4):
    """The copick tree with the VR paper's rule: a truss the leaf loop gives up on is skipped."""
    return harvest_row(copick_loop(max_leaf_attempts, cut_when_stuck=False), name="copick")


def actions(rt, arm=None, base=False):
    """(arm, action) of the primitives in the report; move_base only with ``base``."""
    return [
        (p["json"]["arm"], p["json"]["action"])
        for p in rt.channel.report()
        if (arm is None or p["json"]["arm"] == arm) and (base or p["json"]["action"] != "move_base")
    ]


def outcome(truss="truss0"):
    return blackboard.read("outcomes")[truss]


def test_no_occlusion_cuts_without_touching_leaves():
    rt, world, ex, per = fake_runtime([[]])
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert (o.outcome, o.reason, o.leaf_attempts) == ("harvested", "", 0)
    assert actions(rt, base=True) == [
        ("left", "move_base"),  # the cut point (y -0.15) to the cutter's side
        ("left", "cut_and_grip"),
        ("left", "move"),  # the truss carried back out of the plants before the base moves
        ("left", "move_base"),  # the bin within the left arm's reach
        ("left", "place"),
        ("left", "home"),  # out of the camera's view; the right arm never left home
        ("left", "move_base"),  # back to the working position
    ]
    assert "leaf_grasp_point" not in per.asked
    assert world.trusses[0].state == "binned"
    # the base moves to put the cut point (y -0.15) on the cutter's side, then where the
    # bin is in reach, and after the truss back to the working position
    moves = [m["node"] for m in rt.channel.base_moves]
    assert moves == ["PositionBase[truss]", "PositionBase[place]", "Back to work"]
    # each base move is a move_base primitive in the report, like the arms' primitives
    report = rt.channel.report()
    base = [p for p in report if p["json"]["action"] == "move_base"]
    assert [p["node"] for p in base] == moves
    assert [p["json"]["rail"] for p in base] == [m["position"] for m in rt.channel.base_moves]
    assert all(p["json"]["arm"] == "left" and p["status"] == "succeeded" for p in base)
    assert [p["json"] for p in report] == ex.submitted
    # two base moves of 60 steps, cut 40, carry back 20 and place 50 steps, of 10 ms each
    assert o.cycle_time_s == pytest.approx(0.6 + 0.6 + 0.4 + 0.2 + 0.5, abs=0.1)
    carry = rt.channel.report()[2]["json"]
    cut = rt.channel.report()[1]["json"]["target"]
    assert carry["target"] == pytest.approx([cut[0] - 0.15, cut[1], cut[2] + 0.03])


def test_one_leaf_grasp_lift_then_cut_place_release():
    rt, world, ex, per = fake_runtime([[0.6]])
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert (o.outcome, o.leaf_attempts) == ("harvested", 1)
    assert o.occlusion_ratio == pytest.approx(0.6)
    assert actions(rt)[:7] == [
        ("right", "grasp"),
        ("right", "lift"),
        ("left", "cut_and_grip"),
        ("right", "release"),  # the truss is held: the leaf can go before the bin
        ("left", "move"),  # carried out of the plants while the hand lets go ...
        ("right", "home"),  # ... and goes home (both arms at once)
        ("left", "place"),  # the base moved for the bin once both arms were still
    ]
    # the decisions follow Algorithm 1 (Q1, Q2, Q1 again, Q3), after the base moved
    # for the truss (estimates from Q3 and Q2, then a new look from there)
    qs = [(d.node, d.question) for d in rt.decisions.decisions if d.node != "SelectTarget"]
    assert qs == [
        ("OcclusionCheck", "occlusion"),
        ("PositionBase", "cut_point"),
        ("PositionBase", "leaf_grasp_point"),
        ("PositionBase", "find_trusses"),
        ("OcclusionCheck", "occlusion"),
        ("GraspLeaf", "leaf_grasp_point"),
        ("ReEvaluate", "occlusion"),
        ("CutAndGrip", "cut_point"),
    ]
    re_eval = [d for d in rt.decisions.decisions if d.node == "ReEvaluate"][0]
    assert re_eval.answer["progress"] is True
    assert re_eval.answer["ratio_before"] == pytest.approx(0.6)
    assert re_eval.answer["image_change"] > 0.1


def _span(rt, node, action):
    """(start, end) simulated time [s] of the one primitive ``node`` sent as ``action``."""
    (rec,) = [r for r in rt.channel.sent if r.node == node and r.json["action"] == action]
    return rec.sim_time, rec.sim_time + float(rec.result.sim_duration_s)


def test_hand_lets_go_and_goes_home_while_the_cutter_carries_the_truss():
    rt, world, ex, per = fake_runtime([[0.6]])
    assert rt.run(max_sim_time=60)
    assert outcome().outcome == "harvested"
    cut = _span(rt, "CutAndGrip", "cut_and_grip")
    release = _span(rt, "ReleaseLeaf", "release")
    home = _span(rt, "Hand home", "home")
    carry = _span(rt, "PositionBase[place]", "move")
    base = _span(rt, "PositionBase[place]", "move_base")
    place = _span(rt, "Place", "place")
    # the hand lets go once the truss is held, and the cutter starts out at once
    assert release[0] >= cut[1] - 1e-9
    assert carry[0] == pytest.approx(release[0], abs=0.06)
    # the hand's way home overlaps the carry: both arms move at once
    assert home[0] < carry[1] and carry[0] < home[1]
    # the base (which needs both arms idle) waits for the hand to be home, then the place
    assert base[0] >= max(home[1], carry[1]) - 1e-9
    assert place[0] >= base[1] - 1e-9
    # nothing was refused for a busy arm
    assert rt.channel.refused == []
    # the truss lands a whole carry earlier than after release, home, carry, base, place
    sequential = sum(b - a for a, b in (release, home, carry, base, place))
    assert place[1] <= cut[1] + sequential - (carry[1] - carry[0]) + 0.06


def test_base_for_the_bin_waits_for_a_hand_still_on_its_way_home():
    # a slow hand: its home ends long after the carry, and the base still moves after it
    rt, world, ex, per = fake_runtime([[0.6]])
    ex.steps["home"] = 120
    assert rt.run(max_sim_time=60)
    assert outcome().outcome == "harvested"
    home = _span(rt, "Hand home", "home")
    carry = _span(rt, "PositionBase[place]", "move")
    base = _span(rt, "PositionBase[place]", "move_base")
    assert carry[1] < home[1] <= base[0] + 1e-9
    assert rt.channel.refused == []


def test_right_arm_keeps_leaf_up_while_left_arm_cuts():
    rt, world, ex, per = fake_runtime([[0.6]])
    seen = []
    while not rt.done and rt.clock.tick < 500:
        rt.tick()
        live = {r.arm: r.json["action"] for r in rt.channel.running()}
        if live.get("left") == "cut_and_grip":
            seen.append((rt.arms.owner("right"), blackboard.read("holding_leaf")))
    assert seen, "cut_and_grip never ran"
    assert set(seen) == {("leaf", True)}


def test_two_leaves_two_attempts():
    rt, world, ex, per = fake_runtime([[0.5, 0.45]])
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert (o.outcome, o.leaf_attempts) == ("harvested", 2)
    right = [a for _, a in actions(rt, "right")]
    # second attempt lets go of the first leaf, grasps the second
    assert right[:5] == ["grasp", "lift", "release", "grasp", "lift"]
    assert world.trusses[0].lifted == {0, 1}


def test_lifting_fails_three_times_skips_truss_and_moves_on():
    rt, world, ex, per = fake_runtime(
        [[0.6], []], script={"lift": ["leaf_overstretched"] * 3}, root=paper_protocol()
    )
    assert rt.run(max_sim_time=120)
    skipped = outcome("truss0")
    assert skipped.outcome == "skipped"
    assert skipped.reason == "3 failed leaf attempts"
    assert skipped.leaf_attempts == 3
    assert outcome("truss1").outcome == "harvested"
    cuts = [
        p["json"]["target"] for p in rt.channel.report() if p["json"]["action"] == "cut_and_grip"
    ]
    assert len(cuts) == 1  # only truss1 was cut
    # after each failed lift the hand retracted (home) before the next attempt
    right = [a for _, a in actions(rt, "right")]
    assert right[:9] == ["grasp", "lift", "home"] * 3
    assert [r for r in rt.arms.retractions if r[0] == "right"][:3] == [
        ("right", "GraspLeaf failed")
    ] * 3


def test_lift_that_does_not_move_the_leaf_is_not_progress():
    rt, world, ex, per = fake_runtime([[0.6]], script={"lift": ["slip"] * 3}, root=paper_protocol())
    assert rt.run(max_sim_time=120)
    o = outcome()
    assert (o.outcome, o.reason) == ("skipped", "3 failed leaf attempts")
    re_evals = [d for d in rt.decisions.decisions if d.node == "ReEvaluate"]
    assert len(re_evals) == 3
    assert all(d.answer["progress"] is False for d in re_evals)
    assert all(d.answer["image_change"] < 0.02 for d in re_evals)


def test_attempts_are_bounded_by_max_leaf_attempts():
    # each lift uncovers only 4 % (no progress by ratio, but the scene changes)
    rt, world, ex, per = fake_runtime([[0.04] * 20], root=paper_protocol(max_leaf_attempts=2))
    assert rt.run(max_sim_time=120)
    o = outcome()
    assert o.outcome == "skipped"
    assert o.leaf_attempts == 2
    assert o.reason == "still occluded"


def test_when_the_leaf_loop_gives_up_the_cutter_tries_anyway():
    # three failed lifts: the default tree cuts through; the gate blocks it here
    rt, world, ex, per = fake_runtime(
        [[0.6]], script={"lift": ["leaf_overstretched"] * 3, "cut_and_grip": ["cut_blocked"]}
    )
    assert rt.run(max_sim_time=120)
    o = outcome("truss0")
    assert (o.outcome, o.reason, o.leaf_attempts) == ("failed", "cut_blocked", 3)
    assert blackboard.read("uncover_gave_up") == "3 failed leaf attempts"
    right = [a for _, a in actions(rt, "right")]
    assert right[:9] == ["grasp", "lift", "home"] * 3
    acts = actions(rt)
    # one cut, after the third retraction; cut_blocked is not retried
    assert acts.count(("left", "cut_and_grip")) == 1
    assert acts.index(("left", "cut_and_grip")) > 8
    assert world.trusses[0].state == "hanging"


def test_a_cut_through_the_leaves_can_harvest():
    # a leaf that cannot be lifted but does not block the blades
    rt, world, ex, per = fake_runtime([[0.6]], script={"grasp": ["missed"] * 3})
    assert rt.run(max_sim_time=120)
    o = outcome()
    assert (o.outcome, o.leaf_attempts) == ("harvested", 3)
    assert world.trusses[0].state == "binned"
    assert blackboard.read("uncover_gave_up") == "3 failed leaf attempts"


def test_cut_short_with_the_leaf_held_lets_go_and_cuts_again():
    # the first cut ends short with the hand holding the leaf up: the hand lets go at
    # once (no other approaches tried with it in the way), then the cutter tries again
    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["collision"]})
    assert rt.run(max_sim_time=120)
    o = outcome()
    assert o.outcome == "harvested"
    acts = actions(rt)
    tail = acts[acts.index(("right", "lift")) :]
    assert tail.count(("left", "cut_and_grip")) == 2  # 1 try, then with the hand away
    first_cut = tail.index(("left", "cut_and_grip"))
    assert ("left", "home") in tail[first_cut : first_cut + 3]  # the cutter retracts
    i = tail.index(("right", "release"))
    assert i < tail.index(("left", "cut_and_grip"), first_cut + 1)
    assert ("right", "home") in tail[i : i + 3]  # the hand out of the way before the 2nd
    assert tail[i:].index(("left", "cut_and_grip")) > tail[i:].index(("right", "home"))
    # the cut with the hand away reused the cut point seen with the leaf up
    cuts = [
        p["json"]["target"] for p in rt.channel.report() if p["json"]["action"] == "cut_and_grip"
    ]
    assert cuts[-1] == cuts[0]
    qs = [d.node for d in rt.decisions.decisions if d.question == "cut_point"]
    assert "CutAndGrip (hand away)" not in qs
    # the first cut goes the executor's default way, the one with the hand away planned
    transits = [
        p["json"].get("transit")
        for p in rt.channel.report()
        if p["json"]["action"] == "cut_and_grip"
    ]
    assert transits == [None, "planned"]


def test_with_the_leaf_held_the_cut_tries_no_other_approach_before_letting_go():
    # the cut with the leaf held and the first with the hand away end short: one try
    # with the leaf held (not four), then the hand-away cut and its one further approach
    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["ik_stalled"] * 2})
    assert rt.run(max_sim_time=120)
    sent = [(r.node, r.json["action"]) for r in rt.channel.sent if r.arm == "left"]
    held_cuts = [n for n, a in sent if n == "CutAndGrip" and a == "cut_and_grip"]
    assert held_cuts == ["CutAndGrip"]
    away = [n for n, a in sent if n == "CutAndGrip (hand away)" and a == "cut_and_grip"]
    assert len(away) == 2  # with the hand away: the cut and its one further approach
    assert outcome().outcome == "harvested"


def test_a_short_cut_is_retried_farther_from_the_stem_then_from_other_sides():
    rt, world, ex, per = fake_runtime([[]], script={"cut_and_grip": ["collision"] * 3})
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    cuts = [p["json"] for p in rt.channel.report() if p["json"]["action"] == "cut_and_grip"]
    assert len(cuts) == 4
    first, shifted = cuts[0], cuts[1]
    # the same approach, the target 12 mm along the peduncle towards the fruit
    assert shifted["approach"] == first["approach"]
    step = [b - a for a, b in zip(first["target"], shifted["target"], strict=True)]
    assert sum(c * c for c in step) ** 0.5 == pytest.approx(0.012, abs=1e-4)
    truss = world.trusses[0].position
    to_fruit = [t - a for a, t in zip(first["target"], truss, strict=True)]
    assert sum(s * f for s, f in zip(step, to_fruit, strict=True)) > 0.0
    # then the executor's own approach and one from above, at the first target
    assert [c["approach"] for c in cuts[2:]] == [[1.0, 0.0, 0.0], [0.3, 0.0, -0.954]]
    assert all(c["target"] == first["target"] for c in cuts[2:])


def test_cut_blocked_fails_truss_retracts_cutter_and_frees_leaf():
    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["cut_blocked"]})
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert (o.outcome, o.reason) == ("failed", "cut_blocked")
    acts = actions(rt)
    i = acts.index(("left", "cut_and_grip"))
    assert ("left", "place") not in acts
    assert ("left", "home") in acts[i:]  # the cutter retracted
    assert ("right", "release") in acts[i:]  # the hand let the leaf go (clean up)
    assert world.trusses[0].state == "hanging"
    assert not blackboard.read("holding_leaf")


def test_failed_base_move_for_the_bin_fails_the_truss_and_frees_the_cutter():
    # the base move for the truss arrives, the ones for the bin collide (before and after
    # the cutter went home with the truss)
    rt, world, ex, per = fake_runtime([[]], script={"move_base": ["ok", "collision", "collision"]})
    assert rt.run(max_sim_time=60)
    o = outcome()
    # a FAILURE of PositionBase[place] with the executor's reason, not a refused place
    assert (o.outcome, o.reason) == ("failed", "base collision")
    assert not rt.channel.refused
    report = rt.channel.report()
    failed = [p for p in report if p["status"] == "failed"]
    assert [(p["node"], p["json"]["action"], p["reason"]) for p in failed] == [
        ("PositionBase[place]", "move_base", "collision")
    ] * 2
    i, j = report.index(failed[0]), report.index(failed[1])
    assert report[i - 1]["json"]["action"] == "move"  # the truss carried out of the plants
    # between the two tries the cutter went home with the truss (no retraction)
    assert [(p["node"], p["json"]["action"]) for p in report[i + 1 : j]] == [
        ("PositionBase[place]", "home")
    ]
    after = [(p["json"]["action"], p["json"].get("id")) for p in report[j + 1 :]]
    # the cutter let the truss go and went home (a retraction); no place was tried
    assert after[:2] == [("release", "retract-left-release"), ("home", "retract-left")]
    assert all(action != "place" for action, _ in after)
    assert rt.arms.is_free("left") and rt.arms.is_free("right")


def test_base_move_for_the_bin_is_tried_again_after_the_cutter_went_home():
    rt, world, ex, per = fake_runtime([[]], script={"move_base": ["ok", "timeout"]})
    assert rt.run(max_sim_time=60)
    assert outcome().outcome == "harvested"
    steps = [
        (p["json"]["action"], p["reason"])
        for p in rt.channel.report()
        if p["node"] == "PositionBase[place]"
    ]
    assert steps == [("move", "ok"), ("move_base", "timeout"), ("home", "ok"), ("move_base", "ok")]
    assert world.trusses[0].state == "binned"


def test_base_move_for_the_bin_that_stops_short_places_from_there():
    # the bin still inside the cutter's box (PLACE_MARGIN_M): no home with the truss
    rt, world, ex, per = fake_runtime([[]], script={"move_base": ["ok", "short"]})
    assert rt.run(max_sim_time=60)
    assert outcome().outcome == "harvested"
    steps = [
        (p["node"], p["json"]["action"], p["reason"])
        for p in rt.channel.report()
        if p["json"]["arm"] == "left"
    ]
    i = steps.index(("PositionBase[place]", "move_base", "timeout"))
    assert steps[i + 1][:2] == ("Place", "place") and steps[i + 1][2] == "ok"
    assert world.trusses[0].state == "binned"


def test_truss_dropped():
    rt, world, ex, per = fake_runtime([[]], script={"cut_and_grip": ["dropped"]})
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert (o.outcome, o.reason) == ("dropped", "dropped")
    assert world.trusses[0].state == "dropped"


def test_perception_failure_fails_truss_with_reason():
    rt, world, ex, per = fake_runtime([[0.6]], root=paper_protocol())
    per.fail.add("leaf_grasp_point")
    assert rt.run(max_sim_time=60)
    o = outcome()
    assert o.outcome in ("failed", "skipped")
    errors = [d for d in rt.decisions.decisions if "error" in d.answer]
    assert errors and "scripted failure" in errors[0].answer["error"]


def test_harvest_order_by_occlusion_and_distance():
    # truss1 is hidden, truss0 and truss2 clear: clear ones first, nearest first (with
    # the cutter's side weighed in not at all)
    from harvest_bt.behaviours.select_target import SelectTarget

    root = build_tree("copick")
    (select,) = [n for n in root.iterate() if isinstance(n, SelectTarget)]
    select.side_weight = 0.0
    rt, world, ex, per = fake_runtime([[], [0.9], []], root=root)
    assert rt.run(max_sim_time=120)
    order = list(blackboard.read("outcomes"))
    assert order == ["truss0", "truss2", "truss1"]


def test_harvest_order_starts_on_the_cutter_s_side():
    # trusses at y = -0.15, 0.0, 0.15; the cutter (left) works from +y: by default the
    # row is harvested from its side inwards, the hidden truss1 before the clear truss0
    from harvest_bt.behaviours.select_target import SIDE_WEIGHT, SelectTarget

    root = build_tree("copick")
    (select,) = [n for n in root.iterate() if isinstance(n, SelectTarget)]
    assert select.side_weight == SIDE_WEIGHT > 0 and select.cutter == "left"
    rt, world, ex, per = fake_runtime([[], [0.9], []], root=root)
    assert select.cutter_side() == 1.0
    assert rt.run(max_sim_time=120)
    assert list(blackboard.read("outcomes")) == ["truss2", "truss1", "truss0"]


def test_blobs_closer_than_the_side_band_are_ordered_without_the_side():
    # three detections within SIDE_BAND_M along the row (a truss seen in pieces between
    # leaves; within SAME_TRUSS_M too, so one is worked on): the clear one nearest the
    # base is chosen with the side weighed in as without it, not the partly hidden
    # truss2 on the cutter's side (which a side term over the blobs would choose)
    from harvest_bt.behaviours.select_target import SIDE_BAND_M, SelectTarget

    orders = []
    for weight in (None, 0.0):
        root = build_tree("copick")
        (select,) = [n for n in root.iterate() if isinstance(n, SelectTarget)]
        if weight is not None:
            select.side_weight = weight
        rt, world, ex, per = fake_runtime([[], [], [0.6]], root=root, dy=0.045)
        assert world.trusses[-1].position[1] - world.trusses[0].position[1] < SIDE_BAND_M
        assert rt.run(max_sim_time=120)
        orders.append(list(blackboard.read("outcomes")))
    assert orders[0] == orders[1] and orders[0][0] != "truss2", orders


def test_trusses_of_neighbouring_plants_8_cm_apart_are_all_harvested():
    # Trusses of neighbouring plants hang within 10 cm of each other in rows. A truss
    # seen near one harvested is another truss (the harvested one is in the bin): before,
    # any truss within 10 cm of one dealt with was taken for it and never tried.
    from harvest_bt.behaviours.select_target import HARVESTED_SAME_TRUSS_M, SAME_TRUSS_M

    dy = 0.08
    assert HARVESTED_SAME_TRUSS_M < dy < SAME_TRUSS_M
    rt, world, ex, per = fake_runtime([[], [], []], dy=dy)
    assert rt.run(max_sim_time=120)
    outs = blackboard.read("outcomes")
    assert sorted(v.outcome for v in outs.values()) == ["harvested"] * 3, outs
    assert all(t.state != "hanging" for t in world.trusses)


def test_base_moves_to_next_working_position_when_none_left_in_reach():
    rt, world, ex, per = fake_runtime([[], [], [], []], working_positions=[0.0, 0.5], dy=0.2)
    # trusses at y = -0.15, 0.05, 0.25, 0.45; 0.45 is out of reach from rail 0 (left/right
    # overlap y -0.27..0.27 with the margin) and from the rail within the slack of it
    # (0.1 m: the base moves for a truss), in reach from rail 0.5
    assert rt.run(max_sim_time=120)
    outs = blackboard.read("outcomes")
    assert {k: v.outcome for k, v in outs.items()} == {f"truss{i}": "harvested" for i in range(4)}
    assert outs["truss3"].rail_position == pytest.approx(0.5)
    assert [m["position"] for m in rt.channel.base_moves if m["node"] == "MoveBase"] == [0.5]
    assert blackboard.read("row_done")


def test_a_truss_just_beyond_the_arms_reach_is_taken_with_a_base_move():
    # trusses at y = -0.15 ... 0.30 and one working position: 0.30 lies 3 cm beyond the
    # arms' shared workspace from rail 0, within it from rail 0.03 (the per-truss
    # subtree's PositionBase moves the base there); before, it was never tried
    from harvest_bt.behaviours.select_target import RAIL_SLACK_M, SelectTarget

    root = build_tree("copick")
    (select,) = [n for n in root.iterate() if isinstance(n, SelectTarget)]
    rt, world, ex, per = fake_runtime([[], [], [], []], root=root)
    assert select.rail_slack == RAIL_SLACK_M == pytest.approx(0.10)
    far = world.trusses[3].position
    assert select.reachable(far, 0.0) and not select.reachable(far, -0.1)
    assert select.reachable(far, -0.07 + 1e-6) and not select.reachable(far, -0.07 - 1e-3)
    assert not select.reachable((far[0], far[1], 2.0), 0.0)  # above the boxes
    assert rt.run(max_sim_time=160)
    outs = blackboard.read("outcomes")
    assert {k: v.outcome for k, v in outs.items()} == {f"truss{i}": "harvested" for i in range(4)}
    moves = [m["position"] for m in rt.channel.base_moves if m["node"].startswith("PositionBase")]
    assert max(moves) >= 0.03 - 1e-6, moves  # the base moved for it


def test_without_rail_slack_only_trusses_reachable_from_the_base_are_targets():
    from harvest_bt.behaviours.select_target import SelectTarget

    root = harvest_row(copick_loop(), rail_slack=0.0)
    rt, world, ex, per = fake_runtime([[], [], [], []], root=root)
    (select,) = [n for n in root.iterate() if isinstance(n, SelectTarget)]
    assert not select.reachable(world.trusses[3].position, 0.0)
    assert rt.run(max_sim_time=160)
    assert sorted(blackboard.read("outcomes")) == ["truss0", "truss1", "truss2"]
    with pytest.raises(ValueError, match="rail_slack"):
        SelectTarget(rail_slack=-0.1)


def test_ticks_never_block():
    rt, world, ex, per = fake_runtime([[0.6]], steps_per_tick=1)
    while rt.statuses().get("GraspLeaf") != "RUNNING" and rt.clock.tick < 500:
        rt.tick()  # the base first moves for the truss
    statuses = []
    for _ in range(12):
        rt.tick()
        statuses.append(rt.statuses()["GraspLeaf"])
    # grasp takes 30 control steps: GraspLeaf is RUNNING tick after tick
    assert statuses[-1] == "RUNNING"
    assert statuses.count("RUNNING") >= 10
    assert [p["action"] for p in ex.submitted] == ["move_base", "grasp"]


def test_report_primitives_are_exactly_what_reached_the_executor():
    rt, world, ex, per = fake_runtime(
        [[0.5, 0.45], [0.6], []], script={"lift": ["leaf_overstretched"]}
    )
    assert rt.run(max_sim_time=200)
    assert [p["json"] for p in rt.channel.report()] == ex.submitted
    assert len(ex.submitted) > 10


def test_status_log_from_post_tick_handler():
    rt, world, ex, per = fake_runtime([[]])
    rt.run(max_sim_time=60)
    ticks = [t for t, _ in rt.status_log]
    assert ticks == sorted(ticks)
    assert any(changes.get("CutAndGrip") == "RUNNING" for _, changes in rt.status_log)
    assert any(changes.get("RecordHarvest") == "SUCCESS" for _, changes in rt.status_log)


@pytest.mark.parametrize("tree", ["copick", "single_arm", "offset_cut", "no_reevaluate"])
def test_every_named_tree_runs(tree):
    rt, world, ex, per = fake_runtime([[], [0.6]], tree=tree)
    assert rt.run(max_sim_time=120)
    outs = blackboard.read("outcomes")
    assert set(outs) == {"truss0", "truss1"}
    if tree == "single_arm":
        assert "leaf_grasp_point" not in per.asked
    if tree == "no_reevaluate":
        assert not any(d.node == "ReEvaluate" for d in rt.decisions.decisions)
    if tree == "offset_cut":
        assert "cut_point" not in per.asked
        cuts = [
            p["json"]["target"]
            for p in rt.channel.report()
            if p["json"]["action"] == "cut_and_grip"
        ]
        # truss0 at y = -0.15, truss1 at 0.0, each at its centre + the stereo offset
        # (truss1 first: the cutter's side of the row comes first)
        assert cuts == [
            pytest.approx([0.55, 0.0 + 0.06, 1.10 + 0.06]),
            pytest.approx([0.55, -0.15 + 0.06, 1.10 + 0.06]),
        ]


def test_tree_builds_and_draws_without_a_simulator():
    from harvest_bt.behaviours.trees import build_tree

    root = build_tree("copick")
    text = py_trees.display.ascii_tree(root)
    assert "GraspLeaf" in text and "ReEvaluate" in text


def _peduncle_towards_cutter(per, axis=(-0.8, 0.5, -0.33)):
    """The fake perceiver's cut points come with a peduncle pointing to the cutter's side."""
    from dataclasses import replace

    ask = per.cut_point
    n = sum(c * c for c in axis) ** 0.5
    per.cut_point = lambda obs, truss: replace(ask(obs, truss), axis=tuple(c / n for c in axis))


def test_clear_truss_hanging_towards_the_cutter_is_cut_backhand_from_farther_off():
    from harvest_bt.behaviours.work_pose import BACKHAND_CUT_Y

    rt, world, ex, per = fake_runtime([[]])
    _peduncle_towards_cutter(per)
    assert rt.run(max_sim_time=60)
    assert outcome().outcome == "harvested"
    report = rt.channel.report()
    cut = next(p["json"] for p in report if p["json"]["action"] == "cut_and_grip")
    first_rail = report[0]["json"]["rail"]
    assert report[0]["node"] == "PositionBase[truss]"
    assert cut["target"][1] - first_rail == pytest.approx(BACKHAND_CUT_Y, abs=1e-5)
    assert cut["approach"][1] > 0.0  # outwards: from the far side of the peduncle
    # the base was already placed for it: the cut sends no base move of its own
    assert not [
        p for p in report if p["node"] == "CutAndGrip" and p["json"]["action"] == "move_base"
    ]


def test_cut_through_moves_the_base_for_a_backhand_cut_once_both_arms_are_idle():
    from harvest_bt.behaviours.work_pose import BACKHAND_CUT_Y, CUT_MIN_Y

    # the leaf cannot be grasped: the loop gives up and the cutter cuts through
    rt, world, ex, per = fake_runtime([[0.6]], script={"grasp": ["missed"] * 3})
    _peduncle_towards_cutter(per)
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    report = rt.channel.report()
    i = next(k for k, p in enumerate(report) if p["json"]["action"] == "cut_and_grip")
    base, cut = report[i - 1], report[i]["json"]
    assert (base["node"], base["json"]["action"]) == ("CutAndGrip", "move_base")
    # the base had stood between leaf and cut point; now the cut point is farther out
    assert cut["target"][1] - report[0]["json"]["rail"] == pytest.approx(CUT_MIN_Y, abs=1e-5)
    assert cut["target"][1] - base["json"]["rail"] == pytest.approx(BACKHAND_CUT_Y, abs=1e-5)
    assert cut["approach"][1] > 0.0
    assert blackboard.read("rail_position") == pytest.approx(0.0)  # back to work at the end
    # the base move was sent after the hand's retraction home had ended
    hand = [k for k, p in enumerate(report) if p["json"]["arm"] == "right" and k < i - 1]
    assert hand and report[hand[-1]]["json"]["action"] == "home"
    assert report[hand[-1]]["status"] == "succeeded"
    assert [p["json"] for p in report] == ex.submitted


def test_cut_blocked_with_the_leaf_held_lets_go_when_the_truss_hangs_towards_the_cutter():
    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["cut_blocked"]})
    _peduncle_towards_cutter(per)
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    nodes = [(p["node"], p["json"]["action"]) for p in rt.channel.report()]
    assert ("CutAndGrip (hand away)", "move_base") in nodes
    assert nodes.index(("ReleaseLeaf (for the cutter)", "release")) < nodes.index(
        ("CutAndGrip (hand away)", "move_base")
    )


def test_short_cut_with_the_leaf_held_on_a_truss_towards_the_cutter_lets_go_at_once():
    # inward cuts with the leaf held fail on such a truss: no other approach is tried,
    # the hand lets go and the cutter cuts backhand from a base moved for it
    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["collision"]})
    _peduncle_towards_cutter(per)
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    cuts = [p for p in rt.channel.report() if p["json"]["action"] == "cut_and_grip"]
    assert [(p["node"], p["reason"]) for p in cuts] == [
        ("CutAndGrip", "collision"),
        ("CutAndGrip (hand away)", "ok"),
    ]
    assert cuts[0]["json"]["approach"][1] < 0.0 < cuts[1]["json"]["approach"][1]


def test_a_release_that_does_not_open_backs_the_hand_off_and_releases_again():
    from harvest_bt.behaviours.release_leaf import RELEASE_BACK_M

    rt, world, ex, per = fake_runtime([[0.6]], script={"release": ["timeout"]})
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    hand = [p for p in rt.channel.report() if p["json"]["arm"] == "right"]
    steps = [(p["node"], p["json"]["action"], p["reason"]) for p in hand]
    i = steps.index(("ReleaseLeaf", "release", "timeout"))
    assert steps[i + 1 : i + 3] == [("ReleaseLeaf", "move", "ok"), ("ReleaseLeaf", "release", "ok")]
    lift = [p["json"]["target"] for p in hand[:i] if "target" in p["json"]][-1]
    back = hand[i + 1]["json"]["target"]
    assert back == pytest.approx([lift[0] - RELEASE_BACK_M, lift[1], lift[2]])
    assert not blackboard.read("holding_leaf")


def test_cut_short_with_the_leaf_held_moves_the_cutter_away_from_the_hand_first():
    # the cut ends short beside the hand: the cutter moves away from the hand (never
    # towards the plant) before it fails and retracts; the hand keeps the leaf up, still,
    # until the cutter is home, then lets go and goes home; the cut with the hand away
    # harvests
    from harvest_bt.behaviours.cut_and_grip import AWAY_FROM_HAND_M

    rt, world, ex, per = fake_runtime([[0.6]], script={"cut_and_grip": ["collision"]})
    assert rt.run(max_sim_time=120)
    assert outcome().outcome == "harvested"
    sent = rt.channel.sent
    cut = next(r for r in sent if r.json["action"] == "cut_and_grip")
    i = sent.index(cut)
    left = [r for r in sent[i + 1 :] if r.arm == "left"]
    away, home = left[0], left[1]
    assert (away.node, away.json["action"]) == ("CutAndGrip", "move")
    assert (home.node, home.json["action"]) == ("Retract[left]", "home")
    hand = [r.json["target"] for r in sent[:i] if r.arm == "right" and "target" in r.json][-1]
    c, a = cut.json["target"], away.json["target"]
    off = [p - q for p, q in zip(a, c, strict=True)]
    assert sum(d * d for d in off) ** 0.5 == pytest.approx(AWAY_FROM_HAND_M, abs=1e-4)
    assert off[0] <= 0.0  # not towards the plant
    dist = [sum((p - q) ** 2 for p, q in zip(x, hand, strict=True)) ** 0.5 for x in (c, a)]
    assert dist[1] > dist[0] + 0.9 * AWAY_FROM_HAND_M  # straight away from the hand
    # the cut's own reason stands (not the move's): the let-go branch ran after it
    release = next(r for r in sent if r.node == "ReleaseLeaf (for the cutter)")
    assert release.sim_time >= home.sim_time + home.result.sim_duration_s - 1e-9
    assert sent.index(release) > sent.index(home)


def test_a_cut_failure_with_no_leaf_held_does_not_move_the_cutter_away():
    from harvest_bt.behaviours.cut_and_grip import CutAndGrip

    rt, world, ex, per = fake_runtime([[0.0]], script={"cut_and_grip": ["collision"] * 4})
    assert rt.run(max_sim_time=120)
    assert outcome().reason == "collision"
    moves = [r for r in rt.channel.sent if r.arm == "left" and r.json["action"] == "move"]
    assert moves == []
    with pytest.raises(Exception, match="away_from_hand_m"):
        CutAndGrip(away_from_hand_m=-0.1)
