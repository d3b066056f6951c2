"""Replay: a recorded episode re-run from its recorded answers gives the same statuses."""

from __future__ import annotations

import json

import pytest

from harvest_bt.cli.main import main as cli
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.recording import Recorder
from harvest_bt.recording.readback import read_recording
from harvest_bt.recording.replay import ReplayPerceiver, load_inputs


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    folder = tmp_path_factory.mktemp("replay")
    rrd = folder / "run.rrd"
    recorder = Recorder.create(rrd=rrd)
    result = run_episode(MujocoWorld(0, "mixed"), EpisodeConfig(seed=0), recorder=recorder)
    recorder.log_report(result.report)  # so that `replay run.rrd` finds it
    recorder.close()
    report = result.report.write(folder / "run.json")
    return rrd, report, result


def test_every_primitive_of_the_report_is_in_the_recording(recorded):
    rrd, report_path, _ = recorded
    report = json.loads(report_path.read_text())
    got = read_recording(rrd)
    assert report["primitives"], "the episode sent no primitive"
    for arm in ("left", "right"):
        logged = [(r.tick, r.value) for r in got.texts(f"primitives/{arm}")]
        wanted = [
            (p["tick"], json.dumps(p["json"], sort_keys=True))
            for p in report["primitives"]
            if p["json"]["arm"] == arm
        ]
        assert logged == wanted
    assert len(got.texts("perception/occlusion")) == sum(
        d["question"] == "occlusion" for d in report["decisions"]
    )
    assert any(p.startswith("/tree/status/") for p in got.entity_paths)
    assert "/camera/image/rgb" in got.entity_paths


def test_replay_of_a_deterministic_run_has_no_difference(recorded, capsys):
    rrd, _, original = recorded
    assert cli(["replay", str(rrd)]) == 0
    out = capsys.readouterr().out
    assert f"replayed {original.report.totals.ticks} ticks: 0 differences" in out
    assert "not compared" not in out  # statuses were compared (the .rrd has them)


def test_replay_lists_where_a_changed_answer_leads_elsewhere(recorded, tmp_path, capsys):
    rrd, report_path, _ = recorded
    report = json.loads(report_path.read_text())
    for d in report["decisions"]:
        if d["node"] == "OcclusionCheck" and "occluded" in d["answer"]:
            d["answer"]["occluded"] = not d["answer"]["occluded"]
            d["answer"]["ratio"] = 1.0 - d["answer"]["ratio"]
            flipped = d["tick"]
            break
    else:
        pytest.fail("the run asked OcclusionCheck nothing")
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(report))
    assert cli(["replay", str(tampered), "--rrd", str(rrd)]) == 1
    lines = capsys.readouterr().out.splitlines()
    statuses = [line for line in lines if ": status " in line]
    assert statuses, lines
    first_tick = int(statuses[0].split(":")[0].removeprefix("tick "))
    assert first_tick >= flipped
    assert "differences" in lines[-1] and not lines[-1].endswith(" 0 differences")


def test_replay_perceiver_answers_in_order_and_reraises_errors():
    decisions = [
        {
            "tick": 1,
            "question": "occlusion",
            "answer": {"occluded": True, "ratio": 0.7},
            "latency_ms": 2.0,
        },
        {
            "tick": 2,
            "question": "occlusion",
            "answer": {"error": "color perceiver, occlusion: no peduncle"},
            "latency_ms": 0.0,
        },
        {
            "tick": 3,
            "question": "cut_point",
            "answer": {
                "pixel": [1.0, 2.0],
                "point": [0.5, 0.0, 1.1],
                "axis": None,
                "source": "peduncle",
            },
            "latency_ms": 1.0,
        },
    ]
    p = ReplayPerceiver(decisions, name="color")
    first = p.occlusion(None, None)
    assert (first.occluded, first.ratio, first.latency_ms) == (True, 0.7, 2.0)
    with pytest.raises(PerceptionError, match="color perceiver, occlusion: no peduncle"):
        p.occlusion(None, None)
    cut = p.cut_point(None, None)
    assert cut.point == (0.5, 0.0, 1.1) and cut.source == "peduncle"
    with pytest.raises(PerceptionError, match="no recorded answer left"):
        p.cut_point(None, None)
    assert p.asked == [("occlusion", 1), ("occlusion", 2), ("cut_point", 3), ("cut_point", None)]


def test_replay_needs_a_report(tmp_path):
    from primitives.exceptions import RecordingError

    empty = tmp_path / "empty.rrd"
    with Recorder.create(rrd=empty) as rec:
        rec.log_scalar("x", 1.0)
    with pytest.raises(RecordingError, match="holds no report"):
        load_inputs(empty)
    assert cli(["replay", str(tmp_path / "missing.json")]) == 2
