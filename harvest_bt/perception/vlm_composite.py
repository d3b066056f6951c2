"""The multi-image prompt of the paper's Eq. 3: I = [R1 | R2 | R3 | T].

Three reference images, each marked with its known answer, stand left of the target
image; all panels share the target's height and are concatenated horizontally. The
target truss is boxed in every panel so the model knows which truss is meant.
"""

from __future__ import annotations

import base64
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

BOX_COLOUR = (255, 255, 0)
MARK_COLOUR = (0, 160, 255)


@dataclass(frozen=True)
class Reference:
    """A solved example for one question.

    Attributes:
        rgb: The reference image (uint8 HxWx3).
        box: Box of its target truss (u0, v0, u1, v1) in [px].
        answer: Its known answer: ``{"occluded": bool, "ratio": float}`` for
            occlusion, ``{"u": px, "v": px}`` for the point questions.
        source: Where it came from (e.g. ``seed 3, hard, plant0/truss0``).
    """

    rgb: NDArray[np.uint8] = field(repr=False)
    box: tuple[int, int, int, int]
    answer: dict[str, Any]
    source: str = ""


def _mark(img: NDArray[np.uint8], ref: Reference, label: str) -> NDArray[np.uint8]:
    out = np.ascontiguousarray(img.copy())
    u0, v0, u1, v1 = (int(x) for x in ref.box)
    cv2.rectangle(out, (u0, v0), (u1, v1), BOX_COLOUR, 2)
    if "u" in ref.answer and "v" in ref.answer:
        p = (int(round(ref.answer["u"])), int(round(ref.answer["v"])))
        cv2.circle(out, p, 7, MARK_COLOUR, 2)
        cv2.drawMarker(out, p, MARK_COLOUR, cv2.MARKER_CROSS, 14, 2)
    if "occluded" in ref.answer:
        label += " occluded" if ref.answer["occluded"] else " visible"
    cv2.putText(out, label, (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
    return out


def _fit_height(img: NDArray[np.uint8], height: int) -> tuple[NDArray[np.uint8], float]:
    s = height / img.shape[0]
    if s == 1.0:
        return img, 1.0
    w = max(1, int(round(img.shape[1] * s)))
    return cv2.resize(img, (w, height), interpolation=cv2.INTER_AREA), s


@dataclass(frozen=True)
class Composite:
    """The composite image and where the target panel sits in it.

    Attributes:
        image: uint8 HxWx3, the panels side by side.
        target_offset_u: Column of the target panel's left edge in [px].
        target_size: (width, height) of the target panel in [px].
    """

    image: NDArray[np.uint8] = field(repr=False)
    target_offset_u: int
    target_size: tuple[int, int]


def compose(
    target: NDArray[np.uint8], target_box: tuple[int, int, int, int], refs: list[Reference]
) -> Composite:
    """Build Eq. 3's composite: the marked references, then the boxed target.

    Raises:
        ValueError: Not exactly three references.
    """
    if len(refs) != 3:
        raise ValueError(f"compose needs exactly 3 reference images, got {len(refs)}")
    h = target.shape[0]
    panels = []
    for i, r in enumerate(refs):
        img, _ = _fit_height(r.rgb, h)
        s = h / r.rgb.shape[0]
        scaled = Reference(
            img,
            tuple(int(round(x * s)) for x in r.box),  # type: ignore[arg-type]
            {k: (v * s if k in ("u", "v") else v) for k, v in r.answer.items()},
        )
        panels.append(_mark(img, scaled, f"REF {i + 1}"))
    tgt = np.ascontiguousarray(target.copy())
    u0, v0, u1, v1 = (int(x) for x in target_box)
    cv2.rectangle(tgt, (u0, v0), (u1, v1), BOX_COLOUR, 2)
    cv2.putText(tgt, "TARGET", (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
    offset = sum(p.shape[1] for p in panels)
    panels.append(tgt)
    return Composite(np.concatenate(panels, axis=1), offset, (tgt.shape[1], tgt.shape[0]))


def png_data_url(img: NDArray[np.uint8]) -> str:
    """An RGB image as a ``data:image/png;base64,...`` URL."""
    ok, buf = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError("PNG encoding failed")
    return "data:image/png;base64," + base64.b64encode(buf.tobytes()).decode()
