"""Resume after a real kill: a run on the local process pool killed with SIGKILL mid-run.

The run uses slow fake episodes (0.15 s each) so it is reliably caught mid-way; its
pool workers must exit with it, and a second run must add exactly the missing
episodes: none lost, none twice.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from evaluation_fakes import fake_episode

from harvest_bt.evaluation import InlineBackend, make_plan, run_evaluation

TESTS = Path(__file__).parent

SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from evaluation_fakes import fake_slow_episode
from harvest_bt.evaluation import LocalBackend, make_plan, run_evaluation

if __name__ == "__main__":
    plan = make_plan(10, ["easy", "hard"], ["copick", "oracle"])
    run_evaluation(plan, sys.argv[1], LocalBackend(2), episode_fn=fake_slow_episode,
                   progress=False)
"""

CALLS: list[str] = []


def counting(spec):
    CALLS.append(spec.key)
    return fake_episode(spec)


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_kill_minus_nine_mid_run_then_resume_loses_and_doubles_nothing(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT.format(tests=str(TESTS)))
    out = tmp_path / "run"
    results = out / "results.jsonl"
    env = dict(os.environ, FAKE_EPISODE_S="0.15")
    proc = subprocess.Popen([sys.executable, str(script), str(out)], env=env)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if results.exists() and len(results.read_bytes().splitlines()) >= 6:
                break
            time.sleep(0.05)
        workers = _children(proc.pid)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    # complete lines only: a kill while writing may leave a partial last line
    complete = results.read_bytes().split(b"\n")[:-1]
    done_before = [json.loads(x)["key"] for x in complete]
    assert 6 <= len(done_before) < 40, "the run was not caught mid-way"
    # the pool's workers exit with their parent (within the 0.5 s watch period)
    assert workers, "no worker processes seen"
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    left = [w for w in workers if _alive(w)]
    for w in left:  # do not leave them behind even if the check fails
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers outlived their parent: {left}"

    plan = make_plan(10, ["easy", "hard"], ["copick", "oracle"])
    CALLS.clear()
    rep = run_evaluation(plan, out, InlineBackend(), counting, progress=False)
    assert rep.complete
    keys = [json.loads(x)["key"] for x in results.read_text().splitlines()]
    assert sorted(keys) == sorted(s.key for s in plan)  # every episode exactly once
    assert rep.resumed == len(done_before) and keys[: len(done_before)] == done_before
    assert set(CALLS).isdisjoint(done_before) and len(CALLS) == 40 - len(done_before)


SCRIPT_REPORT = (
    SCRIPT.replace("    run_evaluation(plan,", "    rep = run_evaluation(plan,")
    + """
    import json
    print(json.dumps({{"interrupted": rep.interrupted, "ran": rep.ran,
                      "records": len(rep.records)}}))
"""
)


def test_ctrl_c_stops_the_run_quickly_and_writes_a_partial_summary(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(SCRIPT_REPORT.format(tests=str(TESTS)))
    out = tmp_path / "run"
    results = out / "results.jsonl"
    env = dict(os.environ, FAKE_EPISODE_S="0.3")
    proc = subprocess.Popen(
        [sys.executable, str(script), str(out)],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's job
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if results.exists() and len(results.read_bytes().splitlines()) >= 4:
                break
            time.sleep(0.05)
        workers = _children(proc.pid)
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the parent and its workers
        stdout, _ = proc.communicate(timeout=20)
        stop_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stdout
    rep = json.loads(stdout.strip().splitlines()[-1])
    assert rep["interrupted"] and 4 <= rep["records"] < 40
    assert stop_s < 5.0, f"took {stop_s:.1f} s to stop"
    keys = [json.loads(x)["key"] for x in results.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == rep["records"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["episodes_done"] == rep["records"] and summary["episodes_planned"] == 40
    time.sleep(0.2)
    left = [w for w in workers if _alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers still running after Ctrl-C: {left}"
