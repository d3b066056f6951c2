"""A minimal OpenAI-compatible chat-completions client on the standard library.

Configuration comes from the constructor or from the environment:
``HARVEST_BT_VLM_URL`` (base URL such as ``http://host:8000/v1``, or the full
``.../chat/completions`` endpoint), ``HARVEST_BT_VLM_MODEL`` and
``HARVEST_BT_VLM_API_KEY``. The key goes only into the ``Authorization`` header: it is
never logged, never put in evidence, and hidden from ``repr``.
"""

from __future__ import annotations

import json
import logging
import os
import time
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import Any

from harvest_bt.perception.errors import PerceptionError

log = logging.getLogger(__name__)

ENV_URL = "HARVEST_BT_VLM_URL"
ENV_MODEL = "HARVEST_BT_VLM_MODEL"
ENV_KEY = "HARVEST_BT_VLM_API_KEY"


@dataclass(frozen=True)
class VLMConfig:
    """Where and how to ask the VLM.

    Attributes:
        url: Base URL (``.../v1``) or the full chat-completions endpoint.
        model: Model name sent in the request.
        api_key: Bearer key; never shown in repr, logs or evidence.
        timeout_s: Time allowed for one HTTP exchange in [s].
        max_tokens: Reply token cap.
        temperature: Sampling temperature.
    """

    url: str
    model: str
    api_key: str | None = field(default=None, repr=False)
    timeout_s: float = 30.0
    max_tokens: int = 300
    temperature: float = 0.0

    def __post_init__(self) -> None:
        if not self.url.startswith(("http://", "https://")):
            raise ValueError(f"VLMConfig.url must start with http:// or https://, got '{self.url}'")
        if not self.model:
            raise ValueError("VLMConfig.model must not be empty")
        if not self.timeout_s > 0:
            raise ValueError(f"VLMConfig.timeout_s must be > 0 s, got {self.timeout_s}")

    @property
    def endpoint(self) -> str:
        """The chat-completions URL."""
        u = self.url.rstrip("/")
        return u if u.endswith("/chat/completions") else u + "/chat/completions"

    @classmethod
    def from_env(
        cls,
        url: str | None = None,
        model: str | None = None,
        api_key: str | None = None,
        timeout_s: float = 30.0,
    ) -> VLMConfig:
        """Arguments first, then the environment variables.

        Raises:
            PerceptionError: No URL or model anywhere; the message names the variables.
        """
        url = url or os.environ.get(ENV_URL)
        model = model or os.environ.get(ENV_MODEL)
        if not url or not model:
            missing = [n for n, v in ((ENV_URL, url), (ENV_MODEL, model)) if not v]
            raise PerceptionError(
                "vlm", "configure", f"no endpoint configured: set {' and '.join(missing)}"
            )
        key = api_key if api_key is not None else os.environ.get(ENV_KEY)
        return cls(url=url, model=model, api_key=key or None, timeout_s=timeout_s)


@dataclass(frozen=True)
class ChatReply:
    """One chat-completions exchange.

    Attributes:
        content: The assistant message text.
        raw: The whole decoded response body.
        latency_ms: Wall time of the exchange in [ms].
    """

    content: str
    raw: dict[str, Any]
    latency_ms: float


class ChatClient:
    """Posts chat-completions requests; errors become :class:`PerceptionError`."""

    def __init__(self, config: VLMConfig) -> None:
        self.config = config

    def __repr__(self) -> str:
        return f"ChatClient(endpoint={self.config.endpoint!r}, model={self.config.model!r})"

    def complete(
        self,
        messages: list[dict[str, Any]],
        response_format: dict[str, Any] | None,
        question: str,
    ) -> ChatReply:
        """Send the messages, return the first choice's text.

        Args:
            messages: Chat messages (OpenAI format, images as data URLs).
            response_format: The ``response_format`` field, or None.
            question: For error messages.

        Raises:
            PerceptionError: Timeout, HTTP error status, unreachable server, or a body
                that is not a chat-completions response.
        """
        cfg = self.config
        body: dict[str, Any] = {
            "model": cfg.model,
            "messages": messages,
            "max_tokens": cfg.max_tokens,
            "temperature": cfg.temperature,
        }
        if response_format is not None:
            body["response_format"] = response_format
        headers = {"Content-Type": "application/json"}
        if cfg.api_key:
            headers["Authorization"] = f"Bearer {cfg.api_key}"
        req = urllib.request.Request(
            cfg.endpoint, data=json.dumps(body).encode(), headers=headers, method="POST"
        )
        log.debug("VLM request to %s model=%s question=%s", cfg.endpoint, cfg.model, question)
        t0 = time.perf_counter()
        try:
            with urllib.request.urlopen(req, timeout=cfg.timeout_s) as resp:
                payload = resp.read()
        except urllib.error.HTTPError as e:
            detail = e.read(300).decode("utf-8", "replace") if e.fp else ""
            raise PerceptionError(
                "vlm", question, f"HTTP {e.code} {e.reason} from {cfg.endpoint}: {detail}"
            ) from None
        except TimeoutError as e:
            raise PerceptionError(
                "vlm", question, f"no reply from {cfg.endpoint} within {cfg.timeout_s} s"
            ) from e
        except urllib.error.URLError as e:
            if isinstance(e.reason, TimeoutError):
                raise PerceptionError(
                    "vlm", question, f"no reply from {cfg.endpoint} within {cfg.timeout_s} s"
                ) from None
            raise PerceptionError(
                "vlm", question, f"cannot reach {cfg.endpoint}: {e.reason}"
            ) from None
        latency = (time.perf_counter() - t0) * 1e3
        try:
            raw = json.loads(payload)
            content = raw["choices"][0]["message"]["content"]
        except (ValueError, KeyError, IndexError, TypeError) as e:
            raise PerceptionError(
                "vlm", question, f"reply from {cfg.endpoint} is not a chat completion ({e})"
            ) from None
        if not isinstance(content, str):
            refusal = raw["choices"][0]["message"].get("refusal")
            raise PerceptionError("vlm", question, f"model gave no text (refusal: {refusal!r})")
        log.debug("VLM reply %d chars in %.0f ms", len(content), latency)
        return ChatReply(content, raw, latency)
