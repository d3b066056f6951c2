"""``summary.png``: success by difficulty and method, with 95 % Wilson intervals.

Drawn with OpenCV (a dependency already), so no plotting library is needed: one group
of bars per difficulty, one bar per method, the interval as a whisker, the rate and
the number of trusses written over each bar.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

from harvest_bt.evaluation.errors import EvaluationError

#: Bar colours (BGR), by method order.
PALETTE = [
    (180, 119, 31),
    (14, 127, 255),
    (44, 160, 44),
    (40, 39, 214),
    (189, 103, 148),
    (75, 86, 140),
    (194, 119, 227),
]

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def _text(
    img: np.ndarray,
    s: str,
    org: tuple[int, int],
    scale: float = 0.5,
    color: tuple[int, int, int] = (30, 30, 30),
    centre: bool = False,
) -> None:
    (w, _), _ = cv2.getTextSize(s, _FONT, scale, 1)
    x, y = org
    if centre:
        x -= w // 2
    cv2.putText(img, s, (x, y), _FONT, scale, color, 1, cv2.LINE_AA)


def draw_success(
    rows: list[dict[str, Any]], path: str | Path, size: tuple[int, int] = (960, 540)
) -> np.ndarray:
    """Draw the success plot of summary rows and write it as PNG; returns the image (BGR).

    Args:
        rows: Rows of :func:`harvest_bt.evaluation.summary.summarise`.
        path: PNG path.
        size: Image (width, height) [px].
    """
    width, height = size
    img = np.full((height, width, 3), 255, np.uint8)
    left, right, top, bottom = 70, 20, 50, 110
    x0, x1, y0, y1 = left, width - right, top, height - bottom
    difficulties = list(dict.fromkeys(r["difficulty"] for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    labels = {
        r["method"]: r["method"] + (" (upper bound)" if r.get("upper_bound") else "") for r in rows
    }
    _text(
        img,
        "Harvest success by difficulty and method (95 % Wilson interval)",
        (width // 2, 30),
        0.6,
        centre=True,
    )

    def y_of(v: float) -> int:
        return int(round(y1 - v * (y1 - y0)))

    for tick in range(0, 101, 20):
        y = y_of(tick / 100)
        cv2.line(img, (x0, y), (x1, y), (225, 225, 225), 1)
        _text(img, f"{tick} %", (x0 - 50, y + 5), 0.45)
    cv2.line(img, (x0, y0), (x0, y1), (60, 60, 60), 1)
    cv2.line(img, (x0, y1), (x1, y1), (60, 60, 60), 1)
    if not rows:
        _text(img, "no finished episodes", ((x0 + x1) // 2, (y0 + y1) // 2), 0.7, centre=True)
    else:
        group_w = (x1 - x0) / len(difficulties)
        bar_w = group_w * 0.8 / max(1, len(methods))
        by_key = {(r["difficulty"], r["method"]): r for r in rows}
        for gi, d in enumerate(difficulties):
            gx = x0 + gi * group_w + group_w * 0.1
            _text(img, d, (int(x0 + (gi + 0.5) * group_w), y1 + 22), 0.55, centre=True)
            for mi, m in enumerate(methods):
                r = by_key.get((d, m))
                if r is None or r["success_rate"] is None:
                    continue
                bx0 = int(gx + mi * bar_w + 2)
                bx1 = int(gx + (mi + 1) * bar_w - 2)
                colour = PALETTE[mi % len(PALETTE)]
                # at least 3 px high, so a 0 % bar still shows its colour
                top_y = min(y_of(r["success_rate"]), y1 - 3)
                cv2.rectangle(img, (bx0, top_y), (bx1, y1), colour, -1)
                lo, hi = r["success_ci95"]
                cx = (bx0 + bx1) // 2
                cv2.line(img, (cx, y_of(lo)), (cx, y_of(hi)), (20, 20, 20), 2)
                for v in (lo, hi):
                    cv2.line(img, (cx - 5, y_of(v)), (cx + 5, y_of(v)), (20, 20, 20), 2)
                _text(img, f"{100 * r['success_rate']:.0f}%", (cx, y_of(hi) - 16), 0.4, centre=True)
                _text(img, f"n={r['trusses']}", (cx, y_of(hi) - 4), 0.35, centre=True)
        lx, ly = x0, height - 55
        for mi, m in enumerate(methods):
            colour = PALETTE[mi % len(PALETTE)]
            cv2.rectangle(img, (lx, ly - 10), (lx + 14, ly + 2), colour, -1)
            _text(img, labels[m], (lx + 20, ly), 0.45)
            (w, _), _ = cv2.getTextSize(labels[m], _FONT, 0.45, 1)
            lx += w + 45
            if lx > width - 150:
                lx, ly = x0, ly + 22
    if not cv2.imwrite(str(path), img):
        raise EvaluationError(f"could not write {path}")
    return img
