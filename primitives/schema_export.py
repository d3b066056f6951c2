"""JSON Schema (draft 2020-12) of the primitives and of a command file, from the models.

The schemas are shaped for validators in any language: each action's fields sit under
an ``if``/``then`` on ``action`` (not a ``oneOf``), so a validator reports the exact
failing field (``grip_width: 0.2 is greater than the maximum of 0.08``) rather than
"not valid under any of the given schemas". Optional fields are omitted, never null.

What the schema cannot say and only validation checks: a quaternion's unit norm, a
nonzero ``approach``, numbers that overflow to infinity inside ``metadata``, and the
robot's limits (``check_semantics``).

Other parts register their own schema with one line in :data:`SCHEMAS`.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from importlib import import_module
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from primitives.models import ACTIONS, MAX_PRIMITIVES, PRIMITIVE_MODELS, CommandFile

#: Base of every published schema's ``$id``.
SCHEMA_BASE_URL = "https://harvest-bt.dev/schemas/"
DRAFT_2020_12 = "https://json-schema.org/draft/2020-12/schema"


def _drop_null(schema: dict[str, Any]) -> dict[str, Any]:
    """Turn pydantic's ``anyOf: [X, null]`` of an optional field into X (no null)."""
    branches = schema.get("anyOf")
    if branches and {"type": "null"} in branches:
        rest = [b for b in branches if b != {"type": "null"}]
        merged = {k: v for k, v in schema.items() if k not in ("anyOf", "default")}
        if len(rest) == 1:
            inner = dict(rest[0])
            inner.update(merged)
            return inner
        merged["anyOf"] = rest
        return merged
    return schema


def _model_schema(model: type[BaseModel]) -> dict[str, Any]:
    schema = model.model_json_schema(ref_template="#/$defs/{model}", mode="validation")
    schema.pop("$defs", None)
    summary = (model.__doc__ or "").strip().split("\n\n")[0]
    schema["description"] = " ".join(summary.replace("``", "'").split())
    schema["properties"] = {k: _drop_null(v) for k, v in schema["properties"].items()}
    return schema


def _defs() -> dict[str, Any]:
    return {model.__name__: _model_schema(model) for model in PRIMITIVE_MODELS.values()}


def _dispatch() -> dict[str, Any]:
    """The schema of one primitive: ``action`` picks the model by ``if``/``then``."""
    return {
        "title": "Primitive",
        "description": "One motion primitive; 'action' decides which fields it has. "
        "Positions in [m], times in [s], forces in [N], speed a fraction of nominal.",
        "type": "object",
        "required": ["action"],
        "properties": {
            "action": {
                "enum": list(ACTIONS),
                "description": "What the arm does.",
            }
        },
        "allOf": [
            {
                "if": {"properties": {"action": {"const": action}}, "required": ["action"]},
                "then": {"$ref": f"#/$defs/{model.__name__}"},
            }
            for action, model in PRIMITIVE_MODELS.items()
        ],
    }


def primitive_schema() -> dict[str, Any]:
    """Schema of one primitive (``primitive.schema.json``)."""
    return {
        "$schema": DRAFT_2020_12,
        "$id": SCHEMA_BASE_URL + "primitive.schema.json",
        **_dispatch(),
        "$defs": _defs(),
    }


def _envelope() -> dict[str, Any]:
    schema = _model_schema(CommandFile)
    schema["title"] = "Envelope"
    schema["description"] = (
        "Envelope form of a command file: a version, the primitives, an optional "
        "default frame and free metadata."
    )
    primitives = schema["properties"]["primitives"]
    primitives.pop("items", None)
    primitives["items"] = {"$ref": "#/$defs/Primitive"}
    return schema


def command_file_schema() -> dict[str, Any]:
    """Schema of a command file in any of its three forms (``command_file.schema.json``)."""
    defs: dict[str, Any] = {
        "Primitive": _dispatch(),
        "PrimitiveArray": {
            "title": "PrimitiveArray",
            "description": "Array form of a command file: the primitives, in order.",
            "type": "array",
            "items": {"$ref": "#/$defs/Primitive"},
            "minItems": 1,
            "maxItems": MAX_PRIMITIVES,
        },
        "Envelope": _envelope(),
    }
    defs.update(_defs())
    return {
        "$schema": DRAFT_2020_12,
        "$id": SCHEMA_BASE_URL + "command_file.schema.json",
        "title": "CommandFile",
        "description": "A harvest-bt command file: one primitive object, an array of "
        'primitives, or an envelope {"version": "1", "primitives": [...]}. An object '
        "with 'version' or 'primitives' is an envelope; any other object is a primitive.",
        "type": ["object", "array"],
        "if": {"type": "array"},
        "then": {"$ref": "#/$defs/PrimitiveArray"},
        "else": {
            "if": {"anyOf": [{"required": ["version"]}, {"required": ["primitives"]}]},
            "then": {"$ref": "#/$defs/Envelope"},
            "else": {"$ref": "#/$defs/Primitive"},
        },
        "$defs": defs,
    }


#: Every published schema: file name -> function building it. Add one line to publish
#: another (e.g. ``"report.schema.json": report_schema``).
SCHEMAS: dict[str, Callable[[], dict[str, Any]]] = {
    "primitive.schema.json": primitive_schema,
    "command_file.schema.json": command_file_schema,
    "report.schema.json": lambda: import_module("harvest_bt.report").report_schema(),
}


def render(schema: dict[str, Any]) -> str:
    """The text of a schema file: 2-space indented JSON with a final newline."""
    return json.dumps(copy.deepcopy(schema), indent=2, ensure_ascii=False) + "\n"


def render_all() -> dict[str, str]:
    """The text of every registered schema, by file name."""
    return {name: render(build()) for name, build in SCHEMAS.items()}


def write_schemas(out_dir: str | Path) -> list[Path]:
    """Write every registered schema into ``out_dir`` (created if needed).

    Returns:
        The paths written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in render_all().items():
        path = out / name
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written
