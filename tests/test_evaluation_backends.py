"""Real episodes (MuJoCo, mink, rendered images) on the local pool and on Ray.

A few short easy episodes: the colour perceiver (rendering in spawned workers) and the
oracle. The same seeds must give the same per-episode outcomes on both backends: every
report field except wall-clock measurements is compared.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import jsonschema
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
pytest.importorskip("mujoco")

from harvest_bt.evaluation import (  # noqa: E402
    EvalSettings,
    LocalBackend,
    make_plan,
    outcome_view,
    run_evaluation,
)

SCHEMA = json.loads((Path(__file__).parent.parent / "schemas" / "report.schema.json").read_text())
SETTINGS = EvalSettings(perceiver="color", max_sim_time_s=15.0)


def _plan():
    return make_plan(2, ["easy"], ["copick", "oracle"], seed_start=0, settings=SETTINGS)


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    rep = run_evaluation(_plan(), out, LocalBackend(workers=2), progress=False)
    return out, rep


def test_local_pool_runs_real_episodes_on_two_workers(local_run):
    out, rep = local_run
    assert rep.complete and not rep.errors, rep.errors
    lines = (out / "results.jsonl").read_text().splitlines()
    assert len(lines) == 4
    records = [json.loads(line) for line in lines]
    for r in records:
        jsonschema.Draft202012Validator(SCHEMA).validate(r)
        assert r["totals"]["sim_time_s"] > 1.0 and r["primitives"], r["key"]
        assert r["worker"]["pid"] != os.getpid()
    # two worker processes shared the episodes
    assert len({r["worker"]["pid"] for r in records}) == 2
    oracle = [r for r in records if r["method"] == "oracle"]
    assert all(r["perceiver"] == "oracle" and r["upper_bound"] for r in oracle)
    assert all(r["tree"] == "copick" for r in records)
    colour = [r for r in records if r["method"] == "copick"]
    assert all(r["perceiver"] == "color" and not r["upper_bound"] for r in colour)
    for name in ("summary.json", "summary.md", "summary.png"):
        assert (out / name).stat().st_size > 0


def test_ray_gives_the_same_outcomes_as_the_local_pool(local_run, tmp_path):
    pytest.importorskip("ray", reason="Ray is not installed: pip install 'harvest-bt[ray]'")
    from harvest_bt.evaluation import RayBackend

    out, _ = local_run
    rep = run_evaluation(_plan(), tmp_path, RayBackend(workers=2), progress=False)
    assert rep.complete and not rep.errors, rep.errors
    local = {r["key"]: r for r in map(json.loads, (out / "results.jsonl").read_text().splitlines())}
    ray_ = {
        r["key"]: r for r in map(json.loads, (tmp_path / "results.jsonl").read_text().splitlines())
    }
    assert sorted(local) == sorted(ray_)
    for key in local:
        assert outcome_view(ray_[key]) == outcome_view(local[key]), key
    # and not trivially: the episodes differ between seeds
    assert outcome_view(local["easy/copick/0"]) != outcome_view(local["easy/copick/1"])
    assert {r["worker"]["pid"] for r in ray_.values()}.isdisjoint(
        {r["worker"]["pid"] for r in local.values()}
    )


def test_ray_address_with_nothing_listening_fails_fast_and_says_why():
    pytest.importorskip("ray", reason="Ray is not installed: pip install 'harvest-bt[ray]'")
    import socket

    from harvest_bt.evaluation import EvaluationError, RayBackend

    with socket.socket() as s:  # a port that was just free: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(EvaluationError, match=rf"--ray-address 127.0.0.1:{port}: cannot connect"):
        RayBackend(workers=2, address=f"127.0.0.1:{port}")
