"""The malformed and hostile command files of tests/data/malformed, and what they must give.

Each entry: file name -> (bytes, exit code of ``validate``, exit code of ``execute``,
JSON path of the reported issue, a substring of its reason). The files are committed
(``tests/data/malformed``); ``python tests/robustness_corpus.py`` writes them again,
and a test fails when a committed file differs from this table.

Exit codes (``docs``: harvest-bt validate/execute --help): 2 unreadable (not one JSON
value), 1 invalid (schema, robot limits; for ``execute`` also a target inside a rigid
part of the scene). ``validate`` has no scene, so a target inside a plant's stem or
the bin's wall passes it (exit 0) and only ``execute`` rejects it.
"""

from __future__ import annotations

import codecs
import json
from pathlib import Path

CORPUS_DIR = Path(__file__).parent / "data" / "malformed"

PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}
HOME = {"arm": "right", "action": "home"}


def _j(obj: object) -> bytes:
    return json.dumps(obj).encode()


def _grasp(**fields: object) -> bytes:
    return _j({**PAPER, **fields})


def _env(*items: object, **fields: object) -> bytes:
    return _j({"version": "1", "primitives": list(items), **fields})


# name -> (content, validate exit, execute exit, path, reason substring)
CORPUS: dict[str, tuple[bytes, int, int, str, str]] = {
    # ---- truncated and broken syntax (exit 2)
    "truncated_object.json": (
        b'{"arm": "right", "action": "grasp", "target": [0.42',
        2,
        2,
        "",
        "line 1 column 52: invalid JSON",
    ),
    "truncated_array.json": (b'[{"arm": "right", "action": "home"},', 2, 2, "", "invalid JSON"),
    "truncated_envelope.json": (
        b'{"version": "1", "primitives": [{"arm": "left"',
        2,
        2,
        "",
        "invalid JSON",
    ),
    "truncated_string.json": (b'{"arm": "rig', 2, 2, "", "invalid JSON: Unterminated string"),
    "truncated_number.json": (
        b'{"arm": "right", "action": "grasp", "grip_width": 0.',
        2,
        2,
        "",
        "invalid JSON",
    ),
    "only_open_brace.json": (b"{", 2, 2, "", "invalid JSON"),
    "trailing_comma.json": (b'[{"arm": "right", "action": "home"},]', 2, 2, "", "invalid JSON"),
    "single_quotes.json": (b"{'arm': 'right', 'action': 'home'}", 2, 2, "", "invalid JSON"),
    "comment.json": (b'// home\n{"arm": "right", "action": "home"}', 2, 2, "", "line 1 column 1"),
    "unquoted_keys.json": (b'{arm: "right", action: "home"}', 2, 2, "", "invalid JSON"),
    "yaml.json": (b"arm: right\naction: home\n", 2, 2, "", "invalid JSON"),
    "xml.json": (b'<primitive arm="right" action="home"/>', 2, 2, "", "invalid JSON"),
    "python_literal.json": (
        b'{"arm": "right", "action": "home", "wait": True}',
        2,
        2,
        "",
        "invalid JSON",
    ),
    "nul_byte.json": (b'{"arm": "right"\x00, "action": "home"}', 2, 2, "", "invalid JSON"),
    "control_char_in_string.json": (
        b'{"arm": "ri\x01ght", "action": "home"}',
        2,
        2,
        "",
        "Invalid control character",
    ),
    # ---- NaN and infinities as literals (exit 2: not JSON)
    "nan_literal.json": (
        b'{"arm": "right", "action": "grasp", "target": [NaN, 0, 1], "grip_width": 0.03}',
        2,
        2,
        "",
        "NaN is not a JSON number",
    ),
    "infinity_literal.json": (
        b'{"arm": "right", "action": "grasp", "target": [0.42, -0.1, 1.15],'
        b' "grip_width": Infinity}',
        2,
        2,
        "",
        "Infinity is not a JSON",
    ),
    "minus_infinity_literal.json": (
        b'[{"arm": "left", "action": "lift", "offset": [0, 0, -Infinity]}]',
        2,
        2,
        "",
        "-Infinity is not a JSON number",
    ),
    "nan_in_metadata.json": (
        _env(PAPER)[:-1] + b', "metadata": {"note": NaN}}',
        2,
        2,
        "",
        "NaN is not a JSON number",
    ),
    # ---- NaN and infinities as strings (exit 1: not numbers)
    "nan_string_target.json": (
        _grasp(target=["NaN", -0.1, 1.15]),
        1,
        1,
        "target/0",
        "'NaN' is not a number (numbers are not quoted)",
    ),
    "infinity_string_grip.json": (
        _grasp(grip_width="Infinity"),
        1,
        1,
        "grip_width",
        "'Infinity' is not a number",
    ),
    "minus_inf_string_speed.json": (_grasp(speed="-inf"), 1, 1, "speed", "'-inf' is not a number"),
    "nan_string_in_array_form.json": (
        _j([HOME, {**PAPER, "grip_width": "nan"}]),
        1,
        1,
        "1/grip_width",
        "'nan' is not a number",
    ),
    # ---- huge numbers
    "overflow_target.json": (
        b'{"arm": "right", "action": "grasp", "target": [1e400, -0.1, 1.15], "grip_width": 0.03}',
        1,
        1,
        "target/0",
        "not a finite number",
    ),
    "overflow_negative.json": (
        b'{"arm": "right", "action": "grasp", "target": [0.42, -1e999, 1.15], "grip_width": 0.03}',
        1,
        1,
        "target/1",
        "not a finite number",
    ),
    "huge_grip_width.json": (_grasp(grip_width=1e308), 1, 1, "grip_width", "greater than the max"),
    "huge_target.json": (_grasp(target=[1e30, -0.1, 1.15]), 1, 1, "target/0", "greater than"),
    "huge_speed.json": (_grasp(speed=1e300), 1, 1, "speed", "greater than the maximum"),
    "huge_integer.json": (
        b'{"arm": "right", "action": "grasp", "target": ['
        + b"9" * 400
        + b', -0.1, 1.15], "grip_width": 0.03}',
        1,
        1,
        "target/0",
        "is not a number",
    ),
    "integer_over_digit_limit.json": (
        b'{"arm": "right", "action": "grasp", "target": ['
        + b"1" * 5000
        + b', -0.1, 1.15], "grip_width": 0.03}',
        2,
        2,
        "",
        "a number with 5000 digits",
    ),
    # ---- duplicate keys (exit 2)
    "duplicate_arm.json": (
        b'{"arm": "right", "arm": "left", "action": "home"}',
        2,
        2,
        "",
        "duplicate key 'arm'",
    ),
    "duplicate_in_envelope_item.json": (
        b'{"version": "1", "primitives": [{"arm": "right", "action": "home", "action": "grasp"}]}',
        2,
        2,
        "primitives/0",
        "duplicate key 'action'",
    ),
    "duplicate_primitives_key.json": (
        b'{"version": "1", "primitives": [], "primitives": [{"arm": "right", "action": "home"}]}',
        2,
        2,
        "",
        "duplicate key 'primitives'",
    ),
    "duplicate_in_metadata.json": (
        _env(PAPER)[:-1] + b', "metadata": {"a": 1, "a": 2}}',
        2,
        2,
        "metadata",
        "duplicate key 'a'",
    ),
    # ---- several documents in one file (exit 2)
    "two_objects.json": (_j(HOME) + b"\n" + _j(PAPER), 2, 2, "", "more than one JSON value"),
    "two_arrays.json": (b"[][]", 2, 2, "", "more than one JSON value"),
    "json_lines.json": (
        b"\n".join(_j(HOME) for _ in range(3)),
        2,
        2,
        "",
        "more than one JSON value",
    ),
    "text_after.json": (_j(HOME) + b" and then some", 2, 2, "", "more than one JSON value"),
    "concatenated_envelopes.json": (_env(HOME) + _env(PAPER), 2, 2, "", "more than one JSON value"),
    # ---- deep nesting (exit 2)
    "deep_array_100.json": (b"[" * 100 + b"]" * 100, 2, 2, "", "nested more than 64"),
    "deep_metadata_70.json": (
        _env(PAPER)[:-1] + b', "metadata": {"a": ' + b"[" * 70 + b"]" * 70 + b"}}",
        2,
        2,
        "",
        "nested more than 64",
    ),
    "deep_objects_5000.json": (
        b'{"a": ' * 5000 + b"1" + b"}" * 5000,
        2,
        2,
        "",
        "nested more than 64",
    ),
    "deep_unclosed_20000.json": (b"[" * 20000, 2, 2, "", "nested more than 64"),
    # ---- empty, BOM, encodings (exit 2)
    "empty.json": (b"", 2, 2, "", "empty file"),
    "whitespace_only.json": (b"  \n\t \r\n", 2, 2, "", "empty file"),
    "bom_only.json": (codecs.BOM_UTF8, 2, 2, "", "empty file"),
    "bom_utf8_bad_grip.json": (
        codecs.BOM_UTF8 + _grasp(grip_width=0.5),
        1,
        1,
        "grip_width",
        "greater than the maximum",
    ),
    "bom_twice.json": (codecs.BOM_UTF8 * 2 + _j(HOME), 2, 2, "", "invalid JSON"),
    "utf16_le.json": (
        codecs.BOM_UTF16_LE + json.dumps(HOME).encode("utf-16-le"),
        2,
        2,
        "",
        "UTF-16 byte-order mark",
    ),
    "utf16_be.json": (
        codecs.BOM_UTF16_BE + json.dumps(HOME).encode("utf-16-be"),
        2,
        2,
        "",
        "UTF-16 byte-order mark",
    ),
    "utf32.json": (
        codecs.BOM_UTF32_LE + json.dumps(HOME).encode("utf-32-le"),
        2,
        2,
        "",
        "UTF-32 byte-order mark",
    ),
    "latin1_bytes.json": (
        b'{"arm": "right", "action": "home", "id": "caf\xe9"}',
        2,
        2,
        "",
        "not UTF-8: byte 0xe9",
    ),
    "invalid_continuation.json": (
        b'{"arm": "r\xc3\x28ight", "action": "home"}',
        2,
        2,
        "",
        "not UTF-8",
    ),
    "overlong_utf8.json": (
        b'{"arm": "right", "action": "home", "id": "\xc0\xaf"}',
        2,
        2,
        "",
        "not UTF-8: byte 0xc0",
    ),
    "utf8_surrogate_bytes.json": (
        b'{"arm": "right", "action": "home", "id": "\xed\xa0\x80"}',
        2,
        2,
        "",
        "not UTF-8",
    ),
    "random_binary.json": (bytes(range(256)) * 4, 2, 2, "", "not UTF-8"),
    "lone_surrogate_escape.json": (
        b'{"arm": "right", "action": "home", "id": "\\ud800"}',
        1,
        1,
        "id",
        "lone surrogate",
    ),
    # ---- wrong types (exit 1)
    "target_string.json": (_grasp(target="0.42, -0.10, 1.15"), 1, 1, "target", "is not an array"),
    "target_quoted_numbers.json": (
        _grasp(target=["0.42", "-0.10", "1.15"]),
        1,
        1,
        "target/0",
        "numbers are not quoted",
    ),
    "target_two_numbers.json": (_grasp(target=[0.42, -0.10]), 1, 1, "target", "too short"),
    "target_four_numbers.json": (
        _grasp(target=[0.42, -0.10, 1.15, 1.0]),
        1,
        1,
        "target",
        "too long",
    ),
    "target_nested.json": (
        _grasp(target=[[0.42], [-0.10], [1.15]]),
        1,
        1,
        "target/0",
        "is not a number",
    ),
    "target_object.json": (
        _grasp(target={"x": 0.42, "y": -0.1, "z": 1.15}),
        1,
        1,
        "target",
        "is not an array",
    ),
    "grip_width_bool.json": (
        _grasp(grip_width=True),
        1,
        1,
        "grip_width",
        "booleans are not numbers",
    ),
    "grip_width_null.json": (_grasp(grip_width=None), 1, 1, "grip_width", "null is not a number"),
    "arm_number.json": (_grasp(arm=1), 1, 1, "arm", "1 is not one of 'left', 'right'"),
    "action_array.json": (_j({"arm": "right", "action": ["grasp"]}), 1, 1, "action", "is not one"),
    "speed_string.json": (_grasp(speed="fast"), 1, 1, "speed", "'fast' is not a number"),
    "primitives_object.json": (
        _j({"version": "1", "primitives": {"0": PAPER}}),
        1,
        1,
        "primitives",
        "is not an array",
    ),
    "version_two.json": (_env(PAPER, version="2"), 1, 1, "version", "'2' is not one of '1'"),
    "version_number.json": (
        _j({"version": 1, "primitives": [PAPER]}),
        1,
        1,
        "version",
        "1 is not one of '1'",
    ),
    "top_level_string.json": (b'"grasp"', 1, 1, "", "a string is not a command file"),
    "top_level_number.json": (b"42", 1, 1, "", "42 is not a command file"),
    "top_level_null.json": (b"null", 1, 1, "", "null is not a command file"),
    "top_level_true.json": (b"true", 1, 1, "", "true is not a command file"),
    "array_of_strings.json": (_j(["grasp", "lift"]), 1, 1, "0", "is not"),
    "array_of_arrays.json": (_j([[PAPER]]), 1, 1, "0", "is not"),
    "empty_array.json": (b"[]", 1, 1, "", "too short: expected at least 1 item"),
    "empty_envelope.json": (
        _j({"version": "1", "primitives": []}),
        1,
        1,
        "primitives",
        "too short",
    ),
    "empty_object.json": (b"{}", 1, 1, "action", "required field 'action' is missing"),
    # ---- unknown arms, actions and fields (exit 1)
    "unknown_arm.json": (_grasp(arm="middle"), 1, 1, "arm", "'middle' is not one of"),
    "arm_wrong_case.json": (_grasp(arm="Right"), 1, 1, "arm", "'Right' is not one of"),
    "arm_missing.json": (_j({"action": "home"}), 1, 1, "arm", "required field"),
    "unknown_action.json": (_grasp(action="fly"), 1, 1, "action", "'fly' is not one of"),
    "action_missing.json": (
        _j({"arm": "right", "target": [0.42, -0.1, 1.15]}),
        1,
        1,
        "action",
        "required field 'action' is missing",
    ),
    "action_with_code.json": (
        _grasp(action="__import__('os').system('touch /tmp/hbt-pwned')"),
        1,
        1,
        "action",
        "is not one of",
    ),
    "unknown_field.json": (_grasp(torque=10), 1, 1, "torque", "unknown field for action 'grasp'"),
    "typo_field.json": (
        _j({"arm": "right", "action": "grasp", "target": [0.42, -0.1, 1.15], "grip_widht": 0.03}),
        1,
        1,
        "grip_widht",
        "unknown field",
    ),
    "proto_key.json": (_grasp(__proto__={"admin": True}), 1, 1, "__proto__", "unknown field"),
    "ref_key.json": (_j({"$ref": "/etc/passwd"}), 1, 1, "action", "required field 'action'"),
    "cut_with_right_arm.json": (
        _j({"arm": "right", "action": "cut_and_grip", "target": [0.42, -0.10, 1.15]}),
        1,
        1,
        "arm",
        "cut_and_grip needs the cutter-gripper",
    ),
    "grasp_missing_target.json": (
        _j({"arm": "right", "action": "grasp", "grip_width": 0.03}),
        1,
        1,
        "target",
        "required field",
    ),
    # ---- targets inside the robot (outside every workspace box: exit 1 for both)
    "target_inside_torso.json": (
        _grasp(target=[0.02, -0.05, 1.0]),
        1,
        1,
        "target",
        "x 0.020 < 0.150",
    ),
    "target_inside_base.json": (_grasp(target=[0.0, 0.0, 0.13]), 1, 1, "target", "x 0.000 < 0.150"),
    "target_inside_head.json": (
        _grasp(arm="left", target=[0.0, 0.05, 1.60], grip_width=0.02),
        1,
        1,
        "target",
        "x 0.000 < 0.150",
    ),
    "target_inside_torso_base_frame.json": (
        _grasp(frame="base", target=[0.05, 0.0, 1.05]),
        1,
        1,
        "target",
        "x 0.050 < 0.150",
    ),
    # ---- targets inside a plant or the bin (the default scene: only execute knows)
    "target_inside_stem.json": (
        _grasp(target=[0.563, -0.30, 1.10]),
        0,
        1,
        "target",
        "inside a rigid part of the scene: geom 'plant0/stem'",
    ),
    "target_inside_middle_stem.json": (
        _j({"arm": "left", "action": "move", "target": [0.567, 0.0, 1.2]}),
        0,
        1,
        "target",
        "geom 'plant1/stem'",
    ),
    "target_inside_bin_wall.json": (
        _env(HOME, {"arm": "left", "action": "move", "target": [0.52, 0.50, 0.62]}),
        0,
        1,
        "primitives/1/target",
        "geom 'bin/wall_xp'",
    ),
    # ---- grip widths out of range (exit 1)
    "grip_negative.json": (_grasp(grip_width=-0.01), 1, 1, "grip_width", "less than the minimum"),
    "grip_too_wide_hand.json": (_grasp(grip_width=0.2), 1, 1, "grip_width", "greater than the max"),
    "grip_beyond_claws.json": (
        _j(
            {
                "arm": "left",
                "action": "cut_and_grip",
                "target": [0.45, 0.10, 1.15],
                "grip_width": 0.07,
            }
        ),
        1,
        1,
        "grip_width",
        "outside the left arm's tool range 0.0..0.06",
    ),
    "release_grip_too_wide.json": (
        _j([{"arm": "right", "action": "release", "grip_width": 0.5}]),
        1,
        1,
        "0/grip_width",
        "greater than the maximum",
    ),
}


def write_corpus(directory: Path = CORPUS_DIR) -> int:
    """Write every corpus file; returns how many."""
    directory.mkdir(parents=True, exist_ok=True)
    for name, (content, *_rest) in CORPUS.items():
        (directory / name).write_bytes(content)
    return len(CORPUS)


if __name__ == "__main__":
    print(f"wrote {write_corpus()} files to {CORPUS_DIR}")
