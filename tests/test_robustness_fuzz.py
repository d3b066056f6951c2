"""Hypothesis fuzzing of the loader, validation and ``harvest-bt execute``.

Properties: whatever the bytes, the loader and validation either accept or raise a
``CommandFileError`` (exit 1 or 2, every issue a ``path: reason``), never another
exception; ``execute`` never lets a primitive of a rejected file reach the executor.
"""

from __future__ import annotations

import json
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.cli.main import main  # noqa: E402
from primitives.exceptions import CommandFileError  # noqa: E402
from primitives.executor import executor as executor_module  # noqa: E402
from primitives.loader import decode_json  # noqa: E402
from primitives.profile import RobotProfile  # noqa: E402
from primitives.validation import (  # noqa: E402
    check_semantics,
    command_file_from_data,
    primitive_paths,
    shape_of,
)

PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}
PROFILE = RobotProfile.default()

scalars = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
)
json_values = st.recursive(
    scalars,
    lambda kids: (
        st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=8), kids, max_size=4)
    ),
    max_leaves=12,
)
fields = st.sampled_from(
    ["arm", "action", "target", "grip_width", "speed", "frame", "offset", "place", "id", "x"]
)
# A primitive with some fields replaced by arbitrary JSON: near-valid, mostly hostile.
mutated = st.builds(
    lambda changes, drop: {
        **{k: v for k, v in PAPER.items() if k not in drop},
        **changes,
    },
    st.dictionaries(fields, json_values, max_size=3),
    st.sets(st.sampled_from(sorted(PAPER)), max_size=2),
)
documents = mutated | st.lists(mutated, min_size=0, max_size=3) | json_values


def _check(data: bytes) -> tuple[int, list[str]]:
    """Validate bytes the way ``harvest-bt validate`` does; (exit code, lines)."""
    try:
        value = decode_json(data, "fuzz.json")
        cf = command_file_from_data(value, "fuzz.json")
    except CommandFileError as err:
        assert err.exit_code in (1, 2)
        assert err.issues
        return err.exit_code, err.lines()
    paths = primitive_paths(shape_of(value), len(cf.primitives))
    issues = check_semantics(cf, PROFILE, paths=paths)
    return (1 if issues else 0), [f"fuzz.json: {i}" for i in issues]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=300))
def test_loader_on_random_bytes(data):
    code, lines = _check(data)
    assert all(line.startswith("fuzz.json: ") for line in lines)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_validation_on_hostile_json(doc):
    text = json.dumps(doc)  # NaN/inf become literals: the loader must reject them
    code, lines = _check(text.encode())
    assert code in (0, 1, 2)
    if code:
        assert lines and all(line.startswith("fuzz.json: ") for line in lines)


@settings(max_examples=200, deadline=None)
@given(documents, st.sampled_from([b"", b"\xef\xbb\xbf"]), st.integers(0, 40))
def test_truncated_and_bom_prefixed_documents(doc, prefix, cut):
    data = prefix + json.dumps(doc).encode()
    _check(data[: max(0, len(data) - cut)])


@pytest.fixture(scope="module")
def tmp_file(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "cmd.json"


@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(documents)
def test_execute_never_moves_on_a_rejected_file(tmp_file, monkeypatch, capsys, doc):
    tmp_file.write_text(json.dumps(doc))
    code, _ = _check(tmp_file.read_bytes())
    if code == 0:
        return  # a valid file may move; only rejected files are the point here
    submitted: list[object] = []
    monkeypatch.setattr(
        executor_module.Executor, "submit", lambda ex, p: submitted.append(p) or None
    )
    rc = main(["execute", str(tmp_file)])
    out, err = capsys.readouterr()
    assert rc == code
    assert "Traceback" not in out + err
    assert err.startswith(f"{tmp_file}: ")
    assert submitted == []
