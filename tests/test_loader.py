"""The loader: bytes -> one JSON value, only ever failing with the package's errors."""

from __future__ import annotations

import json

import jsonschema
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primitives import (
    ACTIONS,
    HarvestBTError,
    RobotProfile,
    UnreadableCommandFileError,
    check_semantics,
    decode_json,
    read_json,
    validate_data,
)
from primitives.loader import MAX_DEPTH, MAX_FILE_BYTES
from primitives.resources import schema_path
from primitives.validation import primitive_paths, shape_of

_COMMAND_FILE_VALIDATOR = jsonschema.Draft202012Validator(
    json.loads(schema_path("command_file.schema.json").read_text())
)

PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}


def _issue(data: bytes) -> str:
    with pytest.raises(UnreadableCommandFileError) as exc:
        decode_json(data, "f.json")
    assert exc.value.exit_code == 2
    assert exc.value.source == "f.json"
    return str(exc.value)


def test_decodes_one_value():
    assert decode_json(json.dumps(PAPER).encode()) == PAPER
    assert decode_json(b"\xef\xbb\xbf[1, 2.5]") == [1, 2.5]


def test_depth_limit_is_exact():
    at_limit = b"[" * MAX_DEPTH + b"]" * MAX_DEPTH
    assert decode_json(at_limit) is not None
    over = b"[" * (MAX_DEPTH + 1) + b"]" * (MAX_DEPTH + 1)
    assert "nested more than 64 arrays/objects deep" in _issue(over)


def test_size_limit():
    assert decode_json(b"[" + b" " * (MAX_FILE_BYTES - 2) + b"]") == []
    assert f"larger than the limit of {MAX_FILE_BYTES} bytes" in _issue(b" " * (MAX_FILE_BYTES + 1))


def test_syntax_error_has_line_and_column():
    assert _issue(b'{\n  "arm": "left",\n  "action" "home"\n}') == (
        "f.json: line 3 column 12: invalid JSON: Expecting ':' delimiter"
    )


def test_non_finite_constant_position_skips_strings():
    text = b'{"note": "NaN Infinity", "x": [1, -Infinity]}'
    assert "line 1 column 35: invalid JSON: -Infinity is not a JSON number" in _issue(text)


def test_duplicate_keys_name_every_duplicate():
    message = _issue(b'[{"a": 1, "b": 2, "a": 3, "b": 4}]')
    assert message == "f.json: 0: duplicate key 'a', 'b' in one object (ambiguous: remove one)"


def test_read_json_missing_file(tmp_path):
    with pytest.raises(UnreadableCommandFileError, match="no such file"):
        read_json(tmp_path / "nope.json")


# --------------------------------------------------------------- property tests

json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(), inner, max_size=5),
    max_leaves=30,
)

field_names = st.sampled_from(
    [
        "arm",
        "action",
        "target",
        "grip_width",
        "offset",
        "orientation",
        "approach",
        "force",
        "speed",
        "timeout_s",
        "frame",
        "id",
        "place",
        "version",
        "primitives",
        "metadata",
    ]
)
field_values = (
    st.sampled_from([*ACTIONS, "left", "right", "world", "base", "bin", "1", "NaN"])
    | st.lists(st.floats(-2, 2) | st.integers(-2, 2), min_size=0, max_size=5)
    | st.floats(-1, 2)
    | json_values
)
near_primitives = st.dictionaries(field_names, field_values, max_size=8)
near_files = (
    near_primitives
    | st.lists(near_primitives, max_size=4)
    | st.fixed_dictionaries(
        {"version": st.just("1"), "primitives": st.lists(near_primitives, max_size=4)}
    )
)


_TEMPLATES = [
    {"arm": "left", "action": "move", "target": [0.5, 0.1, 1.0], "orientation": [1, 0, 0, 0]},
    {"arm": "right", "action": "move", "target": [0.5, 0.1, 1.0], "approach": [1, 0, 0]},
    PAPER,
    {"arm": "right", "action": "grasp", "target": [0.4, 0, 1], "grip_width": 0, "force": 3},
    {"arm": "right", "action": "lift", "offset": [0, 0, 0.1]},
    {"arm": "left", "action": "lift", "target": [0.4, 0.2, 1.0], "speed": 0.5},
    {"arm": "right", "action": "release", "grip_width": 0.05},
    {"arm": "left", "action": "cut_and_grip", "target": [0.5, 0, 1], "grip_width": 0.01},
    {"arm": "left", "action": "place", "place": "bin", "id": "p-1"},
    {"arm": "left", "action": "home", "frame": "base", "timeout_s": 3},
]


@st.composite
def mutated_primitives(draw: st.DrawFn) -> dict:
    """A valid primitive with up to two fields changed, removed or added."""
    primitive = dict(draw(st.sampled_from(_TEMPLATES)))
    for _ in range(draw(st.integers(0, 2))):
        key = draw(field_names | st.sampled_from(sorted(primitive)))
        if key in primitive and draw(st.booleans()):
            del primitive[key]
        else:
            primitive[key] = draw(field_values)
    return primitive


mutated_files = (
    mutated_primitives()
    | st.lists(mutated_primitives(), min_size=0, max_size=3)
    | st.builds(
        lambda items, frame: {"version": "1", "primitives": items, **frame},
        st.lists(mutated_primitives(), min_size=0, max_size=3),
        st.sampled_from([{}, {"frame": "base"}, {"frame": None}, {"metadata": {"a": [1]}}]),
    )
)


def _validate_everything(data: bytes) -> None:
    """The whole path the CLI takes; anything but HarvestBTError fails the test."""
    profile = RobotProfile.default()
    try:
        value = decode_json(data, "f.json")
    except HarvestBTError as err:
        assert str(err).startswith("f.json: ")
        str(err).encode("utf-8")
        return
    command_file, issues = validate_data(value)
    assert (command_file is None) == bool(issues)
    for issue in issues:
        str(issue).encode("utf-8")
    if command_file is not None:
        paths = primitive_paths(shape_of(value), len(command_file.primitives))
        for issue in check_semantics(command_file, profile, paths=paths):
            str(issue).encode("utf-8")
        json.dumps(command_file.to_json(), allow_nan=False)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=200))
def test_random_bytes_only_raise_package_errors(data):
    _validate_everything(data)


@settings(max_examples=300, deadline=None)
@given(json_values)
def test_random_json_values_only_raise_package_errors(value):
    _validate_everything(json.dumps(value).encode())


@settings(max_examples=400, deadline=None)
@given(near_files | mutated_files)
def test_near_valid_files_only_raise_package_errors(value):
    _validate_everything(json.dumps(value).encode())


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet='{}[]",:0123456789.eE-+ ntrufalsNIiy\\\n', max_size=80))
def test_json_like_text_only_raises_package_errors(text):
    _validate_everything(text.encode("utf-8"))


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 3000))
def test_any_depth_only_raises_package_errors(depth):
    _validate_everything(b'{"version": "1", "metadata": ' + b"[" * depth + b"]" * depth + b"}")


_SCHEMA_GAPS = ("unit norm", "nonzero vector", "numbers must be finite")


@settings(max_examples=1000, deadline=None)
@given(mutated_files)
def test_schema_and_pydantic_agree_on_validity(value):
    """jsonschema on the published file accepts exactly what validation accepts.

    The rules the schema cannot state (documented in ``primitives.schema_export``) are
    left out: a quaternion's norm, a zero approach vector, overflow inside metadata.
    """
    try:
        data = decode_json(json.dumps(value).encode())
    except HarvestBTError:
        return
    command_file, issues = validate_data(data)
    if any(gap in issue.message for gap in _SCHEMA_GAPS for issue in issues):
        return
    schema_ok = _COMMAND_FILE_VALIDATOR.is_valid(data)
    assert schema_ok == (command_file is not None), issues
