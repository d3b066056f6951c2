"""Command files are data only; the VLM key never leaves the Authorization header.

- Nothing in a command file is executed or opened: path-like and ``$ref`` values in
  ``metadata`` are never followed (an audit hook records every file ``open`` and
  process start while ``validate`` and the loader run).
- The VLM key, read from ``HARVEST_BT_VLM_API_KEY``, reaches the server (its
  header), and appears nowhere else: not in DEBUG logs, answers, evidence, error
  messages, reprs, the report or the Rerun recording (every byte searched).
"""

from __future__ import annotations

import json
import logging
import os
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.cli.main import main  # noqa: E402
from harvest_bt.perception import PerceptionError, TrussRef, VLMConfig, VLMPerceiver  # noqa: E402
from harvest_bt.perception.vlm_composite import Reference  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from test_perception_vlm import FakeChatServer  # noqa: E402

_EVENTS: list[tuple[str, tuple[object, ...]]] = []
_RECORDING = [False]


def _audit(event: str, args: tuple[object, ...]) -> None:
    if _RECORDING[0] and event in ("open", "subprocess.Popen", "os.system", "os.exec", "os.spawn"):
        _EVENTS.append((event, args))


sys.addaudithook(_audit)


def _opened_during(fn):
    _EVENTS.clear()
    _RECORDING[0] = True
    try:
        result = fn()
    finally:
        _RECORDING[0] = False
    return result, list(_EVENTS)


def test_paths_and_refs_in_a_command_file_are_never_followed(tmp_path, capsys):
    secret = tmp_path / "outside" / "secret.json"
    secret.parent.mkdir()
    secret.write_text('{"arm": "left", "action": "home"}')
    folder = tmp_path / "commands"
    folder.mkdir()
    cmd = folder / "cmd.json"
    cmd.write_text(
        json.dumps(
            {
                "version": "1",
                "primitives": [{"arm": "right", "action": "home"}],
                "metadata": {
                    "$ref": str(secret),
                    "include": "../outside/secret.json",
                    "file": f"file://{secret}",
                    "exec": "__import__('os').system('touch /tmp/hbt-pwned')",
                },
            }
        )
    )
    rc, events = _opened_during(lambda: main(["validate", str(cmd)]))
    assert rc == 0, capsys.readouterr()
    opened = [str(args[0]) for event, args in events if event == "open"]
    # Everything opened under the test's folders is the command file itself (the
    # rest are the CLI's own modules, imported on first use).
    ours = [p for p in opened if str(tmp_path) in str(Path(p).resolve())]
    assert ours and all(Path(p).resolve() == cmd.resolve() for p in ours), ours
    assert not [e for e in events if e[0] != "open"]
    assert not Path("/tmp/hbt-pwned").exists()


def test_a_file_that_is_only_a_ref_is_rejected_without_opening_it(tmp_path, capsys):
    secret = tmp_path / "secret.json"
    secret.write_text('{"arm": "left", "action": "home"}')
    cmd = tmp_path / "ref.json"
    cmd.write_text(json.dumps({"$ref": str(secret)}))
    rc, events = _opened_during(lambda: main(["validate", str(cmd)]))
    assert rc == 1
    assert f"{cmd}: action: required field 'action' is missing" in capsys.readouterr().out
    assert str(secret) not in [str(a[0]) for e, a in events if e == "open"]


KEY = "sk-robustness-7f3a9c1e5b2d4f60-UNIQUE"


def _observation():
    from harvest_bt.scene import generate
    from harvest_bt.scene.sensors import render_observation

    scene = generate(1, "easy")
    return render_observation(scene.model, scene.make_data(), noise=False)


def test_vlm_key_appears_only_in_the_request_header(tmp_path, monkeypatch, caplog):
    from harvest_bt.recording import Recorder

    server = FakeChatServer()
    try:
        monkeypatch.setenv("HARVEST_BT_VLM_URL", server.url)
        monkeypatch.setenv("HARVEST_BT_VLM_MODEL", "fake-vlm")
        monkeypatch.setenv("HARVEST_BT_VLM_API_KEY", KEY)
        obs = _observation()
        box = (250, 80, 350, 200)
        truss = TrussRef("truss0", box, (0.5, 0.0, 1.2))
        refs = {
            q: [Reference(obs.rgb, box, a, f"ref {i}") for i in range(3)]
            for q, a in (
                ("occlusion", {"occluded": False, "ratio": 0.1}),
                ("cut_point", {"u": 300, "v": 120}),
            )
        }
        vlm = VLMPerceiver(VLMConfig.from_env(), references=refs)
        server.script = [
            ("reply", "not json at all"),  # corrected once ...
            ("reply", json.dumps({"occluded": True, "ratio": 0.4, "explanation": "leaf"})),
            ("reply", json.dumps({"u": 300, "v": 120, "explanation": "peduncle"})),
            ("status", 401),
        ]
        rrd = tmp_path / "vlm.rrd"
        recorder = Recorder.create(rrd=rrd)
        answers, errors = [], []
        with caplog.at_level(logging.DEBUG):
            answers.append(vlm.occlusion(obs, truss))
            recorder.log_perception("occlusion", answers[-1], truss.id)
            try:
                answers.append(vlm.cut_point(obs, truss))
                recorder.log_perception("cut_point", answers[-1], truss.id)
            except PerceptionError as exc:  # depth may be missing at that pixel
                errors.append(str(exc))
            with pytest.raises(PerceptionError) as denied:
                vlm.occlusion(obs, truss)
            errors.append(str(denied.value))
        report = {"decisions": [a.to_json() for a in answers], "errors": errors}
        recorder.log_report(report)
        recorder.close()
        (tmp_path / "report.json").write_text(json.dumps(report))
    finally:
        server.close()
    # The key was used ...
    assert all(h.get("Authorization") == f"Bearer {KEY}" for h in server.headers)
    assert len(server.headers) == 4
    # ... and is nowhere else.
    needle = KEY.encode()
    for path in (rrd, tmp_path / "report.json"):
        assert needle not in path.read_bytes(), path
    assert KEY not in caplog.text and caplog.records, "DEBUG logs were written, without the key"
    for text in (*errors, repr(vlm), repr(vlm.config), repr(vlm.client)):
        assert KEY not in text
    for a in answers:
        assert KEY not in json.dumps(a.to_json())
        assert not any(needle in np.ascontiguousarray(img).tobytes() for img in a.images.values())
    assert "HTTP 401" in errors[-1]
