"""VLMPerceiver: the three questions asked of an OpenAI-compatible vision model.

For each question it builds the paper's prompt and the Eq. 3 composite (three
reference images with marked answers beside the target), asks for JSON matching the
published reply schema (:mod:`harvest_bt.perception.vlm_schema`), validates it with
pydantic, sends the validation errors back once for a correction, and turns pixels
into world points with the depth image (Eq. 6). Finding trusses is delegated to a
helper perceiver (the colour one by default): the VLM answers Q1-Q3 only.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from pydantic import BaseModel, ValidationError

from harvest_bt.perception import vlm_prompts
from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.base import Perceiver
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.geometry import backproject
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import LEAF_BAND, to_hsv
from harvest_bt.perception.vlm_client import ChatClient, VLMConfig
from harvest_bt.perception.vlm_composite import Reference, compose, png_data_url
from harvest_bt.perception.vlm_schema import REPLY_MODELS, response_format

ReferenceSource = Mapping[str, Sequence[Reference]] | Callable[[str], Sequence[Reference]]


class VLMPerceiver:
    """Perceiver backed by a chat-completions vision model.

    Args:
        config: Endpoint, model, key, timeout; from the environment when None
            (``HARVEST_BT_VLM_URL``, ``HARVEST_BT_VLM_MODEL``, ``HARVEST_BT_VLM_API_KEY``).
        references: Three solved references per question, as a mapping or a callable
            ``question -> references``; by default built (and cached) from generated
            scenes marked from ground truth.
        helper: Perceiver used for ``find_trusses``; the colour perceiver by default.
        max_corrections: How many times validation errors are sent back (paper: once).
    """

    name = "vlm"
    upper_bound = False

    def __init__(
        self,
        config: VLMConfig | None = None,
        references: ReferenceSource | None = None,
        helper: Perceiver | None = None,
        max_corrections: int = 1,
    ) -> None:
        if max_corrections < 0:
            raise ValueError(f"max_corrections must be >= 0, got {max_corrections}")
        self.config = config if config is not None else VLMConfig.from_env()
        self.client = ChatClient(self.config)
        self._references = references
        self._helper = helper
        self.max_corrections = max_corrections

    def __repr__(self) -> str:
        return f"VLMPerceiver(endpoint={self.config.endpoint!r}, model={self.config.model!r})"

    @property
    def helper(self) -> Perceiver:
        """The perceiver that finds trusses."""
        if self._helper is None:
            from harvest_bt.perception.color import ColorPerceiver

            self._helper = ColorPerceiver()
        return self._helper

    def references(self, question: str) -> list[Reference]:
        """The three references for a question.

        Raises:
            PerceptionError: Fewer than three references are available.
        """
        src = self._references
        if src is None:
            from harvest_bt.perception.vlm_references import scene_references

            refs = list(scene_references(question))
        elif callable(src):
            refs = list(src(question))
        else:
            refs = list(src.get(question, ()))
        if len(refs) < 3:
            raise PerceptionError("vlm", question, f"needs 3 reference images, has {len(refs)}")
        return refs[:3]

    # -- the exchange ---------------------------------------------------------------

    def ask(
        self, obs: Observation, truss: TrussRef, question: str
    ) -> tuple[BaseModel, dict[str, Any], dict[str, Any]]:
        """Ask one question about a truss; validated reply, evidence and images.

        Raises:
            PerceptionError: HTTP/timeout failure, or a reply still invalid after the
                allowed corrections.
        """
        t0 = time.perf_counter()
        comp = compose(obs.rgb, truss.box, self.references(question))
        size = comp.target_size
        text = vlm_prompts.user_text(question, truss.box, size)
        msgs = vlm_prompts.messages(question, text, png_data_url(comp.image))
        model = REPLY_MODELS[question]
        fmt = response_format(question)
        raw_replies: list[str] = []
        errors: list[str] = []
        for attempt in range(self.max_corrections + 1):
            reply = self.client.complete(msgs, fmt, question)
            raw_replies.append(reply.content)
            try:
                parsed = model.model_validate_json(reply.content)
            except ValidationError as e:
                err = "; ".join(
                    f"{'.'.join(str(p) for p in x['loc']) or '(root)'}: {x['msg']}"
                    for x in e.errors(include_url=False)
                )
                errors.append(err)
                if attempt < self.max_corrections:
                    msgs = [*msgs, {"role": "assistant", "content": reply.content}]
                    msgs.append(vlm_prompts.correction(err))
                continue
            if "u" in model.model_fields and not (
                parsed.u < size[0] and parsed.v < size[1]  # type: ignore[attr-defined]
            ):
                err = f"pixel ({parsed.u}, {parsed.v}) outside the {size[0]}x{size[1]} target"  # type: ignore[attr-defined]
                errors.append(err)
                if attempt < self.max_corrections:
                    msgs = [*msgs, {"role": "assistant", "content": reply.content}]
                    msgs.append(vlm_prompts.correction(err))
                continue
            evidence = {
                "perceiver": self.name,
                "model": self.config.model,
                "question": question,
                "prompt": text,
                "raw_replies": raw_replies,
                "validation_errors": errors,
                "parsed": json.loads(parsed.model_dump_json()),
                "attempts": attempt + 1,
                "references": [r.source for r in self.references(question)],
                "vlm_latency_ms": (time.perf_counter() - t0) * 1e3,
            }
            return parsed, evidence, {"composite": comp.image}
        raise PerceptionError(
            "vlm",
            question,
            f"reply invalid after {self.max_corrections + 1} tries: {errors[-1]}",
        )

    # -- the protocol ---------------------------------------------------------------

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        """Delegated to the helper perceiver (the VLM answers Q1-Q3)."""
        ans = self.helper.find_trusses(obs)
        ev = dict(ans.evidence)
        ev["delegate"] = self.helper.name
        ev["perceiver"] = self.name
        return TrussesAnswer(
            trusses=ans.trusses, latency_ms=ans.latency_ms, evidence=ev, images=ans.images
        )

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        """Q1 asked of the VLM."""
        t0 = time.perf_counter()
        parsed, ev, img = self.ask(obs, truss, "occlusion")
        return OcclusionAnswer(
            occluded=bool(parsed.occluded),  # type: ignore[attr-defined]
            ratio=float(parsed.ratio),  # type: ignore[attr-defined]
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images=img,
        )

    def _point(self, obs: Observation, truss: TrussRef, question: str) -> tuple[Any, ...]:
        t0 = time.perf_counter()
        parsed, ev, img = self.ask(obs, truss, question)
        u, v = float(parsed.u), float(parsed.v)  # type: ignore[attr-defined]
        mask = None
        if question == "leaf_grasp_point":
            leaf = LEAF_BAND.mask(to_hsv(obs.rgb))
            if leaf[int(v), int(u)]:
                mask = leaf
        try:
            p = backproject(obs, u, v, half=2, mask=mask)
        except PerceptionError as e:
            raise PerceptionError("vlm", question, e.reason) from None
        return (u, v), tuple(float(x) for x in p), ev, img, (time.perf_counter() - t0) * 1e3

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        """Q2 asked of the VLM; the pixel back-projected with the leaf's depth."""
        pix, p, ev, img, ms = self._point(obs, truss, "leaf_grasp_point")
        return PointAnswer(pixel=pix, point=p, latency_ms=ms, evidence=ev, images=img)

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3 asked of the VLM; the pixel back-projected with the depth image."""
        pix, p, ev, img, ms = self._point(obs, truss, "cut_point")
        return CutPointAnswer(
            pixel=pix, point=p, axis=None, source="vlm", latency_ms=ms, evidence=ev, images=img
        )
