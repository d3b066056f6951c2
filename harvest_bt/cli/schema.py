"""``harvest-bt schema``: print or write the published JSON Schemas."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from primitives.schema_export import SCHEMAS, render_all, write_schemas


def register(subparsers: Any) -> None:
    """Add the ``schema`` sub-command."""
    parser = subparsers.add_parser(
        "schema",
        help="print or write the JSON Schemas (draft 2020-12)",
        description="Print one JSON Schema (draft 2020-12), or write all of them with "
        f"--out DIR. Schemas: {', '.join(SCHEMAS)}.",
    )
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--out", metavar="DIR", help="write every schema file into DIR")
    group.add_argument(
        "--check",
        metavar="DIR",
        help="exit 1 when the schema files in DIR differ from a fresh generation",
    )
    parser.add_argument(
        "--name",
        default="command_file.schema.json",
        choices=list(SCHEMAS),
        help="schema to print (default: command_file.schema.json, which holds every primitive too)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print, write or check the schemas."""
    if args.out:
        for path in write_schemas(args.out):
            print(f"wrote {path}")
        return 0
    if args.check:
        stale = []
        for name, text in render_all().items():
            path = Path(args.check) / name
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(name)
        for name in stale:
            print(
                f"{Path(args.check) / name}: differs from a fresh generation; run "
                f"'harvest-bt schema --out {args.check}'"
            )
        return 1 if stale else 0
    sys.stdout.write(render_all()[args.name])
    return 0
