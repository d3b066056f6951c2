"""``harvest-bt validate FILE...``: check command files before anything moves."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from primitives.exceptions import CommandFileError
from primitives.issues import Issue
from primitives.loader import MAX_DEPTH, MAX_FILE_BYTES, decode_json, read_json
from primitives.profile import RobotProfile
from primitives.validation import check_semantics, primitive_paths, shape_of, validate_data

_DESCRIPTION = f"""\
Check JSON command files: a single primitive object, an array of primitives, or an
envelope {{"version": "1", "primitives": [...]}}. Prints 'FILE: ok (N primitives)' or
one 'FILE: json/path: reason' line per problem.

Exit codes: 0 every file is valid; 1 some file is JSON but not a valid command file
(schema or robot limits); 2 some file cannot be read as one JSON value (missing, not
UTF-8, empty, syntax error, duplicate keys, nested more than {MAX_DEPTH} deep, larger
than {MAX_FILE_BYTES // (1024 * 1024)} MiB). A UTF-8 byte-order mark is accepted.
"""


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def register(subparsers: Any) -> None:
    """Add the ``validate`` sub-command."""
    parser = subparsers.add_parser(
        "validate",
        help="check JSON command files (exit 0 valid, 1 invalid, 2 unreadable)",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help="command file ('-': stdin)")
    parser.add_argument(
        "--robot",
        default="default",
        choices=["default", "none"],
        help="robot profile for the semantic checks: every position inside the arm's "
        "workspace box, every grip width inside the arm's tool range, speed under the "
        "cap, known places. 'none' checks the schema only. Default: default.",
    )
    parser.add_argument(
        "--base-offset",
        type=_finite_float,
        default=0.0,
        metavar="M",
        help="rail position of the base along world y [m] for the semantic checks (default 0).",
    )
    parser.set_defaults(func=run)


def _write(line: str) -> None:
    stream = sys.stdout
    encoding = getattr(stream, "encoding", None) or "utf-8"
    stream.write(line.encode(encoding, "backslashreplace").decode(encoding) + "\n")


def check_file(
    name: str, profile: RobotProfile | None, base_offset: float
) -> tuple[int, list[str]]:
    """Validate one file; returns its exit code and the lines to print."""
    try:
        if name == "-":
            data = decode_json(sys.stdin.buffer.read(MAX_FILE_BYTES + 1), "<stdin>")
        else:
            data = read_json(name)
    except CommandFileError as err:
        return err.exit_code, err.lines()
    source = "<stdin>" if name == "-" else name
    command_file, issues = validate_data(data)
    if command_file is not None and profile is not None:
        paths = primitive_paths(shape_of(data), len(command_file.primitives))
        issues = check_semantics(command_file, profile, base_offset, paths=paths)
    if issues:
        return 1, [f"{source}: {issue}" for issue in issues]
    count = len(command_file.primitives) if command_file is not None else 0
    noun = "primitive" if count == 1 else "primitives"
    return 0, [f"{source}: ok ({count} {noun})"]


def run(args: argparse.Namespace) -> int:
    """Validate every file given; the exit code is the worst of theirs."""
    profile = RobotProfile.named(args.robot) if args.robot != "none" else None
    worst = 0
    for name in args.files:
        code, lines = check_file(name, profile, args.base_offset)
        for line in lines:
            _write(line)
        worst = max(worst, code)
    return worst


__all__ = ["Issue", "check_file", "register", "run"]
