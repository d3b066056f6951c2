"""FaultyPerceiver: injects perception faults around a real perceiver, untouched.

The faults of a :class:`~harvest_bt.faults.plan.FaultPlan` that hit a question:

- ``perceiver_raises``: the question raises ``PerceptionError``;
- ``vlm_not_json`` / ``vlm_wrong_schema`` / ``vlm_timeout``: the question is put to a
  real :class:`~harvest_bt.perception.vlm.VLMPerceiver` (prompt, Eq. 3 composite,
  reply validation with one correction round) whose chat client answers with text
  that is not JSON, with JSON of the wrong schema, or -- for the timeout -- is a real
  :class:`~harvest_bt.perception.vlm_client.ChatClient` posting to a local socket
  that never answers (50 ms timeout). The VLM code turns each into its
  ``PerceptionError``, which the question raises;
- ``point_outside_image``: the answer comes back with its pixel 40 px right of the
  image's edge and its world point back-projected there at the true answer's depth
  (garbage, returned as if valid);
- ``no_depth``: the depth image is blank around the answer's pixel and the pixel is
  back-projected by the real depth lookup, which finds no depth and raises;
- ``nan_point``: the answer's world point is NaN (garbage, returned as if valid).

The simulated time of a question is the observation's ``sim_time``.
"""

from __future__ import annotations

import dataclasses
import socket
from typing import Any

import numpy as np

from harvest_bt.faults.plan import FaultPlan, FaultState
from harvest_bt.perception.errors import PerceptionError

#: Not-JSON reply of the ``vlm_not_json`` fault (a chatty model ignoring the format).
NOT_JSON_REPLY = "Sure! The cut point is just above the first fruit, at about (312, 188)."
#: Wrong-schema replies of the ``vlm_wrong_schema`` fault, per question.
WRONG_SCHEMA_REPLY = {
    "occlusion": '{"hidden": "yes", "ratio": 1.7}',
    "leaf_grasp_point": '{"x": 10, "y": "twenty"}',
    "cut_point": '{"point": [312, 188]}',
}
#: Timeout of the ``vlm_timeout`` fault's client [s].
VLM_TIMEOUT_S = 0.05
#: How far outside the image the ``point_outside_image`` pixel lies [px].
OUTSIDE_MARGIN_PX = 40.0


class _ScriptedChat:
    """A chat client that replies with fixed text (the reply format is not checked)."""

    def __init__(self, content: str) -> None:
        self.content = content

    def complete(self, messages: Any, response_format: Any, question: str) -> Any:
        from harvest_bt.perception.vlm_client import ChatReply

        return ChatReply(self.content, {"choices": []}, 0.0)


class FaultyPerceiver:
    """A perceiver that injects the perceiver faults of a plan.

    Args:
        inner: The real perceiver.
        plan: The fault plan (its executor faults are ignored here).
        state: Shared run-time state (draws and log); a new one when None.
    """

    def __init__(self, inner: Any, plan: FaultPlan, state: FaultState | None = None) -> None:
        self.inner = inner
        self.plan = plan
        self.state = state if state is not None else FaultState(plan)
        self.name = str(getattr(inner, "name", "perceiver"))
        self.upper_bound = bool(getattr(inner, "upper_bound", False))
        self._silent: socket.socket | None = None

    def __getattr__(self, name: str) -> Any:
        return getattr(self.__dict__["inner"], name)

    def close(self) -> None:
        """Close the silent socket of the ``vlm_timeout`` fault, if one was opened."""
        if self._silent is not None:
            self._silent.close()
            self._silent = None

    # ------------------------------------------------------------------ questions
    def find_trusses(self, obs: Any) -> Any:
        """Ripe trusses in view (faults: ``perceiver_raises``)."""
        return self._ask("find_trusses", obs, None)

    def occlusion(self, obs: Any, truss: Any) -> Any:
        """Q1, with the plan's faults."""
        return self._ask("occlusion", obs, truss)

    def leaf_grasp_point(self, obs: Any, truss: Any) -> Any:
        """Q2, with the plan's faults."""
        return self._ask("leaf_grasp_point", obs, truss)

    def cut_point(self, obs: Any, truss: Any) -> Any:
        """Q3, with the plan's faults."""
        return self._ask("cut_point", obs, truss)

    # ------------------------------------------------------------------ injection
    def _ask(self, question: str, obs: Any, truss: Any) -> Any:
        now = float(getattr(obs, "sim_time", 0.0))
        for i, spec in enumerate(self.plan.faults):
            if spec.hits_question(question) and self.state.draw(i, now):
                return self._inject(i, question, obs, truss, now)
        method = getattr(self.inner, question)
        return method(obs) if truss is None else method(obs, truss)

    def _inject(self, i: int, question: str, obs: Any, truss: Any, now: float) -> Any:
        kind = self.plan.faults[i].kind
        site = f"perceiver.{question}"
        if kind == "perceiver_raises":
            self.state.record(i, now, site, "the perceiver raised")
            raise PerceptionError(self.name, question, "injected fault: the perceiver failed")
        if kind.startswith("vlm_"):
            try:
                self._vlm(kind, question, obs, truss)
            except PerceptionError as exc:
                self.state.record(i, now, site, f"VLM: {exc.reason}")
                raise
            raise PerceptionError("vlm", question, f"{kind} was answered")  # pragma: no cover
        answer = getattr(self.inner, question)(obs, truss)
        if kind == "nan_point":
            self.state.record(i, now, site, "world point NaN")
            return dataclasses.replace(answer, point=(float("nan"),) * 3)
        if kind == "point_outside_image":
            k = obs.intrinsics
            depth = obs.world_to_pixel(np.asarray(answer.point, dtype=float))[2]
            u, v = float(k.width) + OUTSIDE_MARGIN_PX, float(answer.pixel[1])
            point = tuple(float(c) for c in obs.pixel_to_world(u, v, depth))
            self.state.record(i, now, site, f"pixel ({u:.0f}, {v:.0f}) outside the image")
            return dataclasses.replace(answer, pixel=(u, v), point=point)
        # no_depth: blank the depth around the pixel; the real lookup must fail.
        from harvest_bt.perception.geometry import backproject

        u, v = (float(c) for c in answer.pixel)
        depth = np.array(obs.depth, copy=True)
        ui, vi, r = int(round(u)), int(round(v)), 20
        depth[max(0, vi - r) : vi + r + 1, max(0, ui - r) : ui + r + 1] = 0.0
        blank = dataclasses.replace(obs, depth=depth)
        try:
            backproject(blank, u, v)
        except PerceptionError as exc:
            self.state.record(i, now, site, f"no depth: {exc.reason}")
            raise PerceptionError(self.name, question, exc.reason) from None
        raise PerceptionError(self.name, question, "no_depth fault found depth")  # pragma: no cover

    def _vlm(self, kind: str, question: str, obs: Any, truss: Any) -> None:
        """Put the question to a real VLMPerceiver whose replies are the fault's."""
        from harvest_bt.perception.vlm import VLMPerceiver
        from harvest_bt.perception.vlm_client import ChatClient, VLMConfig
        from harvest_bt.perception.vlm_composite import Reference

        if kind == "vlm_timeout":
            if self._silent is None:
                # Listens but never accepts: the request waits until the timeout.
                self._silent = socket.create_server(("127.0.0.1", 0), backlog=16)
            port = self._silent.getsockname()[1]
            config = VLMConfig(
                url=f"http://127.0.0.1:{port}/v1", model="fault-injection", timeout_s=VLM_TIMEOUT_S
            )
        else:
            config = VLMConfig(url="http://127.0.0.1:9/v1", model="fault-injection")
        box = tuple(int(c) for c in truss.box)
        answer: dict[str, Any] = (
            {"occluded": True, "ratio": 0.5} if question == "occlusion" else {"u": 10, "v": 10}
        )
        refs = [Reference(obs.rgb, box, answer, f"fault injection {n}") for n in range(3)]
        vlm = VLMPerceiver(config, references=lambda q: refs, helper=self.inner)
        if kind == "vlm_timeout":
            vlm.client = ChatClient(config)
        else:
            text = NOT_JSON_REPLY if kind == "vlm_not_json" else WRONG_SCHEMA_REPLY[question]
            vlm.client = _ScriptedChat(text)  # type: ignore[assignment]
        getattr(vlm, question)(obs, truss)
