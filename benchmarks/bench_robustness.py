"""Robustness figures: malformed files, injected faults, interruptions.

Prints a Markdown table (the README's robustness table):

- files tried / rejected cleanly / crashes: every corpus file (tests/data/malformed)
  through ``validate`` and ``execute`` in-process; a crash is any exception escaping
  ``main`` or a wrong exit code; "moved" counts files whose primitives reached
  ``Executor.submit``;
- faults injected / recovered / episodes lost: one easy oracle episode per fault kind
  (leaf slip: the example file's lift); recovered = the episode finished, nothing
  left running, no joint step above the speed bound, the truss has an outcome with a
  reason; lost = the episode raised or hit its time limit; "harvested anyway" counts
  transient faults the tree got past;
- interruptions / recordings and reports intact: SIGINT and SIGTERM to ``demo`` and
  ``execute`` subprocesses (``--signals``, slower).

Usage: ``python benchmarks/bench_robustness.py [--signals] [--seed N]``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def bench_files() -> dict[str, int]:
    """Corpus files through validate and execute."""
    from robustness_corpus import CORPUS, CORPUS_DIR

    from harvest_bt.cli.main import main
    from primitives.executor import executor as executor_module

    submitted: list[object] = []
    real_submit = executor_module.Executor.submit
    executor_module.Executor.submit = lambda ex, p: submitted.append(p) or real_submit(ex, p)
    tried = clean = crashes = moved = 0
    try:
        for name, (_, vcode, ecode, _, _) in CORPUS.items():
            for command, code in (("validate", vcode), ("execute", ecode)):
                tried += 1
                before = len(submitted)
                out = io.StringIO()
                try:
                    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
                        rc = main([command, str(CORPUS_DIR / name)])
                except BaseException as exc:  # noqa: BLE001 - counting crashes is the point
                    crashes += 1
                    print(f"CRASH {command} {name}: {exc!r}", file=sys.stderr)
                    continue
                moved += len(submitted) > before
                if rc == code and (code == 0 or f"{CORPUS_DIR / name}: " in out.getvalue()):
                    clean += rc != 0
                else:
                    crashes += 1
                    print(f"WRONG {command} {name}: exit {rc}, expected {code}", file=sys.stderr)
    finally:
        executor_module.Executor.submit = real_submit
    rejected_expected = sum((v != 0) + (e != 0) for _, v, e, _, _ in CORPUS.values())
    return {
        "files": len(CORPUS),
        "tried": tried,
        "should_reject": rejected_expected,
        "rejected_cleanly": clean,
        "crashes": crashes,
        "moved": moved,
    }


def bench_faults(seed: int) -> tuple[dict[str, int], list[str]]:
    """One easy episode per fault kind (leaf slip on the example file)."""
    from harvest_bt.episode import EpisodeConfig, MujocoWorld
    from harvest_bt.faults import FAULT_KINDS, FaultPlan, run_faulty_episode

    counts = {"injected": 0, "recovered": 0, "lost": 0, "harvested_anyway": 0}
    rows = []
    for kind in FAULT_KINDS:
        if kind == "leaf_slip":
            ok, note = _leaf_slip()
            counts["injected"] += 1
            counts["recovered"] += ok
            rows.append(f"| {kind} | 1 | {'yes' if ok else 'no'} | {note} |")
            continue
        world = MujocoWorld(seed, "easy", noise=False)
        config = EpisodeConfig(seed=seed, difficulty="easy", perceiver="oracle", max_sim_time_s=60)
        try:
            result = run_faulty_episode(world, config, FaultPlan.of(kind, seed=seed))
        except Exception as exc:  # noqa: BLE001 - a lost episode is what is counted
            counts["lost"] += 1
            rows.append(f"| {kind} | ? | lost | {exc!r} |")
            continue
        rep = result.report.to_json()
        n = len(rep["injected_faults"])
        counts["injected"] += n
        truss = rep["trusses"][0]
        ok = (
            result.finished
            and not result.runtime.channel.running()
            and rep["max_joint_step_rad"] < rep["joint_step_bound_rad"]
            and (truss["outcome"] == "harvested" or bool(truss["reason"]))
        )
        counts["recovered"] += n if ok else 0
        counts["lost"] += not result.finished
        counts["harvested_anyway"] += truss["outcome"] == "harvested"
        rows.append(
            f"| {kind} | {n} | {'yes' if ok else 'no'} | {truss['outcome']} "
            f"({truss['reason'] or '-'}), max joint step {rep['max_joint_step_rad']:.4f} "
            f"< {rep['joint_step_bound_rad']:.4f} rad |"
        )
    return counts, rows


def _leaf_slip() -> tuple[bool, str]:
    from harvest_bt.faults import FaultPlan, FaultyExecutor, JointStepMonitor
    from harvest_bt.scene import default_scene
    from primitives.executor import Executor
    from primitives.validation import load_command_file

    scene = default_scene(0)
    real = Executor(scene.model, scene.make_data())
    ex = FaultyExecutor(real, FaultPlan.of("leaf_slip", delay_s=0.2))
    path = ROOT / "examples" / "commands" / "lift_leaf_and_cut.json"
    for p in load_command_file(path).primitives[:3]:
        monitor = JointStepMonitor(real)
        h = ex.submit(p)
        while not ex.poll(h).done:
            ex.step()
            monitor()
    ok = bool(ex.state.log) and real.holds.held_name("right") is None
    ok = ok and monitor.max_step < monitor.bound and ex.poll(h).done
    return ok, f"leaf let go mid-lift, lift {ex.poll(h).status}, step {monitor.max_step:.4f} rad"


def bench_signals() -> dict[str, int]:
    """SIGINT/SIGTERM to demo, execute and eval subprocesses (an eval then resumed)."""
    from harvest_bt.recording.readback import read_recording

    example = ROOT / "examples" / "commands" / "lift_leaf_and_cut.json"
    runs = {
        "demo": ["demo", "--perceiver", "oracle", "--no-noise"],
        "execute": ["execute", str(example)],
    }
    counts = {"interruptions": 0, "exit_ok": 0, "rrd_ok": 0, "report_ok": 0}
    env = {**os.environ, "MUJOCO_GL": "egl"}
    for argv in runs.values():
        for sig in (signal.SIGINT, signal.SIGTERM):
            with tempfile.TemporaryDirectory() as tmp:
                rrd, rep = Path(tmp) / "r.rrd", Path(tmp) / "r.json"
                proc = subprocess.Popen(
                    [sys.executable, "-m", "harvest_bt", *argv, "--rrd", str(rrd)]
                    + ["--report", str(rep)],
                    env=env,
                    cwd=tmp,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
                while not rrd.exists() and proc.poll() is None:
                    time.sleep(0.05)
                time.sleep(0.3)  # running, not finished: these runs take a few seconds
                proc.send_signal(sig)
                rc = proc.wait(timeout=60)
                counts["interruptions"] += 1
                counts["exit_ok"] += rc == 128 + int(sig)
                try:
                    read_recording(rrd)
                    counts["rrd_ok"] += 1
                except Exception:  # noqa: BLE001, S110
                    pass
                try:
                    counts["report_ok"] += json.loads(rep.read_text())["interrupted"] is True
                except (OSError, ValueError, KeyError):
                    pass
    for sig in (signal.SIGINT, signal.SIGTERM):
        ok = _interrupt_eval(sig, env)
        counts["interruptions"] += 1
        counts["eval_interruptions"] = counts.get("eval_interruptions", 0) + 1
        counts["exit_ok"] += ok["exit"]
        counts["report_ok"] += ok["summary"]
        counts["eval_resumed"] = counts.get("eval_resumed", 0) + ok["resumed"]
    return counts


def _interrupt_eval(sig: signal.Signals, env: dict[str, str]) -> dict[str, bool]:
    """Interrupt a 2-episode ``eval`` once it has started, then run it again to the end.

    ``exit``: it stopped with 130; ``summary``: ``summary.json`` is valid JSON;
    ``resumed``: the second run ended 0 with every episode in ``results.jsonl`` once.
    """
    argv = [sys.executable, "-m", "harvest_bt", "eval", "--episodes", "2"]
    argv += ["--difficulty", "easy", "--perceiver", "oracle", "--no-noise", "--workers", "2"]
    argv += ["--no-progress", "--max-sim-time", "30"]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        cmd = [*argv, "--out", str(out)]
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        proc = subprocess.Popen(cmd, env=env, cwd=tmp, **quiet)
        while not (out / "run.json").exists() and proc.poll() is None:
            time.sleep(0.1)
        time.sleep(1.0)
        proc.send_signal(sig)
        rc = proc.wait(timeout=60)
        try:
            summary = isinstance(json.loads((out / "summary.json").read_text()), dict)
        except (OSError, ValueError):
            summary = False
        again = subprocess.run(cmd, env=env, cwd=tmp, timeout=300, check=False, **quiet)
        try:
            lines = (out / "results.jsonl").read_text().splitlines()
            keys = [json.loads(ln)["key"] for ln in lines if ln.strip()]
        except (OSError, ValueError, KeyError):
            keys = []
        resumed = again.returncode == 0 and len(keys) == 2 and len(set(keys)) == 2
    return {"exit": rc == 130, "summary": summary, "resumed": resumed}


def main() -> None:
    """Print the robustness table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--signals", action="store_true", help="also interrupt subprocesses")
    ap.add_argument("--seed", type=int, default=0, help="easy scene of the fault episodes")
    args = ap.parse_args()
    t0 = time.perf_counter()
    f = bench_files()
    faults, rows = bench_faults(args.seed)
    print("| check | figures | goal |")
    print("|---|---|---|")
    print(
        f"| malformed command files ({f['files']} files x validate, execute) | tried "
        f"{f['tried']}, should be rejected {f['should_reject']}, rejected cleanly "
        f"{f['rejected_cleanly']}, crashes {f['crashes']}, moved {f['moved']} | 0 crashes |"
    )
    print(
        f"| injected faults ({len(rows)} kinds, one episode each) | injected "
        f"{faults['injected']}, recovered {faults['recovered']}, episodes lost "
        f"{faults['lost']} (harvested anyway {faults['harvested_anyway']}) | 0 lost |"
    )
    if args.signals:
        s = bench_signals()
        print(
            f"| SIGINT/SIGTERM to demo, execute and eval | interruptions {s['interruptions']}, "
            f"right exit code {s['exit_ok']}, recordings intact {s['rrd_ok']} (of "
            f"{s['interruptions'] - s['eval_interruptions']} with one), reports/summaries intact "
            f"{s['report_ok']}, eval resumed with every episode once "
            f"{s['eval_resumed']} / {s['eval_interruptions']} | all intact |"
        )
    print()
    print("| fault | injected | recovered | what became of the truss |")
    print("|---|---|---|---|")
    print("\n".join(rows))
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
