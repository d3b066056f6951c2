"""The primitive models: the paper's example, round trips, strictness, semantic checks."""

from __future__ import annotations

import json
import math

import pytest

from primitives import (
    ACTIONS,
    CommandFile,
    Grasp,
    InvalidPrimitiveError,
    Move,
    RobotProfile,
    check_semantics,
    parse_primitive,
    validate_data,
)
from primitives.models import PRIMITIVE_MODELS
from primitives.profile import ArmProfile, ProfileError

PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}

# One full example per action, every optional field given.
FULL = {
    "move": {
        "arm": "left",
        "action": "move",
        "target": [0.5, 0.1, 1.0],
        "orientation": [0.7071067811865476, 0.0, 0.7071067811865476, 0.0],
        "id": "m1",
        "speed": 0.5,
        "timeout_s": 5.0,
        "frame": "base",
    },
    "grasp": {
        "arm": "right",
        "action": "grasp",
        "target": [0.42, -0.1, 1.15],
        "grip_width": 0.03,
        "force": 12.5,
        "approach": [0.6, 0.0, -0.8],
    },
    "lift": {"arm": "right", "action": "lift", "offset": [0.0, -0.05, 0.1], "speed": 1.25},
    "release": {"arm": "right", "action": "release", "grip_width": 0.08},
    "cut_and_grip": {
        "arm": "left",
        "action": "cut_and_grip",
        "target": [0.55, 0.02, 1.1],
        "approach": [1.0, 0.0, 0.0],
        "grip_width": 0.004,
    },
    "place": {"arm": "left", "action": "place", "place": "bin", "id": "deliver"},
    "home": {"arm": "left", "action": "home", "timeout_s": 300},
    "move_base": {"arm": "left", "action": "move_base", "rail": 0.4, "speed": 0.8},
}


def test_paper_example_validates_verbatim():
    grasp = parse_primitive(PAPER)
    assert isinstance(grasp, Grasp)
    assert grasp.target == (0.42, -0.10, 1.15)
    assert grasp.grip_width == 0.03
    assert (grasp.speed, grasp.timeout_s, grasp.frame) == (1.0, 20.0, "world")
    assert grasp.to_json() == {
        **PAPER,
        "target": [0.42, -0.1, 1.15],
        "speed": 1.0,
        "timeout_s": 20.0,
        "frame": "world",
    }


def test_every_action_has_a_full_example():
    assert set(FULL) == set(ACTIONS) == set(PRIMITIVE_MODELS)


@pytest.mark.parametrize("action", ACTIONS)
def test_round_trip_model_json_model(action):
    model = parse_primitive(FULL[action])
    assert type(model) is PRIMITIVE_MODELS[action]
    text = json.dumps(model.to_json())
    again = parse_primitive(json.loads(text))
    assert again == model
    assert again.to_json() == model.to_json()
    assert None not in model.to_json().values()


@pytest.mark.parametrize("action", ACTIONS)
def test_minimal_primitive_round_trips(action):
    minimal = {k: v for k, v in FULL[action].items() if k in ("arm", "action")}
    if action in ("move", "grasp", "cut_and_grip", "move_base"):
        minimal["target"] = [0.5, 0.0, 1.0]
    if action == "grasp":
        minimal["grip_width"] = 0.0
    if action == "lift":
        minimal["target"] = [0.5, 0.0, 1.0]
    model = parse_primitive(minimal)
    assert parse_primitive(model.to_json()) == model


def test_command_file_round_trip():
    cf = CommandFile.model_validate(
        {
            "version": "1",
            "primitives": list(FULL.values()),
            "metadata": {"run": 3, "tags": ["a", None]},
        }
    )
    again = CommandFile.model_validate(json.loads(json.dumps(cf.to_json())))
    assert again == cf
    assert [p.action for p in again.primitives] == list(ACTIONS)


def test_approach_is_normalised():
    grasp = parse_primitive({**PAPER, "approach": [3.0, 0.0, -4.0]})
    assert grasp.approach == pytest.approx((0.6, 0.0, -0.8))
    assert math.isclose(sum(c * c for c in grasp.approach), 1.0)


def test_integers_are_numbers_but_strings_and_booleans_are_not():
    assert parse_primitive({**PAPER, "target": [0, 0, 1], "grip_width": 0}).target == (0, 0, 1)
    for bad in ("0.03", True, None, [0.03]):
        with pytest.raises(InvalidPrimitiveError) as exc:
            parse_primitive({**PAPER, "grip_width": bad})
        assert [i.path for i in exc.value.issues] == ["grip_width"]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_floats_are_rejected(value):
    with pytest.raises(InvalidPrimitiveError) as exc:
        parse_primitive({**PAPER, "target": [0.4, value, 1.0]})
    assert exc.value.issues[0].path == "target/1"
    assert "finite" in exc.value.issues[0].message


def test_quaternion_tolerance():
    base = {"arm": "left", "action": "move", "target": [0.5, 0.1, 1.0]}
    assert parse_primitive({**base, "orientation": [1.0005, 0, 0, 0]})
    with pytest.raises(InvalidPrimitiveError, match="unit norm"):
        parse_primitive({**base, "orientation": [0.8, 0.8, 0, 0]})


def test_models_are_frozen_and_strict_about_fields():
    grasp = parse_primitive(PAPER)
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        grasp.grip_width = 0.05  # type: ignore[misc]
    with pytest.raises(InvalidPrimitiveError, match="unknown field for action 'grasp'"):
        parse_primitive({**PAPER, "colour": "red"})


def test_parse_primitive_passes_models_through():
    move = Move(arm="left", action="move", target=(0.5, 0.1, 1.0))
    assert parse_primitive(move) is move


def test_envelope_frame_is_the_default_for_its_primitives():
    cf, issues = validate_data(
        {
            "version": "1",
            "frame": "base",
            "primitives": [
                {"arm": "left", "action": "home"},
                {"arm": "left", "action": "home", "frame": "world"},
            ],
        }
    )
    assert issues == []
    assert [p.frame for p in cf.primitives] == ["base", "world"]


@pytest.mark.parametrize("shape", ["object", "array", "envelope"])
def test_three_forms_give_the_same_command_file(shape):
    data = {"object": PAPER, "array": [PAPER], "envelope": {"version": "1", "primitives": [PAPER]}}[
        shape
    ]
    cf, issues = validate_data(data)
    assert issues == [] and cf.primitives == [parse_primitive(PAPER)]
    assert cf.to_json()["version"] == "1"


# ----------------------------------------------------------------- semantic checks


@pytest.fixture
def profile() -> RobotProfile:
    return RobotProfile.default()


def test_default_profile_values(profile):
    right, left = profile.arm("right"), profile.arm("left")
    assert (right.workspace_min, right.workspace_max) == ((0.15, -0.70, 0.55), (0.85, 0.30, 1.60))
    assert (left.workspace_min, left.workspace_max) == ((0.15, -0.30, 0.55), (0.85, 0.70, 1.60))
    assert right.grip_range == (0.0, 0.08) and left.grip_range == (0.0, 0.06)
    assert right.max_tool_speed_m_s == left.max_tool_speed_m_s == 1.0
    # The bin is in reach of the left arm, which delivers the truss.
    assert check_semantics([parse_primitive({"arm": "left", "action": "place"})], profile) == []


def test_paper_example_is_inside_the_right_workspace(profile):
    assert check_semantics([parse_primitive(PAPER)], profile) == []


@pytest.mark.parametrize("arm", ["left", "right"])
def test_each_arm_is_checked_against_its_own_box(profile, arm):
    box = profile.arm(arm)
    inside = [(a + b) / 2 for a, b in zip(box.workspace_min, box.workspace_max, strict=True)]
    beyond_y = list(inside)
    beyond_y[1] = box.workspace_max[1] + 0.01 if arm == "right" else box.workspace_min[1] - 0.01
    ok = parse_primitive({"arm": arm, "action": "move", "target": inside})
    bad = parse_primitive({"arm": arm, "action": "move", "target": beyond_y})
    assert check_semantics([ok], profile) == []
    issues = check_semantics([ok, bad], profile)
    assert [i.path for i in issues] == ["1/target"]
    assert f"outside the {arm} arm's workspace" in issues[0].message


@pytest.mark.parametrize(
    ("arm", "width", "ok"),
    [("right", 0.08, True), ("left", 0.06, True), ("left", 0.061, False), ("right", 0.0, True)],
)
def test_grip_range_per_tool(profile, arm, width, ok):
    target = [0.42, 0.0, 1.15]
    issues = check_semantics(
        [parse_primitive({"arm": arm, "action": "grasp", "target": target, "grip_width": width})],
        profile,
    )
    assert (issues == []) is ok
    if not ok:
        assert issues[0].path == "0/grip_width" and "tool range 0.0..0.06 m" in issues[0].message


def test_base_offset_shifts_world_targets_but_not_base_targets(profile):
    world = parse_primitive(PAPER)
    base = parse_primitive({**PAPER, "frame": "base"})
    assert check_semantics([world, base], profile, base_offset=1.0) == [
        check_semantics([world], profile, base_offset=1.0)[0]
    ]
    assert check_semantics([base], profile, base_offset=1.0) == []


def test_lift_offset_is_checked_from_the_last_target(profile):
    cf, _ = validate_data(
        {
            "version": "1",
            "primitives": [
                PAPER,
                {"arm": "right", "action": "lift", "offset": [0, 0, 0.2]},
                {"arm": "right", "action": "lift", "offset": [0, 0, 0.3]},
                {"arm": "right", "action": "home"},
                {"arm": "right", "action": "lift", "offset": [0, 0, 0.5]},
            ],
        }
    )
    issues = check_semantics(cf, profile)
    assert [i.path for i in issues] == ["primitives/2/offset"]
    assert "end point [0.420, -0.100, 1.650]" in issues[0].message


def test_place_out_of_reach_and_unknown_place():
    profile = RobotProfile(
        arms=RobotProfile.default().arms, places={"shelf": (0.5, 0.0, 1.0)}, name="test"
    )
    issues = check_semantics([parse_primitive({"arm": "left", "action": "place"})], profile)
    assert issues[0].message.startswith("'bin' is not a place of robot profile 'test'")
    issues = check_semantics(
        [parse_primitive({"arm": "right", "action": "place"})],
        RobotProfile.default(),
        paths=["x"],
    )
    assert [i.path for i in issues] == ["x/place"]


def test_speed_cap():
    slow = ArmProfile(
        (0, -1, 0), (1, 1, 2), (0, 0.08), nominal_speed_m_s=0.9, max_tool_speed_m_s=1.0
    )
    profile = RobotProfile(arms={"left": slow, "right": slow})
    issues = check_semantics([parse_primitive({**PAPER, "speed": 1.2})], profile)
    assert [i.path for i in issues] == ["0/speed"] and "cap of 1.0 m/s" in issues[0].message


def test_profile_validates_itself():
    with pytest.raises(ProfileError, match="workspace y"):
        ArmProfile((0, 1, 0), (1, 0, 1), (0, 0.08))
    with pytest.raises(ProfileError, match="arms must be 'left' and 'right'"):
        RobotProfile(arms={"left": RobotProfile.default().arm("left")})
    with pytest.raises(ProfileError, match="Available: \\['left', 'right'\\]"):
        RobotProfile.default().arm("middle")
    with pytest.raises(ProfileError, match="Available: \\['default'\\]"):
        RobotProfile.named("tiago")


def test_paths_must_match(profile):
    with pytest.raises(ValueError, match="paths has 2 entries for 1 primitives"):
        check_semantics([parse_primitive(PAPER)], profile, paths=["a", "b"])


def test_short_array_is_reported_once():
    with pytest.raises(InvalidPrimitiveError) as exc:
        parse_primitive({**PAPER, "target": [0.4]})
    assert [str(i) for i in exc.value.issues] == [
        "target: an array of 1 item is too short: expected exactly 3 numbers"
    ]


def test_invalid_primitive_error_survives_pickling():
    """A worker process's error reaches the parent with the same message (not split)."""
    import pickle

    from primitives.exceptions import InvalidPrimitiveError
    from primitives.issues import Issue

    err = InvalidPrimitiveError([Issue("/target", "needs 3 numbers")])
    back = pickle.loads(pickle.dumps(err))
    assert str(back) == str(err) == "invalid primitive: /target: needs 3 numbers"
    assert back.issues == err.issues
