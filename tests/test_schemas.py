"""The published JSON Schemas: in sync with the models, valid, and precise."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from harvest_bt.cli.main import main
from primitives.resources import schema_path
from primitives.schema_export import SCHEMA_BASE_URL, SCHEMAS, render_all

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((REPO / "examples" / "commands").glob("*.json"))
PAPER = {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03}


def _validator(name: str) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(json.loads(schema_path(name).read_text()))


@pytest.mark.parametrize("name", list(SCHEMAS))
def test_committed_schema_equals_fresh_generation(name):
    committed = (REPO / "schemas" / name).read_text(encoding="utf-8")
    assert committed == render_all()[name], (
        f"schemas/{name} is stale: run 'harvest-bt schema --out schemas/'"
    )


@pytest.mark.parametrize("name", list(SCHEMAS))
def test_schema_is_valid_2020_12_with_id(name):
    schema = json.loads(schema_path(name).read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"] == SCHEMA_BASE_URL + name


def test_schema_check_command(tmp_path, capsys):
    assert main(["schema", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(SCHEMAS)
    assert main(["schema", "--check", str(tmp_path)]) == 0
    (tmp_path / "primitive.schema.json").write_text("{}")
    capsys.readouterr()
    assert main(["schema", "--check", str(tmp_path)]) == 1
    assert "primitive.schema.json: differs" in capsys.readouterr().out


def test_schema_prints_json(capsys):
    assert main(["schema", "--name", "primitive.schema.json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["$id"].endswith("primitive.schema.json")


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_examples_validate_with_jsonschema(example):
    _validator("command_file.schema.json").validate(json.loads(example.read_text()))


def test_paper_example_validates_against_primitive_schema():
    _validator("primitive.schema.json").validate(PAPER)


@pytest.mark.parametrize(
    ("name", "document", "path"),
    [
        ("primitive.schema.json", {**PAPER, "grip_width": 0.2}, ["grip_width"]),
        ("command_file.schema.json", {**PAPER, "grip_width": 0.2}, ["grip_width"]),
        ("command_file.schema.json", [PAPER, {**PAPER, "grip_width": 0.2}], [1, "grip_width"]),
        (
            "command_file.schema.json",
            {"version": "1", "primitives": [PAPER, PAPER, PAPER, {**PAPER, "grip_width": 0.2}]},
            ["primitives", 3, "grip_width"],
        ),
    ],
)
def test_jsonschema_names_the_failing_field(name, document, path):
    errors = list(_validator(name).iter_errors(document))
    assert len(errors) == 1
    assert list(errors[0].absolute_path) == path
    assert errors[0].message == "0.2 is greater than the maximum of 0.08"


def test_jsonschema_lists_the_valid_actions():
    errors = list(_validator("command_file.schema.json").iter_errors({**PAPER, "action": "jump"}))
    assert [list(e.absolute_path) for e in errors] == [["action"]]
    assert errors[0].message.startswith("'jump' is not one of ['move', 'grasp', 'lift'")


def test_every_field_has_a_description():
    schema = json.loads(schema_path("primitive.schema.json").read_text())
    for model, definition in schema["$defs"].items():
        for field, prop in definition["properties"].items():
            assert prop.get("description"), f"{model}.{field} has no description"


def test_optional_fields_do_not_accept_null():
    validator = _validator("primitive.schema.json")
    assert not validator.is_valid({**PAPER, "force": None})
    assert not validator.is_valid({**PAPER, "id": None})
