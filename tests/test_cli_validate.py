"""`harvest-bt validate`: exit codes, one `FILE: path: reason` line per problem."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from harvest_bt.cli.main import main
from primitives.loader import MAX_FILE_BYTES
from primitives.resources import schema_path

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((REPO / "examples" / "commands").glob("*.json"))

PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}


def _j(obj: object) -> bytes:
    return json.dumps(obj).encode()


def _grasp(**fields: object) -> dict:
    return {**PAPER, **fields}


def _env(*items: dict, **fields: object) -> bytes:
    return _j({"version": "1", "primitives": list(items), **fields})


def _nested(depth: int) -> bytes:
    return _j({"version": "1", "primitives": [PAPER]})[:-1] + (
        b', "metadata": {"a": ' + b"[" * depth + b"]" * depth + b"}}"
    )


_LIFT = {"arm": "right", "action": "lift"}
_MOVE = {"arm": "left", "action": "move", "target": [0.5, 0.1, 1.0]}

# (id, content, exit code, JSON path, reason substring, does jsonschema reject it too?)
# content None: the file does not exist; "DIR": a directory; "BIG": over the size limit.
# The last column is None for rows that never reach the schema (exit 2) and False for
# the few rules the schema cannot express (quaternion norm, zero approach, overflow in
# metadata).
MALFORMED = [
    (
        "truncated",
        b'{"arm": "right", "action": "grasp", "target": [0.42',
        2,
        "",
        "line 1 column 52: invalid JSON",
        None,
    ),
    (
        "nan-literal",
        b'{"arm": "right", "action": "grasp", "target": [NaN, 0, 1], "grip_width": 0}',
        2,
        "",
        "line 1 column 48: invalid JSON: NaN is not a JSON number",
        None,
    ),
    (
        "infinity-literal",
        b'{"arm": "right", "action": "grasp",\n "grip_width": Infinity}',
        2,
        "",
        "line 2 column 16: invalid JSON: Infinity",
        None,
    ),
    (
        "minus-infinity",
        b'[{"arm": "left", "action": "lift", "offset": [0, 0, -Infinity]}]',
        2,
        "",
        "-Infinity is not a JSON number",
        None,
    ),
    (
        "duplicate-key",
        b'{"arm": "right", "action": "grasp", "target": [0.42, -0.1, 1.15], '
        b'"grip_width": 0.03, "grip_width": 0.2}',
        2,
        "",
        "duplicate key 'grip_width'",
        None,
    ),
    (
        "duplicate-key-nested",
        b'{"version": "1", "primitives": [{"arm": "left", "arm": "right", "action": "home"}]}',
        2,
        "primitives/0",
        "duplicate key 'arm'",
        None,
    ),
    (
        "two-documents",
        _j(PAPER) + b"\n" + _j(PAPER),
        2,
        "",
        "line 2 column 1: more than one JSON value",
        None,
    ),
    ("deep-nesting", _nested(70), 2, "metadata/a" + "/0" * 62, "nested more than 64", None),
    ("very-deep-nesting", b"[" * 200_000, 2, "", "nested more than 64", None),
    ("empty-file", b"", 2, "", "empty file", None),
    ("whitespace-only", b" \n\t\n", 2, "", "empty file", None),
    ("bom-only", b"\xef\xbb\xbf", 2, "", "empty file", None),
    ("not-utf8", b'{"arm": "r\xffght"}', 2, "", "line 1 column 11: not UTF-8: byte 0xff", None),
    ("utf16", json.dumps(PAPER).encode("utf-16"), 2, "", "UTF-16 byte-order mark", None),
    ("missing-file", None, 2, "", "no such file", None),
    ("directory", "DIR", 2, "", "is a directory", None),
    ("too-large", "BIG", 2, "", f"larger than the limit of {MAX_FILE_BYTES} bytes", None),
    ("trailing-comma", b'[{"arm": "left", "action": "home"},]', 2, "", "line 1 column 36", None),
    ("single-quotes", b"{'arm': 'left'}", 2, "", "line 1 column 2: invalid JSON", None),
    (
        "target-as-string",
        _j(_grasp(target="0.42, -0.10, 1.15")),
        1,
        "target",
        "'0.42, -0.10, 1.15' is not an array",
        True,
    ),
    (
        "nan-string",
        _j(_grasp(target=["NaN", 0.0, 1.0])),
        1,
        "target/0",
        "'NaN' is not a number (numbers are not quoted)",
        True,
    ),
    ("number-as-string", _j(_grasp(grip_width="0.03")), 1, "grip_width", "is not a number", True),
    (
        "overflow-1e400",
        b'{"arm": "right", "action": "grasp", "target": [0.42, -0.1, 1.15], "grip_width": 1e400}',
        1,
        "grip_width",
        "inf is not a finite number",
        True,
    ),
    (
        "overflow-in-target",
        b'[{"arm": "right", "action": "move", "target": [0.4, -1e999, 1]}]',
        1,
        "0/target/1",
        "-inf is not a finite number",
        True,
    ),
    (
        "bool-as-number",
        _j(_grasp(grip_width=True)),
        1,
        "grip_width",
        "true is not a number (booleans are not numbers)",
        True,
    ),
    (
        "unknown-arm",
        _j(_grasp(arm="middle")),
        1,
        "arm",
        "'middle' is not one of 'left', 'right'",
        True,
    ),
    (
        "unknown-action",
        _j(_grasp(action="jump")),
        1,
        "action",
        "'jump' is not one of 'move', 'grasp', 'lift', 'release', 'cut_and_grip', 'place', 'home'",
        True,
    ),
    (
        "missing-action",
        _j({"arm": "left", "target": [0.5, 0, 1]}),
        1,
        "action",
        "required field 'action' is missing",
        True,
    ),
    (
        "unknown-field",
        _j(_grasp(gripwidth=0.03)),
        1,
        "gripwidth",
        "unknown field for action 'grasp'; valid fields: arm, id, speed",
        True,
    ),
    (
        "missing-field",
        _j({"arm": "right", "action": "grasp", "target": [0.4, 0, 1]}),
        1,
        "grip_width",
        "required field for action 'grasp' is missing",
        True,
    ),
    (
        "grip-width-too-big",
        _env(PAPER, PAPER, PAPER, _grasp(grip_width=0.2)),
        1,
        "primitives/3/grip_width",
        "0.2 is greater than the maximum of 0.08",
        True,
    ),
    (
        "grip-width-negative",
        _j([PAPER, _grasp(grip_width=-0.01)]),
        1,
        "1/grip_width",
        "-0.01 is less than the minimum of 0",
        True,
    ),
    ("bad-version", _env(PAPER, version="2"), 1, "version", "'2' is not one of '1'", True),
    (
        "version-as-number",
        _j({"version": 1, "primitives": [PAPER]}),
        1,
        "version",
        "1 is not one of '1'",
        True,
    ),
    (
        "empty-primitives",
        _env(),
        1,
        "primitives",
        "[] is too short: expected at least 1 item",
        True,
    ),
    ("empty-array", b"[]", 1, "", "[] is too short", True),
    (
        "lift-offset-and-target",
        _j({**_LIFT, "offset": [0, 0, 0.1], "target": [0.5, 0, 1]}),
        1,
        "",
        "give exactly one of 'offset' or 'target'",
        True,
    ),
    ("lift-neither", _j([_LIFT]), 1, "0", "give exactly one of 'offset' or 'target'", True),
    (
        "lift-offset-too-big",
        _j({**_LIFT, "offset": [0, 0, 0.8]}),
        1,
        "offset/2",
        "0.8 is greater than the maximum of 0.5",
        True,
    ),
    (
        "target-two-numbers",
        _j(_grasp(target=[0.4, 0.1])),
        1,
        "target",
        "is too short: expected exactly 3 numbers",
        True,
    ),
    (
        "target-four-numbers",
        _j(_grasp(target=[0.4, 0.1, 1, 2])),
        1,
        "target",
        "is too long: expected exactly 3 numbers",
        True,
    ),
    (
        "speed-zero",
        _j(_grasp(speed=0)),
        1,
        "speed",
        "0 is less than or equal to the exclusive minimum of 0",
        True,
    ),
    (
        "speed-too-fast",
        _j(_grasp(speed=1.5)),
        1,
        "speed",
        "1.5 is greater than the maximum of 1.25",
        True,
    ),
    ("timeout-negative", _j(_grasp(timeout_s=-1)), 1, "timeout_s", "exclusive minimum of 0", True),
    ("null-field", _j(_grasp(force=None)), 1, "force", "null is not allowed; omit the field", True),
    ("force-too-big", _j(_grasp(force=100)), 1, "force", "greater than the maximum of 40", True),
    ("top-level-string", b'"grasp"', 1, "", "a string is not a command file", True),
    ("top-level-number", b"42", 1, "", "42 is not a command file", True),
    ("array-of-numbers", b"[1]", 1, "0", "1 is not an object", True),
    (
        "orientation-and-approach",
        _j({**_MOVE, "orientation": [1, 0, 0, 0], "approach": [1, 0, 0]}),
        1,
        "",
        "give either 'orientation' or 'approach', not both",
        True,
    ),
    (
        "quaternion-not-unit",
        _j({**_MOVE, "orientation": [1, 1, 0, 0]}),
        1,
        "orientation",
        "must have unit norm",
        False,
    ),
    (
        "approach-zero",
        _j({**_MOVE, "approach": [0, 0, 0]}),
        1,
        "approach",
        "must be a nonzero vector",
        False,
    ),
    ("bad-id", _j(_grasp(id="my id")), 1, "id", "does not match the pattern", True),
    (
        "unknown-envelope-field",
        _env(PAPER, primitve=[]),
        1,
        "primitve",
        "unknown field for a command file envelope; valid fields: version, primitives",
        True,
    ),
    (
        "unknown-place",
        _j({"arm": "left", "action": "place", "place": "basket"}),
        1,
        "place",
        "'basket' is not one of 'bin'",
        True,
    ),
    (
        "unknown-transit",
        _j(_grasp(transit="joint")),
        1,
        "transit",
        "'joint' is not one of 'planned', 'straight'",
        True,
    ),
    (
        "unknown-frame",
        _j(_grasp(frame="robot")),
        1,
        "frame",
        "'robot' is not one of 'world', 'base'",
        True,
    ),
    (
        "metadata-overflow",
        _env(PAPER)[:-1] + b', "metadata": {"k": [1e400]}}',
        1,
        "metadata",
        "k/0: numbers must be finite",
        False,
    ),
]

assert len(MALFORMED) >= 25


def _write(tmp_path: Path, name: str, content: object) -> Path:
    path = tmp_path / f"{name}.json"
    if content is None:
        return path
    if content == "DIR":
        path.mkdir()
    elif content == "BIG":
        path.write_bytes(b"[" + b" " * MAX_FILE_BYTES + b"]")
    else:
        assert isinstance(content, bytes)
        path.write_bytes(content)
    return path


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, list[str]]:
    code = main(["validate", *argv])
    out, err = capsys.readouterr()
    assert err == ""
    return code, out.splitlines()


@pytest.mark.parametrize(
    ("name", "content", "code", "path", "reason", "schema_rejects"),
    MALFORMED,
    ids=[row[0] for row in MALFORMED],
)
def test_malformed_file(tmp_path, capsys, name, content, code, path, reason, schema_rejects):
    file = _write(tmp_path, name, content)
    rc, lines = _run(capsys, "--robot", "none", str(file))
    assert rc == code, lines
    prefix = f"{file}: {path}: " if path else f"{file}: "
    matching = [line for line in lines if line.startswith(prefix) and reason in line[len(prefix) :]]
    assert matching, f"no line starts {prefix!r} with {reason!r}: {lines}"
    # The same file through the default robot profile: same exit code.
    rc_robot, _ = _run(capsys, str(file))
    assert rc_robot == code


@pytest.mark.parametrize("row", [r for r in MALFORMED if r[5] is not None], ids=lambda r: r[0])
def test_schema_agrees_with_pydantic(row):
    """The published schema rejects what validation rejects, except the documented rules."""
    name, content, _, _, _, schema_rejects = row
    validator = jsonschema.Draft202012Validator(
        json.loads(schema_path("command_file.schema.json").read_text())
    )
    valid = validator.is_valid(json.loads(content))
    assert valid is (not schema_rejects), name


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_examples_are_valid(capsys, example):
    data = json.loads(example.read_text())
    count = (
        1
        if isinstance(data, dict) and "primitives" not in data
        else len(data if isinstance(data, list) else data["primitives"])
    )
    rc, lines = _run(capsys, str(example))
    noun = "primitive" if count == 1 else "primitives"
    assert (rc, lines) == (0, [f"{example}: ok ({count} {noun})"])


def test_paper_example_is_shipped_verbatim():
    paper = REPO / "examples" / "commands" / "paper_grasp.json"
    assert json.loads(paper.read_text()) == PAPER


def test_an_envelope_example_uses_every_action():
    from primitives import ACTIONS

    used = set()
    for example in EXAMPLES:
        data = json.loads(example.read_text())
        if isinstance(data, dict) and "primitives" in data:
            used |= {p["action"] for p in data["primitives"]}
    assert used == set(ACTIONS)


def test_utf8_bom_is_accepted(tmp_path, capsys):
    file = tmp_path / "bom.json"
    file.write_bytes(b"\xef\xbb\xbf" + _j(PAPER))
    assert _run(capsys, str(file)) == (0, [f"{file}: ok (1 primitive)"])


def test_several_files_worst_exit_code_wins(tmp_path, capsys):
    good = _write(tmp_path, "good", _j(PAPER))
    bad = _write(tmp_path, "bad", _j(_grasp(grip_width=0.2)))
    missing = tmp_path / "missing.json"
    rc, lines = _run(capsys, str(good), str(bad))
    assert rc == 1 and lines[0] == f"{good}: ok (1 primitive)"
    rc, lines = _run(capsys, str(good), str(missing), str(bad))
    assert rc == 2 and len(lines) == 3


def test_every_problem_gets_its_own_line(tmp_path, capsys):
    file = _write(tmp_path, "many", _env(_grasp(grip_width=0.2), _grasp(arm="middle", speed=2.0)))
    rc, lines = _run(capsys, "--robot", "none", str(file))
    assert rc == 1
    assert lines == [
        f"{file}: primitives/0/grip_width: 0.2 is greater than the maximum of 0.08",
        f"{file}: primitives/1/arm: 'middle' is not one of 'left', 'right'",
        f"{file}: primitives/1/speed: 2.0 is greater than the maximum of 1.25",
    ]


@pytest.mark.parametrize(
    ("arm", "target", "axis"),
    [
        ("right", [0.42, 0.50, 1.15], "y 0.500 > 0.300"),
        ("left", [0.42, -0.50, 1.15], "y -0.500 < -0.300"),
        ("right", [0.42, -0.1, 2.0], "z 2.000 > 1.600"),
        ("left", [0.05, 0.1, 1.0], "x 0.050 < 0.150"),
    ],
)
def test_robot_default_rejects_target_outside_workspace(tmp_path, capsys, arm, target, axis):
    file = _write(tmp_path, "far", _j([{"arm": arm, "action": "move", "target": target}]))
    rc, lines = _run(capsys, "--robot", "default", str(file))
    assert rc == 1
    assert len(lines) == 1
    assert lines[0].startswith(f"{file}: 0/target: ")
    assert f"outside the {arm} arm's workspace" in lines[0] and axis in lines[0]
    # Schema-only validation accepts it; the default is the robot check.
    assert _run(capsys, "--robot", "none", str(file))[0] == 0
    assert _run(capsys, str(file))[0] == 1


def test_robot_default_rejects_grip_beyond_tool(tmp_path, capsys):
    file = _write(
        tmp_path,
        "claws",
        _j({**PAPER, "arm": "left", "target": [0.42, 0.1, 1.15], "grip_width": 0.07}),
    )
    rc, lines = _run(capsys, str(file))
    assert (rc, lines) == (
        1,
        [f"{file}: grip_width: 0.07 is outside the left arm's tool range 0.0..0.06 m"],
    )


def test_base_offset_shifts_the_workspace(tmp_path, capsys):
    file = _write(tmp_path, "paper", _j(PAPER))
    assert _run(capsys, "--base-offset", "0.2", str(file))[0] == 0
    rc, lines = _run(capsys, "--base-offset", "0.8", str(file))
    assert rc == 1 and "base at rail 0.80 m" in lines[0]


def test_bad_base_offset_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--base-offset", "nan", "x.json"])
    assert exc.value.code == 2
    assert "not a finite number" in capsys.readouterr().err


def test_unprintable_input_is_escaped(tmp_path, capsys):
    file = tmp_path / "weird.json"
    file.write_bytes(b'{"arm": "\\ud800", "action": "home"}')
    rc, lines = _run(capsys, "--robot", "none", str(file))
    assert rc == 1 and lines == [
        f"{file}: arm: '\\ud800' is not valid Unicode text (it holds a lone surrogate)"
    ]


def test_installed_command_runs(tmp_path):
    exe = shutil.which("harvest-bt")
    assert exe is not None, "the harvest-bt console script is not installed"
    bad = _write(tmp_path, "bad", _env(PAPER, PAPER, PAPER, _grasp(grip_width=0.2)))
    paper = REPO / "examples" / "commands" / "paper_grasp.json"
    done = subprocess.run(
        [exe, "validate", str(paper), str(bad)], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 1
    assert done.stdout.splitlines() == [
        f"{paper}: ok (1 primitive)",
        f"{bad}: primitives/3/grip_width: 0.2 is greater than the maximum of 0.08",
    ]
    assert "Traceback" not in done.stderr


def test_stdin(monkeypatch, capsys):
    stdin = io.TextIOWrapper(io.BytesIO(_j([PAPER, PAPER])))
    monkeypatch.setattr(sys, "stdin", stdin)
    assert _run(capsys, "-") == (0, ["<stdin>: ok (2 primitives)"])
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"[")))
    rc, lines = _run(capsys, "-")
    assert rc == 2 and lines[0].startswith("<stdin>: line 1 column 2: invalid JSON")
