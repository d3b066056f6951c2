"""Image encodings that keep recordings small: JPEG colour, reduced millimetre depth.

A 640x480 RGB frame is 900 kB raw and ~30-60 kB as JPEG (quality 75); a float32 depth
frame is 1.2 MB raw and 150 kB as uint16 millimetres at half resolution. Masks are
kept lossless (they are mostly zeros and compress well in the .rrd chunks).
"""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
import rerun as rr
from numpy.typing import NDArray

from primitives.exceptions import RecordingError

#: Largest depth stored in [m]; farther pixels read as "no data" (0).
MAX_DEPTH_M = 60.0


def jpeg(rgb: NDArray[Any], quality: int, where: str) -> rr.EncodedImage:
    """An RGB (HxWx3) or grey (HxW) uint8 image as a JPEG ``EncodedImage``.

    Raises:
        RecordingError: The array is not uint8 HxW or HxWx3 / HxWx4.
    """
    img = np.asarray(rgb)
    if (
        img.dtype != np.uint8
        or img.ndim not in (2, 3)
        or (img.ndim == 3 and img.shape[2] not in (3, 4))
    ):
        raise RecordingError(
            f"{where}: expected a uint8 image of shape (H, W), (H, W, 3) or (H, W, 4), "
            f"got {img.dtype} {img.shape}",
            where=where,
        )
    if img.ndim == 3:
        img = cv2.cvtColor(img[..., :3], cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".jpg", img, [int(cv2.IMWRITE_JPEG_QUALITY), int(quality)])
    if not ok:  # pragma: no cover - OpenCV fails only on broken builds
        raise RecordingError(f"{where}: JPEG encoding failed", where=where)
    return rr.EncodedImage(contents=buf.tobytes(), media_type="image/jpeg")


def depth_mm(depth: NDArray[Any], stride: int, where: str) -> NDArray[np.uint16]:
    """Depth in [m] (HxW float) subsampled by ``stride`` as uint16 millimetres.

    Non-finite, negative and beyond-range values become 0 ("no data").

    Raises:
        RecordingError: The array is not 2-D or stride is below 1.
    """
    d = np.asarray(depth)
    if d.ndim != 2:
        raise RecordingError(f"{where}: expected a depth image (H, W), got shape {d.shape}", where)
    if stride < 1:
        raise RecordingError(f"{where}: depth stride must be >= 1, got {stride}", where)
    d = d[::stride, ::stride].astype(np.float32)
    d = np.where(np.isfinite(d) & (d > 0.0) & (d < MAX_DEPTH_M), d, 0.0)
    return np.round(d * 1000.0).astype(np.uint16)


def segmentation(mask: NDArray[Any], where: str) -> NDArray[np.uint8] | NDArray[np.uint16]:
    """A boolean or integer mask (HxW) as class ids (bool -> 0/1), uint8 where it fits.

    Raises:
        RecordingError: The mask is not 2-D or has negative / float values.
    """
    m = np.asarray(mask)
    if m.ndim != 2:
        raise RecordingError(f"{where}: expected a mask (H, W), got shape {m.shape}", where)
    if m.dtype == np.bool_:
        return m.view(np.uint8)
    if not np.issubdtype(m.dtype, np.integer) or (m.size and int(m.min()) < 0):
        raise RecordingError(
            f"{where}: expected a bool or non-negative integer mask, got {m.dtype}", where
        )
    if m.size and int(m.max()) > np.iinfo(np.uint16).max:
        raise RecordingError(f"{where}: class ids above 65535 cannot be recorded", where)
    return m.astype(np.uint8 if not m.size or int(m.max()) < 256 else np.uint16)


def image_archetype(image: NDArray[Any], quality: int, where: str) -> Any:
    """The archetype that fits an array: JPEG for uint8 colour, segmentation for masks.

    uint8 HxWx3/4 and uint8 HxW become JPEG images; bool or other integer HxW become
    segmentation images; float HxW become depth-like images (``rr.Image`` as is).
    """
    arr = np.asarray(image)
    if arr.dtype == np.uint8:
        return jpeg(arr, quality, where)
    if arr.ndim == 2 and (arr.dtype == np.bool_ or np.issubdtype(arr.dtype, np.integer)):
        return rr.SegmentationImage(segmentation(arr, where))
    if arr.ndim == 2 and np.issubdtype(arr.dtype, np.floating):
        return rr.Image(arr.astype(np.float32))
    raise RecordingError(
        f"{where}: cannot record an image of dtype {arr.dtype} and shape {arr.shape}; "
        "valid: uint8 (H, W[, 3|4]), bool/int (H, W) masks, float (H, W)",
        where=where,
    )
