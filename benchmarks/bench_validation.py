"""Validation speed of a 50-primitive command file (target: under 1 ms with pydantic).

Run: ``python benchmarks/bench_validation.py [--repeats N]``. Prints the median time of
(a) pydantic validation of the decoded JSON, (b) the whole path from bytes (decode with
duplicate-key/depth checks + validation), (c) the semantic checks.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from primitives import RobotProfile, check_semantics, decode_json, validate_data

ACTIONS_CYCLE = [
    {"arm": "right", "action": "move", "target": [0.45, -0.15, 1.20], "approach": [1, 0, 0]},
    {"arm": "right", "action": "grasp", "target": [0.42, -0.10, 1.15], "grip_width": 0.03},
    {"arm": "right", "action": "lift", "offset": [0.0, -0.05, 0.10]},
    {"arm": "left", "action": "move", "target": [0.45, 0.05, 1.10], "orientation": [1, 0, 0, 0]},
    {"arm": "left", "action": "cut_and_grip", "target": [0.54, 0.03, 1.12], "grip_width": 0.005},
    {"arm": "left", "action": "place", "place": "bin"},
    {"arm": "right", "action": "release"},
    {"arm": "left", "action": "home"},
    {"arm": "right", "action": "home", "speed": 0.8},
    {"arm": "left", "action": "lift", "target": [0.40, 0.30, 1.00]},
]


def fifty_primitive_file() -> bytes:
    """A 50-primitive envelope using every action, as bytes."""
    primitives = [dict(ACTIONS_CYCLE[i % len(ACTIONS_CYCLE)], id=f"p{i}") for i in range(50)]
    return json.dumps({"version": "1", "primitives": primitives}).encode()


def median_us(fn, repeats: int) -> float:
    """Median wall time of ``fn()`` [us] over ``repeats`` calls (after a warm-up)."""
    for _ in range(20):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args()
    data = fifty_primitive_file()
    value = decode_json(data)
    command_file, issues = validate_data(value)
    assert command_file is not None and not issues and len(command_file.primitives) == 50
    profile = RobotProfile.default()

    pydantic_us = median_us(lambda: validate_data(value), args.repeats)
    full_us = median_us(lambda: validate_data(decode_json(data)), args.repeats)
    semantic_us = median_us(lambda: check_semantics(command_file, profile), args.repeats)
    print(f"50-primitive file ({len(data)} bytes), median of {args.repeats}:")
    print(f"  pydantic validation (decoded JSON):     {pydantic_us:8.1f} us")
    print(f"  bytes -> validated CommandFile:          {full_us:8.1f} us")
    print(f"  semantic checks (RobotProfile.default): {semantic_us:8.1f} us")
    verdict = "meets" if pydantic_us < 1000 else "MISSES"
    print(f"pydantic validation {pydantic_us / 1000:.3f} ms: {verdict} the 1 ms target")


if __name__ == "__main__":
    main()
