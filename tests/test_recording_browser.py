"""The web viewer a recorder serves opens in headless Chromium and shows the recording.

Needs Debian's ``chromium`` (``apt-get install -y chromium``); skipped without it. Every
process started (the serving Python, Chromium and its helpers) runs in its own session
and is ended by its PID's process group in a ``finally``.
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium)"
)

SERVE = r"""
import os, sys
os.environ.setdefault("MUJOCO_GL", "egl")
import mujoco
from harvest_bt.recording import Recorder
model = mujoco.MjModel.from_xml_string('''
<mujoco><worldbody>
  <geom name="floor" type="plane" size="1 1 0.1" rgba="0.3 0.3 0.3 1"/>
  <body name="arm" pos="0 0 0.5"><joint type="hinge" axis="0 0 1"/>
    <geom type="capsule" size="0.05 0.3" euler="0 90 0" rgba="0.9 0.6 0.1 1"/></body>
</worldbody></mujoco>''')
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
rec = Recorder.create(serve_web=True, grpc_port=int(sys.argv[1]), web_port=int(sys.argv[2]))
rec.log_model(model, data)
rec.log_primitive("right", {"arm": "right", "action": "grasp", "target": [0.42, -0.1, 1.15],
                            "grip_width": 0.03})
for i in range(20):
    rec.set_time(tick=i, sim_time=0.1 * i)
    rec.log_scalar("tool_error_mm/right", 10.0 / (i + 1))
rec.close(serve_for_s=None)
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _end(proc: subprocess.Popen[bytes]) -> None:
    """End a process started in its own session, and everything it started, by PID."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    proc.wait(timeout=30)


class DevToolsPipe:
    """Chromium's DevTools protocol over ``--remote-debugging-pipe`` (fds 3 and 4)."""

    def __init__(self, args: list[str]) -> None:
        to_chrome_r, self._w = os.pipe()
        self._r, from_chrome_w = os.pipe()

        def wire() -> None:
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)

        self.proc = subprocess.Popen(
            [*args, "--remote-debugging-pipe"],
            preexec_fn=wire,
            pass_fds=(3, 4),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf = b""
        self._id = 0

    def call(
        self,
        method: str,
        params: dict | None = None,
        session: str | None = None,
        timeout: float = 30.0,
    ) -> dict:
        self._id += 1
        msg: dict = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        end = time.monotonic() + timeout
        while True:
            while b"\0" in self._buf:
                raw, self._buf = self._buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self._id:
                    if "error" in reply:
                        raise RuntimeError(f"{method}: {reply['error']}")
                    return reply["result"]
            left = end - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no DevTools reply to {method} in {timeout} s")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe")
                self._buf += chunk

    def close(self) -> None:
        _end(self.proc)
        os.close(self._w)
        os.close(self._r)


def _read_url(proc: subprocess.Popen[bytes], timeout: float) -> str:
    assert proc.stdout is not None
    end = time.monotonic() + timeout
    seen = b""
    while time.monotonic() < end:
        ready, _, _ = select.select([proc.stdout], [], [], 0.5)
        if ready:
            line = proc.stdout.readline()
            seen += line
            if line.startswith(b"Rerun web viewer: "):
                return line.split(b": ", 1)[1].strip().decode()
        if proc.poll() is not None:
            break
    raise AssertionError(f"the recorder printed no web-viewer URL; output: {seen!r}")


def test_served_web_viewer_loads_in_headless_chromium(tmp_path: Path) -> None:
    grpc_port, web_port = _free_port(), _free_port()
    server = subprocess.Popen(
        [sys.executable, "-c", SERVE, str(grpc_port), str(web_port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    chrome: DevToolsPipe | None = None
    try:
        url = _read_url(server, timeout=60)
        assert url.startswith(f"http://127.0.0.1:{web_port}/?url=rerun%2Bhttp")
        chrome = DevToolsPipe(
            [
                str(CHROMIUM),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={tmp_path / 'chrome'}",
                "--window-size=1280,800",
                "about:blank",
            ]
        )
        target = chrome.call("Target.createTarget", {"url": url})
        session = chrome.call(
            "Target.attachToTarget", {"targetId": target["targetId"], "flatten": True}
        )["sessionId"]
        probe = (
            "[document.querySelectorAll('canvas').length,"
            " document.body ? document.body.innerText : '']"
        )
        state: list = [0, "not evaluated"]
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            time.sleep(1.0)
            state = chrome.call(
                "Runtime.evaluate", {"expression": probe, "returnByValue": True}, session=session
            )["result"].get("value", [0, ""])
            if state[0] >= 1 and "Loading" not in state[1]:
                break
        assert state[0] >= 1 and "Loading" not in state[1], f"viewer never loaded: {state}"
        time.sleep(4.0)  # let it connect to the gRPC server and draw the recording
        shot = chrome.call("Page.captureScreenshot", {"format": "png"}, session=session)
        png = base64.b64decode(shot["data"])
        (tmp_path / "viewer.png").write_bytes(png)
        image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
        assert image is not None and image.shape[1] == 1280 and image.shape[0] >= 600
        grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        colours = len(np.unique(image.reshape(-1, 3), axis=0))
        # A loaded viewer draws panels, text and the scene: far from a blank or
        # "Loading..." page (measured: std 5.9 and 324 colours while loading; std 55
        # and ~1200 colours once the recording is drawn).
        assert grey.std() > 20.0, f"screenshot looks blank (std {grey.std():.1f})"
        assert colours > 700, f"screenshot has only {colours} colours"
        assert server.poll() is None, "the recorder stopped serving"
    finally:
        if chrome is not None:
            chrome.close()
        _end(server)
