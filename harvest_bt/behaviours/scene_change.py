"""Did the scene change around a truss between two frames?

The re-evaluation after a leaf lift must not count a failed lift as progress: a hand
that closed on air and "lifted" leaves the image as it was. :func:`image_change`
measures the share of pixels that changed in the region where the cut point hides
(the truss box grown upwards), after a blur that keeps sensor noise out.
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

#: Grey-level change that counts as a changed pixel (0-255 scale, after a 5x5 blur).
PIXEL_THRESHOLD = 18.0


def region_above(
    box: tuple[int, int, int, int], shape: tuple[int, ...]
) -> tuple[int, int, int, int]:
    """The truss box widened by half its width and grown up by 1.5 heights, clipped.

    Args:
        box: Truss box (u0, v0, u1, v1) in [px].
        shape: Image shape (height, width, ...).

    Returns:
        (u0, v0, u1, v1) in [px], u1/v1 exclusive.
    """
    u0, v0, u1, v1 = (int(round(float(c))) for c in box)
    w, h = max(u1 - u0, 1), max(v1 - v0, 1)
    height, width = int(shape[0]), int(shape[1])
    return (
        max(0, u0 - w // 2),
        max(0, v0 - (3 * h) // 2),
        min(width, u1 + w // 2),
        min(height, v1),
    )


def _grey(rgb: NDArray[Any]) -> NDArray[np.float32]:
    g = cv2.cvtColor(np.ascontiguousarray(rgb, dtype=np.uint8), cv2.COLOR_RGB2GRAY)
    return cv2.blur(g.astype(np.float32), (5, 5))


def image_change(
    before: NDArray[Any], after: NDArray[Any], box: tuple[int, int, int, int]
) -> float:
    """Share of pixels in the region above ``box`` whose grey level changed, 0..1.

    Args:
        before: RGB image before the action (uint8, HxWx3).
        after: RGB image after it, same shape.
        box: The truss's image box (u0, v0, u1, v1) in [px].
    """
    if before.shape != after.shape:
        return 1.0
    u0, v0, u1, v1 = region_above(box, before.shape)
    if u1 <= u0 or v1 <= v0:
        return 0.0
    a = _grey(before)[v0:v1, u0:u1]
    b = _grey(after)[v0:v1, u0:u1]
    return float(np.mean(np.abs(a - b) > PIXEL_THRESHOLD))
