"""Validation of command files: the schema (pydantic) and the robot's limits.

Every problem becomes an :class:`~primitives.issues.Issue` with a slash-joined JSON
path from the file's root (``grip_width`` for a single primitive, ``3/grip_width`` in
an array, ``primitives/3/grip_width`` in an envelope) and a reason written like the
jsonschema library's (``0.2 is greater than the maximum of 0.08``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, Literal

from pydantic import BaseModel, ValidationError

from primitives.exceptions import InvalidCommandFileError, InvalidPrimitiveError
from primitives.issues import Issue
from primitives.loader import read_json
from primitives.models import (
    ACTIONS,
    PRIMITIVE_MODELS,
    CommandFile,
    MoveBase,
    Place,
    Primitive,
)
from primitives.models.command_file import PRIMITIVE_LIST_ADAPTER
from primitives.models.union import PRIMITIVE_ADAPTER
from primitives.profile import RobotProfile

Shape = Literal["object", "array", "envelope"]

__all__ = [
    "Issue",
    "Shape",
    "check_semantics",
    "command_file_from_data",
    "load_command_file",
    "parse_primitive",
    "primitive_paths",
    "shape_of",
    "validate_data",
]

_ACTION_LIST = ", ".join(repr(a) for a in ACTIONS)
_ENVELOPE_KEYS = ("version", "primitives")


def shape_of(data: Any) -> Shape:
    """Which form of command file ``data`` is meant to be.

    An array is the array form; an object with ``version`` or ``primitives`` is an
    envelope; any other object (and anything else) is read as a single primitive.
    """
    if isinstance(data, list):
        return "array"
    if isinstance(data, dict) and ("version" in data or "primitives" in data):
        return "envelope"
    return "object"


def primitive_paths(shape: Shape, count: int) -> list[str]:
    """JSON path of each primitive of a file of this shape."""
    if shape == "object":
        return [""]
    if shape == "array":
        return [str(i) for i in range(count)]
    return [f"primitives/{i}" for i in range(count)]


def _show(value: Any) -> str:
    """A short, printable rendering of a JSON value for a message."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list | tuple):
        n = len(value)
        return f"an array of {n} item{'s' * (n != 1)}" if n else "[]"
    if isinstance(value, str):
        text = repr(value if len(value) <= 40 else value[:37] + "...")
        return text.encode("ascii", "backslashreplace").decode("ascii")
    return repr(value)


# Length of the fixed-size arrays, by field name (every other one is [x, y, z]).
_TUPLE_SIZES = {"orientation": 4}

_TYPE_NAMES = {
    "float_type": "a number",
    "int_type": "an integer",
    "string_type": "a string",
    "bool_type": "a boolean",
    "dict_type": "an object",
    "model_type": "an object",
    "model_attributes_type": "an object",
    "list_type": "an array",
    "tuple_type": "an array",
}


_ACTION_OF = {model: action for action, model in PRIMITIVE_MODELS.items()}


def _owner(model: type[BaseModel] | None) -> str:
    """What a field belongs to, for a message: ``action 'grasp'`` or the envelope."""
    if model in _ACTION_OF:
        return f"action {_ACTION_OF[model]!r}"
    return "a command file envelope"


def _reason(err: dict[str, Any], model: type[BaseModel] | None) -> str:
    kind = err["type"]
    value = err.get("input")
    ctx = err.get("ctx") or {}
    if kind in _TYPE_NAMES:
        extra = " (booleans are not numbers)" if isinstance(value, bool) else ""
        if kind == "float_type" and isinstance(value, str):
            extra = " (numbers are not quoted)"
        return f"{_show(value)} is not {_TYPE_NAMES[kind]}{extra}"
    if kind == "string_unicode":
        return f"{_show(value)} is not valid Unicode text (it holds a lone surrogate)"
    if kind == "finite_number":
        return f"{_show(value)} is not a finite number (it overflows a 64-bit float)"
    if kind == "less_than_equal":
        return f"{_show(value)} is greater than the maximum of {ctx['le']}"
    if kind == "less_than":
        return f"{_show(value)} is greater than or equal to the exclusive maximum of {ctx['lt']}"
    if kind == "greater_than_equal":
        return f"{_show(value)} is less than the minimum of {ctx['ge']}"
    if kind == "greater_than":
        return f"{_show(value)} is less than or equal to the exclusive minimum of {ctx['gt']}"
    if kind == "literal_error":
        return f"{_show(value)} is not one of {ctx['expected'].replace(' or ', ', ')}"
    if kind == "extra_forbidden":
        fields = ", ".join(model.model_fields) if model is not None else ""
        owner = _owner(model)
        return f"unknown field for {owner}; valid fields: {fields}"
    if kind == "missing":
        if isinstance(err["loc"][-1], int):
            field = next((p for p in reversed(err["loc"]) if isinstance(p, str)), "")
            size = _TUPLE_SIZES.get(field, 3)
            return f"{_show(value)} is too short: expected exactly {size} numbers"
        owner = _owner(model)
        return f"required field for {owner} is missing"
    if kind == "too_long":
        if ctx.get("field_type") == "Tuple":
            return f"{_show(value)} is too long: expected exactly {ctx.get('max_length')} numbers"
        return f"{_show(value)} is too long: expected at most {ctx.get('max_length')} items"
    if kind == "too_short":
        n = ctx.get("min_length")
        return f"{_show(value)} is too short: expected at least {n} item{'s' * (n != 1)}"
    if kind == "string_pattern_mismatch":
        return f"{_show(value)} does not match the pattern {ctx['pattern']}"
    if kind == "union_tag_invalid":
        return f"{_show(ctx.get('tag'))} is not one of {_ACTION_LIST}"
    if kind == "union_tag_not_found":
        return f"required field 'action' is missing; one of {_ACTION_LIST}"
    return str(err["msg"])


def _fields_model(shape: Shape, loc: tuple[Any, ...]) -> tuple[list[Any], type[BaseModel] | None]:
    """Drop pydantic's union tag from ``loc`` and find the model the error is in."""
    path = list(loc)
    if shape == "envelope":
        if len(path) >= 2 and path[0] == "primitives" and isinstance(path[1], int):
            tag_at = 2
        else:
            return path, CommandFile
    elif shape == "array":
        tag_at = 1
    else:
        tag_at = 0
    model = None
    if len(path) > tag_at and path[tag_at] in PRIMITIVE_MODELS:
        model = PRIMITIVE_MODELS[path[tag_at]]
        del path[tag_at]
    return path, model


def _issues_from(error: ValidationError, shape: Shape) -> list[Issue]:
    issues: list[Issue] = []
    for err in error.errors(include_url=False):
        path, model = _fields_model(shape, err["loc"])
        if err["type"] == "missing" and path and isinstance(path[-1], int):
            path.pop()
        if err["type"] in ("union_tag_invalid", "union_tag_not_found"):
            path.append("action")
        issues.append(Issue("/".join(str(p) for p in path), _reason(err, model)))
    # A short array gives one error per missing item: say it once.
    return list(dict.fromkeys(issues))


def validate_data(data: Any) -> tuple[CommandFile | None, list[Issue]]:
    """Validate a decoded JSON value as a command file (any of its three forms).

    Args:
        data: The JSON value (from :func:`primitives.loader.decode_json`).

    Returns:
        The command file (envelope form) and an empty list, or ``None`` and the issues.
    """
    shape = shape_of(data)
    try:
        if shape == "envelope":
            return CommandFile.model_validate(data), []
        if shape == "array":
            items = PRIMITIVE_LIST_ADAPTER.validate_python(data)
        elif isinstance(data, dict):
            items = [PRIMITIVE_ADAPTER.validate_python(data)]
        else:
            kind = "a string" if isinstance(data, str) else _show(data)
            return None, [
                Issue(
                    "",
                    f"{kind} is not a command file: expected a primitive object, an array "
                    f'of primitives or an envelope {{"version": "1", "primitives": [...]}}',
                )
            ]
    except ValidationError as error:
        return None, _issues_from(error, shape)
    return CommandFile.model_construct(version="1", primitives=items), []


def command_file_from_data(data: Any, source: str = "<data>") -> CommandFile:
    """Validate a decoded JSON value as a command file, raising on any issue.

    Raises:
        InvalidCommandFileError: With one issue per problem (exit code 1).
    """
    command_file, issues = validate_data(data)
    if command_file is None:
        raise InvalidCommandFileError(source, issues)
    return command_file


def load_command_file(
    path: str | os.PathLike[str],
    profile: RobotProfile | None = None,
    base_offset: float = 0.0,
) -> CommandFile:
    """Read and validate a command file; with a profile, apply the semantic checks too.

    Args:
        path: The file.
        profile: Robot profile for :func:`check_semantics`; ``None`` skips them.
        base_offset: Rail position of the base [m] for the semantic checks.

    Raises:
        UnreadableCommandFileError: The file cannot be read as one JSON value (exit 2).
        InvalidCommandFileError: The file is not a valid command file (exit 1).
    """
    source = os.fspath(path)
    data = read_json(path)
    command_file = command_file_from_data(data, source)
    if profile is not None:
        paths = primitive_paths(shape_of(data), len(command_file.primitives))
        issues = check_semantics(command_file, profile, base_offset, paths=paths)
        if issues:
            raise InvalidCommandFileError(source, issues)
    return command_file


def parse_primitive(obj: Any) -> Primitive:
    """Validate one primitive given as a dict (or return a primitive model unchanged).

    Raises:
        InvalidPrimitiveError: With one issue per problem, paths from the object.
    """
    if isinstance(obj, tuple(PRIMITIVE_MODELS.values())):
        return obj  # type: ignore[return-value]
    try:
        return PRIMITIVE_ADAPTER.validate_python(obj)
    except ValidationError as error:
        raise InvalidPrimitiveError(_issues_from(error, "object")) from None


def _fmt(v: Sequence[float]) -> str:
    return "[" + ", ".join(f"{c:.3f}" for c in v) + "]"


def _outside(point: Sequence[float], lo: Sequence[float], hi: Sequence[float]) -> list[str]:
    out = []
    for axis, c, a, b in zip("xyz", point, lo, hi, strict=True):
        if c < a:
            out.append(f"{axis} {c:.3f} < {a:.3f}")
        elif c > b:
            out.append(f"{axis} {c:.3f} > {b:.3f}")
    return out


def rail_position_of(p: MoveBase, profile: RobotProfile, base_offset: float = 0.0) -> float:
    """The rail position [m] a ``move_base`` primitive sends the base to.

    With ``rail``, that position; with ``target``, the position that puts the target
    at the centre (in y) of the arm's workspace (``base``-frame targets are relative
    to the base at ``base_offset``).
    """
    if p.rail is not None:
        return float(p.rail)
    if p.target is None:
        raise ValueError("a move_base primitive needs 'target' or 'rail'")
    y = p.target[1] + (base_offset if p.frame == "base" else 0.0)
    return float(y - profile.arm(p.arm).centre_y)


def check_semantics(
    primitives: Sequence[Primitive] | CommandFile,
    profile: RobotProfile,
    base_offset: float = 0.0,
    *,
    paths: Sequence[str] | None = None,
) -> list[Issue]:
    """Check primitives against the robot's limits, before anything moves.

    Checks, per primitive: every position (``target``, a lift's end point, a place's
    position) lies in the arm's workspace box shifted by the base's rail position;
    every ``grip_width`` lies in the arm's tool range; the commanded tool speed is
    within the arm's cap; a ``place`` names a place the profile knows. A ``lift`` by
    ``offset`` is checked from the last position the file sent that arm to (it is not
    checked when that position is unknown, e.g. first in the file or after ``home``).

    Args:
        primitives: Primitives (models, or dicts that are validated first), or a
            command file.
        profile: The robot's limits.
        base_offset: Rail position of the base along world y [m]; ``base``-frame
            positions are checked against the unshifted box.
        paths: JSON path of each primitive for the issues; default ``"i"`` for a
            sequence and ``"primitives/i"`` for a command file.

    Returns:
        The issues found, in file order (empty when all is well).

    Raises:
        InvalidPrimitiveError: A dict in ``primitives`` is not a valid primitive.
    """
    if isinstance(primitives, CommandFile):
        items: Sequence[Primitive] = primitives.primitives
        default_paths = primitive_paths("envelope", len(items))
    else:
        items = [parse_primitive(p) for p in primitives]
        default_paths = primitive_paths("array", len(items))
    where = list(paths) if paths is not None else default_paths
    if len(where) != len(items):
        raise ValueError(f"paths has {len(where)} entries for {len(items)} primitives")
    checker = _SemanticChecker(profile, base_offset)
    for path, primitive in zip(where, items, strict=True):
        checker.check(primitive, path)
    return checker.issues


def _join(base: str, field: str) -> str:
    return f"{base}/{field}" if base else field


class _SemanticChecker:
    """Walks a file's primitives in order, tracking each arm's last known position."""

    def __init__(self, profile: RobotProfile, base_offset: float) -> None:
        self.profile = profile
        self.base_offset = base_offset
        self.issues: list[Issue] = []
        # Last position each arm was sent to, world frame [m]; None when unknown.
        self.last: dict[str, tuple[float, float, float] | None] = {"left": None, "right": None}

    def _shift(self, frame: str) -> float:
        return self.base_offset if frame == "world" else 0.0

    def _reach(self, p: Primitive, point: Sequence[float], path: str, what: str = "") -> None:
        lo, hi = self.profile.arm(p.arm).workspace_at(self._shift(p.frame))
        out = _outside(point, lo, hi)
        if out:
            box = (
                f"the {p.arm} arm's workspace (x {lo[0]:.2f}..{hi[0]:.2f}, y {lo[1]:.2f}.."
                f"{hi[1]:.2f}, z {lo[2]:.2f}..{hi[2]:.2f} m, {p.frame} frame, base at rail "
                f"{self.base_offset:.2f} m)"
            )
            self.issues.append(
                Issue(path, f"{what}{_fmt(point)} is outside {box}: " + ", ".join(out))
            )

    def check(self, p: Primitive, base: str) -> None:
        """Check one primitive whose JSON path is ``base``."""
        arm = self.profile.arm(p.arm)
        if p.action == "move_base":
            self._check_move_base(p, base)
            return
        to_world = self.base_offset - self._shift(p.frame)
        target = getattr(p, "target", None)
        if target is not None:
            self._reach(p, target, _join(base, "target"))
            self.last[p.arm] = (target[0], target[1] + to_world, target[2])
        if p.action == "lift" and p.offset is not None:
            start = self.last[p.arm]
            if start is not None:
                end = (start[0] + p.offset[0], start[1] + p.offset[1], start[2] + p.offset[2])
                self.last[p.arm] = end
                local = (end[0], end[1] - to_world, end[2])
                self._reach(p, local, _join(base, "offset"), "the lift's end point ")
        if p.action == "place":
            self._check_place(p, base)
            self.last[p.arm] = None
        if p.action == "home":
            self.last[p.arm] = None
        if p.action == "cut_and_grip" and p.arm != "left":
            self.issues.append(
                Issue(_join(base, "arm"), "cut_and_grip needs the cutter-gripper: arm 'left'")
            )
        width = getattr(p, "grip_width", None)
        g_lo, g_hi = arm.grip_range
        if width is not None and not g_lo <= width <= g_hi:
            self.issues.append(
                Issue(
                    _join(base, "grip_width"),
                    f"{width} is outside the {p.arm} arm's tool range {g_lo}..{g_hi} m",
                )
            )
        tool_speed = p.speed * arm.nominal_speed_m_s
        if tool_speed > arm.max_tool_speed_m_s + 1e-12:
            self.issues.append(
                Issue(
                    _join(base, "speed"),
                    f"{p.speed} x nominal {arm.nominal_speed_m_s} m/s = {tool_speed:.3f} m/s is "
                    f"above the {p.arm} arm's cap of {arm.max_tool_speed_m_s} m/s",
                )
            )

    def _check_move_base(self, p: MoveBase, base: str) -> None:
        """The rail position must lie in the rail's range; later checks use it."""
        rail = rail_position_of(p, self.profile, self.base_offset)
        lo, hi = self.profile.rail_range
        if not lo <= rail <= hi:
            field = "rail" if p.rail is not None else "target"
            self.issues.append(
                Issue(
                    _join(base, field),
                    f"the base would go to rail {rail:.3f} m, outside the rail's range "
                    f"{lo:.2f}..{hi:.2f} m",
                )
            )
            return
        self.base_offset = rail
        self.last = {"left": None, "right": None}

    def _check_place(self, p: Place, base: str) -> None:
        path = _join(base, "place")
        if p.place not in self.profile.places:
            self.issues.append(
                Issue(
                    path,
                    f"{p.place!r} is not a place of robot profile {self.profile.name!r}; "
                    f"places: {sorted(self.profile.places)}",
                )
            )
            return
        position = self.profile.places[p.place]
        out = _outside(position, *self.profile.arm(p.arm).workspace_at(self.base_offset))
        if out:
            self.issues.append(
                Issue(
                    path,
                    f"{p.place!r} at {_fmt(position)} (world) is outside the {p.arm} arm's "
                    f"workspace with the base at rail {self.base_offset:.2f} m: " + ", ".join(out),
                )
            )
