"""SIGINT and SIGTERM during ``demo``, ``execute`` and ``eval`` (real subprocesses).

The process must exit promptly with its documented code (130 after SIGINT, 143
after SIGTERM; ``eval``: 130 for both), leave a readable ``.rrd`` and a report that
is valid JSON marked ``"interrupted": true``; the arms were cancelled (the last
primitive ``cancelled``). An interrupted ``eval`` resumes: the same command finishes
the plan, nothing lost, nothing run twice.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harvest_bt.recording.readback import read_recording

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "commands" / "lift_leaf_and_cut.json"
#: Longest time from the signal to the process's exit [s].
PROMPT_S = 10.0


def _start(tmp_path: Path, *argv: str) -> subprocess.Popen[str]:
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen(
        [sys.executable, "-m", "harvest_bt", *argv],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(path: Path, proc: subprocess.Popen[str], timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while not path.exists() or path.stat().st_size == 0:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.1)


def _wait_for_line(proc: subprocess.Popen[str], needle: str, timeout: float = 60.0) -> str:
    """Read the process's stdout until a line containing ``needle``; the lines read."""
    t0, lines = time.monotonic(), []
    while True:
        line = proc.stdout.readline()
        assert line or proc.poll() is None, "".join(lines) + proc.communicate()[1]
        lines.append(line)
        if needle in line:
            return "".join(lines)
        assert time.monotonic() - t0 < timeout, f"no line with {needle!r}: {''.join(lines)}"


def _interrupt(proc: subprocess.Popen[str], sig: int) -> tuple[int, float, str]:
    t0 = time.monotonic()
    proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    return proc.returncode, time.monotonic() - t0, out + err


CODES = {signal.SIGINT: 130, signal.SIGTERM: 143}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_demo_stops_cleanly(tmp_path, sig):
    rrd, report = tmp_path / "demo.rrd", tmp_path / "demo.json"
    proc = _start(
        tmp_path,
        # The mixed row (three trusses, ~8 s wall idle): still running when the signal
        # comes (a single easy truss now finishes in about 2 s).
        *("demo", "--difficulty", "mixed", "--seed", "0", "--perceiver", "oracle", "--no-noise"),
        *("--rrd", str(rrd), "--report", str(report)),
    )
    _wait_for(rrd, proc)
    time.sleep(1.5)  # into the episode
    rc, took, text = _interrupt(proc, sig)
    assert rc == CODES[sig], text
    assert took < PROMPT_S
    assert "Traceback" not in text
    data = json.loads(report.read_text())
    assert data["interrupted"] is True and data["signal"] == sig.name
    assert data["finished"] is False
    assert all(p["status"] != "running" for p in data["primitives"])
    recording = read_recording(rrd)
    assert any(e.startswith("/primitives/") for e in recording.entity_paths)
    assert any(e.startswith("/world/") for e in recording.entity_paths)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_execute_stops_cleanly(tmp_path, sig):
    rrd, report = tmp_path / "run.rrd", tmp_path / "run.json"
    proc = _start(tmp_path, "execute", str(EXAMPLE), "--rrd", str(rrd), "--report", str(report))
    # The first primitive's result line: early in the file, with 7 of its 8 primitives
    # to go (the whole file runs in ~3 s on an idle machine, and the .rrd may only grow
    # at its first flush, so waiting for the file and then a fixed time is a race).
    first = _wait_for_line(proc, "succeeded")
    rc, took, text = _interrupt(proc, sig)
    text = first + text
    assert rc == CODES[sig], text
    assert took < PROMPT_S
    assert "Traceback" not in text
    data = json.loads(report.read_text())
    assert data["interrupted"] is True and data["signal"] == sig.name
    assert data["primitives"], "something was performed before the signal"
    assert data["primitives"][-1]["status"] in ("cancelled", "succeeded")
    assert data["totals"]["performed"] < data["totals"]["primitives"]
    recording = read_recording(rrd)
    rows = recording.component("metrics/report", "TextDocument:text")
    assert rows, "the report is in the recording too"
    logged = json.loads(rows[-1].value)
    assert logged["interrupted"] is True


def test_eval_sigterm_then_resume(tmp_path):
    out = tmp_path / "run"
    argv = (
        *("eval", "--episodes", "2", "--difficulty", "easy", "--perceiver", "oracle"),
        *("--no-noise", "--workers", "2", "--no-progress", "--max-sim-time", "30"),
        *("--out", str(out)),
    )
    proc = _start(tmp_path, *argv)
    _wait_for(out / "run.json", proc)
    time.sleep(1.0)
    rc, took, text = _interrupt(proc, signal.SIGTERM)
    assert rc == 130, text
    assert took < PROMPT_S
    assert "Traceback" not in text
    summary = json.loads((out / "summary.json").read_text())
    assert isinstance(summary, dict)
    lines = (
        (out / "results.jsonl").read_text().splitlines() if (out / "results.jsonl").exists() else []
    )
    before = [json.loads(ln)["key"] for ln in lines if ln.strip()]
    assert len(before) < 2
    resumed = _start(tmp_path, *argv)
    stdout, stderr = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, stdout + stderr
    keys = [json.loads(ln)["key"] for ln in (out / "results.jsonl").read_text().splitlines()]
    assert len(keys) == 2 and len(set(keys)) == 2
    assert keys[: len(before)] == before
