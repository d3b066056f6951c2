"""``harvest-bt replay``: re-run a recorded episode from its answers; list differences."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from primitives.exceptions import HarvestBTError

#: Differences printed at most (the count is always printed).
MAX_LISTED = 50


def register(subparsers: Any) -> None:
    """Add the ``replay`` sub-command."""
    p = subparsers.add_parser(
        "replay",
        help="re-run a recorded run from its recorded perceiver answers; list differences",
        description="Rebuild the scene and tree from a report's seed, difficulty and tree, "
        "answer every perception question with the recorded answer, and list where node "
        "statuses (from the recording) and the primitives sent differ from the original "
        "run. Exit 0 when nothing differs, 1 when something does, 2 on error.",
    )
    p.add_argument("run", help="the report JSON, or an .rrd that holds the report")
    p.add_argument("--rrd", default=None, help="recording of the run (for node statuses)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Replay and print the differences."""
    from harvest_bt.recording.replay import load_inputs, replay

    try:
        report, recording = load_inputs(args.run, args.rrd)
        result = replay(report, recording)
    except HarvestBTError as exc:
        print(f"harvest-bt replay: {exc}", file=sys.stderr)
        return 2
    if not result.compared_statuses:
        print("note: no recording given: node statuses not compared (use --rrd)")
    for diff in result.differences[:MAX_LISTED]:
        print(diff)
    n = len(result.differences)
    if n > MAX_LISTED:
        print(f"... and {n - MAX_LISTED} more")
    print(f"replayed {result.ticks} ticks: {n} difference{'s' if n != 1 else ''}")
    return 1 if n else 0
