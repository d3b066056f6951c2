"""examples/run_commands.py feeds a command file to the executor on the default scene."""

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_run_commands_example_performs_the_lift_and_cut_file():
    """The example file (written for the default scene) runs to the end, every step ok."""
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    proc = subprocess.run(
        [
            sys.executable,
            str(REPO / "examples" / "run_commands.py"),
            str(REPO / "examples" / "commands" / "lift_leaf_and_cut.json"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    results = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    assert [r["action"] for r in results] == [
        "move_base",
        "grasp",
        "lift",
        "cut_and_grip",
        "place",
        "release",
        "home",
        "home",
    ]
    assert all(r["status"] == "succeeded" for r in results), results
