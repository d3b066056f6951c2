"""Colour segmentation in HSV, morphology and connected components.

Hues are on OpenCV's 0-180 scale (degrees / 2). The leaf rule is the paper's: hue 35
to 85 degrees (17 to 42), S > 40, V > 40.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

Mask = NDArray[np.bool_]


@dataclass(frozen=True)
class HueBand:
    """An HSV band; hue may wrap (lo > hi means hue >= lo or hue <= hi).

    Attributes:
        hue_lo: Lowest hue, OpenCV scale 0-180.
        hue_hi: Highest hue, OpenCV scale 0-180.
        s_min: Saturation must exceed this (0-255).
        v_min: Value must exceed this (0-255).
        s_max: Saturation must not exceed this (0-255).
        v_max: Value must not exceed this (0-255).
    """

    hue_lo: int
    hue_hi: int
    s_min: int = 40
    v_min: int = 40
    s_max: int = 255
    v_max: int = 255

    def __post_init__(self) -> None:
        for name in ("hue_lo", "hue_hi"):
            value = getattr(self, name)
            if not 0 <= value <= 180:
                raise ValueError(f"HueBand.{name} must be in [0, 180] (OpenCV scale), got {value}")

    def mask(self, hsv: NDArray[np.uint8]) -> Mask:
        """Pixels of an HSV image inside the band (OpenCV ``inRange``, inclusive bounds)."""
        hsv = np.ascontiguousarray(hsv)
        lo_sv = (min(255, self.s_min + 1), min(255, self.v_min + 1))
        hi_sv = (self.s_max, self.v_max)
        if self.hue_lo <= self.hue_hi:
            m = cv2.inRange(hsv, (self.hue_lo, *lo_sv), (self.hue_hi, *hi_sv))
        else:
            m = cv2.inRange(hsv, (self.hue_lo, *lo_sv), (180, *hi_sv))
            m |= cv2.inRange(hsv, (0, *lo_sv), (self.hue_hi, *hi_sv))
        return m > 0

    def to_json(self) -> dict[str, int]:
        """The band as a dict."""
        return {
            "hue_lo": self.hue_lo,
            "hue_hi": self.hue_hi,
            "s_min": self.s_min,
            "v_min": self.v_min,
            "s_max": self.s_max,
            "v_max": self.v_max,
        }


class BandTable:
    """Lookup tables that give up to eight HSV bands' masks of an image in one pass.

    Each band is a bit: three 256-entry tables say, per hue, saturation and value, which
    bands admit it; the bitwise AND of the three looked-up channels holds every band's
    mask (the same pixels as :meth:`HueBand.mask`, about three times faster for five
    bands).

    Args:
        bands: At most eight bands.
    """

    def __init__(self, bands: tuple[HueBand, ...]) -> None:
        if len(bands) > 8:
            raise ValueError(f"BandTable holds at most 8 bands, got {len(bands)}")
        self.bands = bands
        x = np.arange(256)
        self._lut = np.zeros((3, 256), np.uint8)
        self._bit: dict[HueBand, int] = {}
        for k, b in enumerate(bands):
            if b.hue_lo <= b.hue_hi:
                hue = (x >= b.hue_lo) & (x <= b.hue_hi)
            else:
                hue = ((x >= b.hue_lo) & (x <= 180)) | (x <= b.hue_hi)
            sat = (x >= min(255, b.s_min + 1)) & (x <= b.s_max)
            val = (x >= min(255, b.v_min + 1)) & (x <= b.v_max)
            for ch, ok in enumerate((hue, sat, val)):
                self._lut[ch] |= ok.astype(np.uint8) << k
            self._bit.setdefault(b, 1 << k)

    def masks(self, hsv: NDArray[np.uint8]) -> BandMasks:
        """The bands' masks of an HSV image (computed at once, read per band)."""
        h, s, v = cv2.split(np.ascontiguousarray(hsv))
        bits = cv2.bitwise_and(
            cv2.bitwise_and(cv2.LUT(h, self._lut[0]), cv2.LUT(s, self._lut[1])),
            cv2.LUT(v, self._lut[2]),
        )
        return BandMasks(hsv, bits, self._bit)


class BandMasks:
    """Masks of one HSV image per band; bands outside the table fall back to ``mask``."""

    def __init__(
        self, hsv: NDArray[np.uint8], bits: NDArray[np.uint8], bit: dict[HueBand, int]
    ) -> None:
        self.hsv = hsv
        self._bits = bits
        self._bit = bit
        self._cache: dict[HueBand, Mask] = {}

    def __getitem__(self, band: HueBand) -> Mask:
        m = self._cache.get(band)
        if m is None:
            k = self._bit.get(band)
            m = band.mask(self.hsv) if k is None else (self._bits & np.uint8(k)) != 0
            self._cache[band] = m
        return m


LEAF_BAND = HueBand(17, 42, 40, 40)
"""The paper's leaf rule: hue 35-85 deg, S > 40, V > 40."""

RED_BAND = HueBand(172, 8, 90, 50)
"""Ripe fruit: red, strongly saturated."""


def to_hsv(rgb: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """RGB uint8 image to HSV (OpenCV scale)."""
    return cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)


def subsample(image: NDArray[np.generic], step: int) -> NDArray[np.generic]:
    """Every ``step``-th pixel of every ``step``-th row, contiguous: ``image[::step, ::step]``.

    For colour images OpenCV's nearest-neighbour resize picks the same pixels about
    four times faster than numpy's strided copy (0.09 vs 0.37 ms CPU for a 640x480 RGB
    frame); single-channel images are copied by numpy (faster there).
    """
    h, w = image.shape[:2]
    if step > 1 and image.ndim == 3 and h % step == 0 and w % step == 0:
        return cv2.resize(image, (w // step, h // step), interpolation=cv2.INTER_NEAREST)
    return np.ascontiguousarray(image[::step, ::step])


def nonzero(mask: NDArray[np.generic]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Rows and columns of a 2D mask's non-zero pixels, as ``np.nonzero`` (same order).

    ``np.nonzero`` on a 2D array is about ten times slower than on a flat one.
    """
    m = np.ascontiguousarray(mask)
    if m.ndim != 2:
        raise ValueError(f"nonzero: needs a 2D mask, got shape {m.shape}")
    idx = np.flatnonzero(m)
    return np.divmod(idx, m.shape[1])


def refine(mask: Mask, open_px: int = 3, close_px: int = 5) -> Mask:
    """Opening (drops speckle) then closing (fills small holes) with ellipses.

    Args:
        mask: Boolean mask.
        open_px: Diameter of the opening kernel in [px]; 0 or 1 skips it.
        close_px: Diameter of the closing kernel in [px]; 0 or 1 skips it.
    """
    if open_px <= 1 and close_px <= 1:
        return mask.astype(bool)
    m = mask.astype(np.uint8)
    if open_px > 1:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (open_px, open_px))
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, k)
    if close_px > 1:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (close_px, close_px))
        m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, k)
    return m.astype(bool)


@dataclass(frozen=True)
class Blob:
    """One connected component of a mask.

    Attributes:
        label: Label in the label image.
        area: Pixel count.
        box: (u0, v0, u1, v1) in [px], exclusive upper bounds.
        centroid: (u, v) in [px].
    """

    label: int
    area: int
    box: tuple[int, int, int, int]
    centroid: tuple[float, float]


def components(mask: Mask, min_area: int = 1) -> tuple[NDArray[np.int32], list[Blob]]:
    """8-connected components of a mask, those with at least ``min_area`` pixels.

    Returns:
        The label image (0 = background) and the kept blobs, largest first.
    """
    m = np.ascontiguousarray(mask)
    m = m.view(np.uint8) if m.dtype == np.bool_ else m.astype(np.uint8)
    labels = np.zeros(m.shape, np.int32)
    c0, r0, bw, bh = cv2.boundingRect(m)  # of the non-zero pixels
    if bw == 0 or bh == 0:
        return labels, []
    sub = m[r0 : r0 + bh, c0 : c0 + bw]
    # On the bounding crop only: sparse masks label several times faster; 16-bit labels
    # (the same labels, twice as fast) whenever they cannot overflow.
    h, w = sub.shape
    ltype = cv2.CV_16U if ((h + 1) // 2) * ((w + 1) // 2) < 65535 else cv2.CV_32S
    n, sub_labels, stats, cents = cv2.connectedComponentsWithStatsWithAlgorithm(
        sub, 8, ltype, cv2.CCL_DEFAULT
    )
    labels[r0 : r0 + sub.shape[0], c0 : c0 + sub.shape[1]] = sub_labels
    # Only the kept components become Blobs (noise leaves many specks), largest first.
    keep = np.flatnonzero(stats[1:, 4] >= min_area) + 1
    keep = keep[np.argsort(-stats[keep, 4], kind="stable")]
    blobs = []
    for i, (x, y, w, h, area), (cu, cv) in zip(
        keep.tolist(), stats[keep].tolist(), cents[keep].tolist(), strict=True
    ):
        box = (x + c0, y + r0, x + c0 + w, y + r0 + h)
        blobs.append(Blob(i, area, box, (cu + c0, cv + r0)))
    return labels, blobs
