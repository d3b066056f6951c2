"""End to end with real MuJoCo, mink and the colour perceiver (rendered images only)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import jsonschema
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is first imported
pytest.importorskip("mujoco")

from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode  # noqa: E402

SCHEMA = json.loads((Path(__file__).parent.parent / "schemas" / "report.schema.json").read_text())

#: Seed of the easy scene the episode tests run (one ripe, unoccluded truss).
EASY_SEED = 0


def _run(difficulty: str, seed: int, max_sim: float = 60.0, recorder=None):
    world = MujocoWorld(seed, difficulty)
    sent = []
    submit = world.executor.submit

    def spy(primitive):
        sent.append(json.loads(json.dumps(primitive)))
        return submit(primitive)

    world.executor.submit = spy
    config = EpisodeConfig(seed=seed, difficulty=difficulty, max_sim_time_s=max_sim)
    res = run_episode(world, config, recorder=recorder)
    return world, res, sent


@pytest.fixture(scope="module")
def easy_run(tmp_path_factory):
    from harvest_bt.recording import Recorder

    rrd = tmp_path_factory.mktemp("rec") / "easy.rrd"
    recorder = Recorder.create(rrd=rrd)
    try:
        out = _run("easy", EASY_SEED, recorder=recorder)
    finally:
        recorder.close()
    return (*out, rrd)


def test_real_episode_runs_to_the_end_and_reports(easy_run):
    world, res, sent, _ = easy_run
    data = res.report.to_json()
    jsonschema.Draft202012Validator(SCHEMA).validate(data)
    assert res.finished
    assert data["totals"]["trusses"] == 1
    assert data["decisions"][0]["question"] == "find_trusses"
    assert any(d["question"] == "cut_point" for d in data["decisions"])
    assert data["totals"]["sim_time_s"] > 1.0


def test_real_report_primitives_are_exactly_what_reached_the_executor(easy_run):
    world, res, sent, _ = easy_run
    # every primitive that reached the executor, base moves (move_base) included, is in
    # the report's primitives, in order; base_moves summarises the move_base ones
    data = res.report.to_json()
    assert [p["json"] for p in data["primitives"]] == sent
    base = [p for p in sent if p["action"] == "move_base"]
    assert base and [p["rail"] for p in base] == [m["position"] for m in data["base_moves"]]
    assert len(sent) - len(base) >= 2


def test_real_easy_truss_is_harvested_with_the_colour_perceiver(easy_run):
    world, res, sent, _ = easy_run
    row = res.report.trusses[0]
    assert row.outcome == "harvested", (row.outcome, row.reason)
    assert world.truss_state(row.id) == "binned"
    assert (row.model_extra or {})["cut_error_mm"] < 8.0  # within the executor's cut gate
    actions = [p["action"] for p in sent]
    assert actions.index("cut_and_grip") < actions.index("place")


def test_recording_of_the_episode_has_the_expected_entities(easy_run):
    from harvest_bt.recording.readback import read_recording

    world, res, sent, rrd = easy_run
    assert rrd.stat().st_size < 25e6
    rec = read_recording(rrd)
    paths = rec.entity_paths
    for prefix in ("/world/bodies/", "/world/markers/", "/camera", "/tree/", "/metrics/"):
        assert any(p.startswith(prefix) for p in paths), (prefix, sorted(paths)[:20])
    assert "/primitives/left" in paths and "/primitives/left/result" in paths
    assert "/perception/cut_point" in paths
    # Overlays, blackboard, tool error against the IK target, joint positions (issue 7).
    for path in (
        "/camera/image/leaf_mask",
        "/camera/image/detections",
        "/tree/blackboard",
        "/metrics/tool_error_mm/left",
        "/metrics/tool_error_mm/right",
        "/metrics/joints/left/wrist_1",
        "/metrics/joints/right/elbow",
        "/world/markers/ik_target/left",
        "/world/markers/tool/right",
    ):
        assert path in paths, path
    logged = [json.loads(r.value) for r in rec.texts("primitives/left")]
    assert logged == [p for p in sent if p["arm"] == "left"]  # move_base included
    labels = [
        lab
        for p in paths
        if p.startswith("/world/markers/cut_point_true")
        for row in rec.component(p, "Points3D:labels")
        for lab in row.value
    ]
    assert labels and all("ground truth (scoring only)" in lab for lab in labels)


def test_demo_scene_easy_truss_reaches_the_bin_after_a_base_move():
    # harvest-bt demo's scene (seed 0, mixed): the easy truss hangs towards the cutter
    # and is cut backhand at rail -0.42 m, where the bin is out of the left arm's box;
    # the cutter carries the truss back out of the stems (where the swept base path
    # collided) and the base moves (measured: the backhand posture's forearm meets the
    # next plant's truss on the way and the base stops short, the bin still in reach).
    # The row is harvested from the cutter's side: this truss comes last (of 3; the row
    # takes 97 s simulated since home arrives or fails honestly).
    world, res, sent = _run("mixed", 0, max_sim=120.0)
    rows = {row.id: row for row in res.report.trusses}
    assert rows["plant0/truss0"].outcome == "harvested", rows["plant0/truss0"]
    assert world.truss_state("plant0/truss0") == "binned"
    prims = res.report.to_json()["primitives"]
    place = [p for p in prims if p["node"] == "PositionBase[place]"]
    steps = [(p["json"]["action"], p["status"]) for p in place]
    # a straight back-off first, then home if it fails; a base move that stops short
    # with the bin still in the arm's box leaves the place to be made from there
    assert steps[0][0] == "move" and steps[-2:] in (
        [("move", "succeeded"), ("move_base", "succeeded")],
        [("move", "succeeded"), ("move_base", "failed")],
        [("home", "succeeded"), ("move_base", "succeeded")],
    ), steps
    assert ("home", "succeeded") not in steps or steps[-1] == ("move_base", "succeeded")
    assert not res.report.to_json()["refused"]


def test_real_easy_truss_hanging_towards_the_cutter_is_cut_backhand():
    """Easy seed 1: the peduncle's truss end points to the cutter's side (+y).

    An inward cutter met the fruit first (before: ``ik_stalled`` after four tries); from
    a base 0.25 m off and from the other side of the peduncle it cuts at the first try.
    """
    world, res, sent = _run("easy", 1, max_sim=40.0)
    row = res.report.trusses[0]
    assert row.outcome == "harvested", row
    assert world.truss_state(row.id) == "binned"
    cuts = [p for p in sent if p["action"] == "cut_and_grip"]
    assert len(cuts) == 1
    assert cuts[0]["cut_axis"][1] > 0.0 and cuts[0]["approach"][1] > 0.0  # outwards
    rail = next(p["rail"] for p in sent if p["action"] == "move_base")
    assert cuts[0]["target"][1] - rail == pytest.approx(0.25, abs=0.002)


def test_real_moderate_truss_is_harvested():
    """Colour perceiver, real physics: leaf grasped edge-on, lifted, truss cut and binned."""
    world, res, sent = _run("moderate", 2, max_sim=90.0)
    row = res.report.trusses[0]
    assert row.outcome == "harvested", row
    assert row.leaf_attempts >= 1
    assert world.truss_state(row.id) == "binned"
    actions = [p["action"] for p in sent]
    assert actions.index("grasp") < actions.index("lift") < actions.index("cut_and_grip")


def test_real_hard_truss_is_harvested():
    """Colour perceiver, real physics: a hard truss's leaf lifted, the truss cut and binned."""
    world, res, sent = _run("hard", 10, max_sim=90.0)
    row = res.report.trusses[0]
    assert row.outcome == "harvested", row
    assert world.truss_state(row.id) == "binned"
    actions = [p["action"] for p in sent]
    assert actions.index("grasp") < actions.index("lift") < actions.index("cut_and_grip")


def test_the_cut_after_letting_go_of_the_leaf_is_planned_and_harvests():
    """Colour moderate seed 43: the cut with the leaf held ends short (the cutter's
    upper arm at the truss), the hand lets go, and the cut with the hand away takes a
    planned way to its pre-cut pose; it harvests (a straight line there dragged the
    fallen leaf between the blades: seven ``cut_blocked`` tries)."""
    world, res, sent = _run("moderate", 43, max_sim=60.0)
    (row,) = res.report.to_json()["trusses"]
    assert row["outcome"] == "harvested", row
    prims = res.report.to_json()["primitives"]
    away = [p for p in prims if p["node"] == "CutAndGrip (hand away)"]
    cuts = [p for p in away if p["json"]["action"] == "cut_and_grip"]
    assert cuts and all(p["json"]["transit"] == "planned" for p in cuts)
    assert cuts[-1]["status"] == "succeeded"
    assert ("right", "release") in [(p["json"]["arm"], p["json"]["action"]) for p in prims]
