"""Episode runner and report, over the fake world (the real scene: test_episode_sim.py)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
import pytest
from fakes import FakeSimWorld

from harvest_bt.behaviours.errors import SetupError
from harvest_bt.episode import EpisodeConfig, run_episode
from harvest_bt.report import report_schema

SCHEMA = Path(__file__).parent.parent / "schemas" / "report.schema.json"


def test_report_has_exactly_the_design_keys_and_validates(tmp_path):
    world = FakeSimWorld([[], [0.6], [0.5, 0.45]], script={"cut_and_grip": ["ok", "cut_blocked"]})
    res = run_episode(world, EpisodeConfig(seed=3, perceiver="color"))
    data = res.report.to_json()
    assert {
        "seed",
        "difficulty",
        "perceiver",
        "tree",
        "trusses",
        "primitives",
        "decisions",
        "totals",
    } <= set(data)
    assert set(data["trusses"][0]) >= {
        "id", "difficulty", "occlusion_ratio", "cut_point_true", "cut_point_estimated",
        "outcome", "reason", "leaf_attempts", "cycle_time_s",
    }  # fmt: skip
    assert set(data["primitives"][0]) >= {
        "tick",
        "json",
        "status",
        "reason",
        "sim_duration_s",
        "final_error_mm",
    }
    assert set(data["decisions"][0]) >= {
        "tick",
        "node",
        "truss",
        "question",
        "answer",
        "latency_ms",
    }
    assert set(data["totals"]) >= {
        "sim_time_s",
        "wall_time_s",
        "harvested",
        "trusses",
        "collisions",
    }
    assert set(data["totals"]["collisions"]) == {"arm_arm", "arm_plant", "arm_fruit"}
    jsonschema.Draft202012Validator(json.loads(SCHEMA.read_text())).validate(data)
    outcomes = {t["id"]: (t["outcome"], t["reason"]) for t in data["trusses"]}
    assert outcomes["plant0/truss0"] == ("harvested", "")
    assert list(outcomes.values()).count(("failed", "cut_blocked")) == 1
    assert data["totals"]["harvested"] == 2 and data["totals"]["trusses"] == 3
    occl = [d for d in data["decisions"] if d["question"] == "occlusion"]
    assert all({"occluded", "ratio"} <= set(d["answer"]) for d in occl)
    path = res.report.write(tmp_path / "r.json")
    assert json.loads(path.read_text()) == data


def test_report_primitives_are_what_reached_the_executor():
    world = FakeSimWorld([[0.6], []], script={"lift": ["leaf_overstretched"]})
    res = run_episode(world, EpisodeConfig())
    sent = [p["json"] for p in res.report.to_json()["primitives"]]
    assert sent == world.executor.submitted


def test_tree_says_harvested_but_simulator_disagrees():
    world = FakeSimWorld([[]])
    # the fake places the truss; then something knocks it out of the bin
    res = run_episode(world, EpisodeConfig())
    world.world.trusses[0].state = "dropped"
    from harvest_bt.behaviours import blackboard
    from harvest_bt.episode import score_trusses

    rows, _ = score_trusses(world, blackboard.read("outcomes"))
    assert (rows[0]["outcome"], rows[0]["reason"]) == ("dropped", "not in bin")
    assert res.report.trusses[0].outcome == "harvested"


def test_a_binned_truss_with_a_fruit_crushed_is_not_harvested():
    # the contract's harvested: detached, held, placed in the bin, no fruit crushed
    from harvest_bt.behaviours import blackboard
    from harvest_bt.episode import CRUSH_FORCE_N, score_trusses

    world = FakeSimWorld([[], []])
    run_episode(world, EpisodeConfig())
    forces = {world.trusses[0].id: CRUSH_FORCE_N + 0.5, world.trusses[1].id: 12.0}
    world.fruit_force = lambda truss_id: forces[truss_id]
    rows, _ = score_trusses(world, blackboard.read("outcomes"))
    crushed, gentle = rows
    assert crushed["sim_state"] == gentle["sim_state"] == "binned"
    assert (crushed["outcome"], crushed["reason"], crushed["fruit_crushed"]) == (
        "failed",
        "fruit crushed",
        True,
    )
    assert crushed["fruit_force_n"] == CRUSH_FORCE_N + 0.5
    assert (gentle["outcome"], gentle["fruit_crushed"]) == ("harvested", False)


def test_undetected_truss_is_missed():
    world = FakeSimWorld([[]])
    world.world.trusses[0].state = "hidden"  # the fake perceiver only reports hanging ones
    res = run_episode(world, EpisodeConfig())
    t = res.report.trusses[0]
    assert (t.outcome, t.reason, t.cycle_time_s) == ("missed", "not detected", None)


def test_sim_time_limit_ends_episode():
    world = FakeSimWorld([[0.6], [0.6], [0.6]])
    res = run_episode(world, EpisodeConfig(max_sim_time_s=1.0))
    assert not res.finished
    assert res.report.totals.sim_time_s == pytest.approx(1.0, abs=0.06)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"difficulty": "extreme"},
            "difficulty 'extreme' is not valid; valid: ['easy', 'moderate'",
        ),
        ({"perceiver": "eyes"}, "perceiver 'eyes' is not valid; valid: ['color', 'oracle', 'vlm']"),
        (
            {"approach": "sideways"},
            "approach 'sideways' is not valid; valid: ['normal', 'candidates', 'templates']",
        ),
        ({"max_leaf_attempts": 0}, "max_leaf_attempts must be an integer >= 1"),
    ],
)
def test_bad_config_is_refused_with_valid_choices(kwargs, message):
    with pytest.raises(SetupError, match=message.replace("[", r"\[").replace("(", r"\(")):
        EpisodeConfig(**kwargs)


def test_report_schema_file_in_sync():
    fresh = json.dumps(report_schema(), indent=2, ensure_ascii=False) + "\n"
    assert SCHEMA.read_text(encoding="utf-8") == fresh, (
        "schemas/report.schema.json is stale: run `harvest-bt schema --out schemas/`"
    )
    jsonschema.Draft202012Validator.check_schema(json.loads(fresh))


def test_a_truss_placed_far_off_but_cut_near_its_peduncle_is_scored_as_tried():
    # Unit test of the report's matching (plain records, no simulator). Mixed seed 9:
    # a truss at the image's edge was placed 25 cm off, cut near its own peduncle,
    # failed, and the report said "not detected". A second pass by cut point pairs the
    # true trusses left over; the first pass (by position) stands.
    from types import SimpleNamespace

    from harvest_bt.episode import MATCH_CUT_DISTANCE_M, MATCH_DISTANCE_M, _match

    truth = [
        SimpleNamespace(
            id="plant0/truss0", position=(0.50, -0.17, 1.25), cut_point=(0.51, -0.17, 1.32)
        ),
        SimpleNamespace(
            id="plant2/truss0", position=(0.50, 0.21, 1.27), cut_point=(0.50, 0.215, 1.35)
        ),
    ]
    far = (0.25, 0.27, 1.15)
    assert math.dist(far, truth[1].position) > MATCH_DISTANCE_M
    outcomes = {
        "truss2": SimpleNamespace(
            position=(0.47, -0.13, 1.23), cut_point_estimated=(0.51, -0.17, 1.32)
        ),
        "truss0": SimpleNamespace(position=far, cut_point_estimated=(0.505, 0.21, 1.30)),
        "truss9": SimpleNamespace(position=(0.9, 0.9, 0.9), cut_point_estimated=None),
    }
    assert (
        math.dist(outcomes["truss0"].cut_point_estimated, truth[1].cut_point) < MATCH_CUT_DISTANCE_M
    )
    matched = _match(outcomes, truth)
    assert {tid: key for tid, (key, _) in matched.items()} == {
        "plant0/truss0": "truss2",
        "plant2/truss0": "truss0",
    }
    # without a cut point sent, a far detection stays unmatched
    outcomes["truss0"].cut_point_estimated = None
    assert "plant2/truss0" not in _match(outcomes, truth)
