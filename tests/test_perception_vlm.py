"""VLMPerceiver against a local fake chat-completions server (no network)."""

from __future__ import annotations

import json
import logging
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import cv2
import numpy as np
import pytest

from harvest_bt.perception import (
    Observation,
    PerceptionError,
    TrussRef,
    VLMConfig,
    VLMPerceiver,
)
from harvest_bt.perception.observation import Intrinsics
from harvest_bt.perception.vlm_composite import Reference, compose
from harvest_bt.perception.vlm_schema import answer_schema, response_format

KEY = "sk-test-SECRET-0123456789"


class FakeChatServer:
    """Speaks POST /v1/chat/completions; replies from a script of behaviours."""

    def __init__(self) -> None:
        self.script: list[tuple[str, object]] = []
        self.requests: list[dict] = []
        self.headers: list[dict] = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:  # noqa: N802
                n = int(self.headers["Content-Length"])
                server.requests.append(json.loads(self.rfile.read(n)))
                server.headers.append(dict(self.headers))
                kind, payload = server.script.pop(0) if server.script else ("status", 500)
                if kind == "status":
                    body = json.dumps({"error": {"message": "refused"}}).encode()
                    self.send_response(int(payload))
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(body)))
                    self.end_headers()
                    self.wfile.write(body)
                    return
                if kind == "slow":
                    time.sleep(float(payload))
                    payload = json.dumps({"occluded": True, "ratio": 0.5, "explanation": "late"})
                msg = {"role": "assistant", "content": payload}
                body = json.dumps({"id": "x", "choices": [{"index": 0, "message": msg}]}).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                self.wfile.write(body)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server():
    s = FakeChatServer()
    yield s
    s.close()


def _obs() -> Observation:
    rgb = np.full((120, 160, 3), 60, np.uint8)
    cv2.circle(rgb, (80, 80), 15, (200, 20, 20), -1)
    depth = np.full((120, 160), 0.6, np.float32)
    k = Intrinsics(100.0, 100.0, 80.0, 60.0, 160, 120)
    return Observation(rgb, depth, k, np.eye(4))


def _refs(question: str) -> list[Reference]:
    img = np.zeros((60, 80, 3), np.uint8)
    ans = {"occluded": True, "ratio": 0.9} if question == "occlusion" else {"u": 40, "v": 20}
    return [Reference(img, (10, 10, 50, 50), ans, f"synthetic {i}") for i in range(3)]


TRUSS = TrussRef("truss0", (65, 65, 96, 96), (0.0, 0.0, 0.6))


def _perceiver(server: FakeChatServer, timeout_s: float = 5.0) -> VLMPerceiver:
    cfg = VLMConfig(url=server.url, model="fake-vlm", api_key=KEY, timeout_s=timeout_s)
    return VLMPerceiver(cfg, references=_refs)


def _good_point(u: float = 80.0, v: float = 50.0) -> str:
    return json.dumps({"u": u, "v": v, "explanation": "on the peduncle"})


def test_good_reply_occlusion(server, caplog):
    caplog.set_level(logging.DEBUG)
    server.script = [("ok", json.dumps({"occluded": True, "ratio": 0.8, "explanation": "leaf"}))]
    p = _perceiver(server)
    a = p.occlusion(_obs(), TRUSS)
    assert a.occluded is True and a.ratio == pytest.approx(0.8)
    assert a.evidence["attempts"] == 1
    assert a.images["composite"].shape == (120, 4 * 160, 3)
    req = server.requests[0]
    assert req["model"] == "fake-vlm"
    assert req["response_format"]["json_schema"]["schema"] == answer_schema("occlusion")
    content = req["messages"][1]["content"]
    assert content[1]["image_url"]["url"].startswith("data:image/png;base64,")
    assert "TARGET" in content[0]["text"]
    assert server.headers[0]["Authorization"] == f"Bearer {KEY}"
    blob = json.dumps(a.to_json())
    assert KEY not in blob and KEY not in repr(p) and KEY not in repr(p.config)
    assert KEY not in caplog.text


def test_good_reply_cut_point_backprojects(server):
    server.script = [("ok", _good_point(80.0, 60.0))]
    a = _perceiver(server).cut_point(_obs(), TRUSS)
    assert a.pixel == (80.0, 60.0)
    np.testing.assert_allclose(a.point, [0.0, 0.0, 0.6], atol=1e-9)
    assert a.source == "vlm"
    json.dumps(a.to_json())


def test_garbled_then_corrected(server):
    server.script = [("ok", "the leaf is at the top {"), ("ok", _good_point())]
    a = _perceiver(server).leaf_grasp_point(_obs(), TRUSS)
    assert a.pixel == (80.0, 50.0)
    assert a.evidence["attempts"] == 2
    assert len(a.evidence["validation_errors"]) == 1
    second = server.requests[1]["messages"]
    assert second[-2] == {"role": "assistant", "content": "the leaf is at the top {"}
    assert "did not match" in second[-1]["content"]


def test_schema_violation_then_corrected(server):
    bad = json.dumps({"occluded": "maybe", "ratio": 3.0, "explanation": "?"})
    good = json.dumps({"occluded": False, "ratio": 0.0, "explanation": "clear"})
    server.script = [("ok", bad), ("ok", good)]
    a = _perceiver(server).occlusion(_obs(), TRUSS)
    assert a.occluded is False
    assert "ratio" in a.evidence["validation_errors"][0]


def test_garbled_twice_raises(server):
    server.script = [("ok", "nope"), ("ok", "still nope")]
    with pytest.raises(PerceptionError, match="invalid after 2 tries") as e:
        _perceiver(server).cut_point(_obs(), TRUSS)
    assert e.value.question == "cut_point"
    assert len(server.requests) == 2


def test_pixel_outside_target_is_corrected(server):
    server.script = [("ok", _good_point(500.0, 10.0)), ("ok", _good_point(10.0, 10.0))]
    a = _perceiver(server).cut_point(_obs(), TRUSS)
    assert a.pixel == (10.0, 10.0)
    assert "outside" in a.evidence["validation_errors"][0]


def test_slow_reply_times_out(server):
    server.script = [("slow", 1.5)]
    t0 = time.perf_counter()
    with pytest.raises(PerceptionError, match=r"within 0.3 s"):
        _perceiver(server, timeout_s=0.3).occlusion(_obs(), TRUSS)
    assert time.perf_counter() - t0 < 1.4


@pytest.mark.parametrize("status", [401, 429, 500, 503])
def test_http_refusal(server, status):
    server.script = [("status", status)]
    with pytest.raises(PerceptionError, match=f"HTTP {status}") as e:
        _perceiver(server).occlusion(_obs(), TRUSS)
    assert KEY not in str(e.value)


def test_unreachable_server():
    cfg = VLMConfig(url="http://127.0.0.1:9/v1", model="m", api_key=KEY, timeout_s=1.0)
    with pytest.raises(PerceptionError, match="cannot reach|within") as e:
        VLMPerceiver(cfg, references=_refs).occlusion(_obs(), TRUSS)
    assert KEY not in str(e.value)


def test_config_from_env(monkeypatch, server):
    monkeypatch.setenv("HARVEST_BT_VLM_URL", server.url)
    monkeypatch.setenv("HARVEST_BT_VLM_MODEL", "env-model")
    monkeypatch.setenv("HARVEST_BT_VLM_API_KEY", KEY)
    cfg = VLMConfig.from_env()
    assert cfg.model == "env-model" and cfg.api_key == KEY and KEY not in repr(cfg)
    assert cfg.endpoint == server.url + "/chat/completions"
    monkeypatch.delenv("HARVEST_BT_VLM_URL")
    with pytest.raises(PerceptionError, match="HARVEST_BT_VLM_URL"):
        VLMConfig.from_env()


def test_config_rejects_bad_values():
    with pytest.raises(ValueError, match="http"):
        VLMConfig(url="ftp://x", model="m")
    with pytest.raises(ValueError, match="timeout_s"):
        VLMConfig(url="http://x", model="m", timeout_s=0)


def test_composite_is_eq3_layout():
    refs = [
        Reference(np.full((60, 80, 3), i * 50, np.uint8), (5, 5, 20, 20), {"u": 10, "v": 10})
        for i in range(3)
    ]
    target = np.zeros((120, 160, 3), np.uint8)
    c = compose(target, (10, 10, 50, 50), refs)
    assert c.image.shape == (120, 3 * 160 + 160, 3)
    assert c.target_offset_u == 480 and c.target_size == (160, 120)
    with pytest.raises(ValueError, match="exactly 3"):
        compose(target, (0, 0, 1, 1), refs[:2])


def test_response_format_is_strict_and_closed():
    for q in ("occlusion", "leaf_grasp_point", "cut_point"):
        f = response_format(q)
        assert f["type"] == "json_schema" and f["json_schema"]["strict"] is True
        assert f["json_schema"]["schema"]["additionalProperties"] is False
    with pytest.raises(ValueError, match="Valid"):
        response_format("colour")
