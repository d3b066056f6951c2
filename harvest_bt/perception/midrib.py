"""A compound leaf's midrib in its image mask, from the midpoints of its chords.

The leaflets of a tomato leaf pair up on both sides of the midrib, so a chord of the
leaf mask across its long axis is cut in half by the midrib. :func:`midrib_line` takes
the mask's principal axis, the midpoint of the mask's extent across it in bins along
it, and fits a line through those midpoints (refitted without outlying bins: a leaflet
cut off by the crop or hidden by another leaf shifts its chords' midpoints). A grasp
point on that line pinches the midrib rather than a leaflet beside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.geometry import median
from harvest_bt.perception.segmentation import nonzero


@dataclass(frozen=True)
class Midrib:
    """A midrib line in an image patch.

    Attributes:
        origin: (u, v) of a point on the line in [px] (patch coordinates).
        direction: Unit (du, dv) along the line (the mask's long axis).
        bins: Chord bins the line was fitted to.
        rms_px: RMS distance of those bins' midpoints from the line in [px].
    """

    origin: tuple[float, float]
    direction: tuple[float, float]
    bins: int
    rms_px: float

    def distance(
        self, uu: NDArray[np.floating] | NDArray[np.integer], vv: NDArray[np.floating]
    ) -> NDArray[np.float64]:
        """Distance of pixels (patch coordinates) from the line in [px]."""
        du, dv = self.direction
        return np.abs((np.asarray(uu, float) - self.origin[0]) * -dv + (vv - self.origin[1]) * du)

    def at_u(self, u: float) -> tuple[float, float] | None:
        """The line's point at column ``u`` in [px], None if the line is vertical."""
        du, dv = self.direction
        if abs(du) < 1e-6:
            return None
        t = (u - self.origin[0]) / du
        return (float(u), float(self.origin[1] + t * dv))


def midrib_line(
    mask: NDArray[np.bool_],
    bin_px: float = 4.0,
    min_bins: int = 3,
    iters: int = 3,
    pixels: tuple[NDArray[np.intp], NDArray[np.intp]] | None = None,
) -> Midrib | None:
    """The midrib of a leaf mask as the line through its chords' midpoints.

    Args:
        mask: The leaf's mask (one component).
        bin_px: Bin width along the long axis in [px].
        min_bins: Fewest bins (with 3 pixels or more each) to fit a line.
        iters: Refits dropping bins farther than three median residuals.
        pixels: ``nonzero(mask)`` when the caller has it (rows, columns).

    Returns:
        The line, or None when the mask is too small to tell.
    """
    if bin_px <= 0:
        raise ValueError(f"midrib_line: bin_px must be > 0, got {bin_px}")
    m8 = np.ascontiguousarray(mask).view(np.uint8) if mask.dtype == np.bool_ else mask
    mo = cv2.moments(np.ascontiguousarray(m8, dtype=np.uint8), binaryImage=True)
    if mo["m00"] < 3 * min_bins:
        return None
    cu, cv = mo["m10"] / mo["m00"], mo["m01"] / mo["m00"]
    theta = 0.5 * float(np.arctan2(2.0 * mo["mu11"], mo["mu20"] - mo["mu02"]))
    d = np.array([np.cos(theta), np.sin(theta)])
    vv, uu = nonzero(mask) if pixels is None else pixels
    ru, rv = uu - cu, vv - cv
    s = ru * d[0] + rv * d[1]
    t = -ru * d[1] + rv * d[0]
    b = ((s - s.min()) / bin_px).astype(np.intp)
    nb = int(b.max()) + 1
    count = np.bincount(b, minlength=nb)
    lo = np.full(nb, np.inf)
    hi = np.full(nb, -np.inf)
    np.minimum.at(lo, b, t)
    np.maximum.at(hi, b, t)
    ok = count >= 3
    if int(ok.sum()) < min_bins:
        return None
    sm = ((np.arange(nb) + 0.5) * bin_px + float(s.min()))[ok]
    tm = (0.5 * (lo + hi))[ok]
    keep = np.ones(len(sm), bool)
    a0 = a1 = 0.0
    for _ in range(max(1, iters)):
        x, y = sm[keep], tm[keep]
        xm, ym = float(x.mean()), float(y.mean())
        sxx = float(((x - xm) ** 2).sum())
        a1 = float(((x - xm) * (y - ym)).sum()) / sxx if sxx > 1e-9 else 0.0
        a0 = ym - a1 * xm
        res = np.abs(tm - (a0 + a1 * sm))
        new = res <= 3.0 * max(median(res[keep]), 1.0)
        if int(new.sum()) < min_bins or (new == keep).all():
            break
        keep = new
    # t = a0 + a1 s in the (d, n) frame; back to patch coordinates.
    n = np.array([-d[1], d[0]])
    origin = np.array([cu, cv]) + n * a0
    direction = d + n * a1
    direction /= np.linalg.norm(direction)
    rms = float(np.sqrt(np.mean((tm[keep] - (a0 + a1 * sm[keep])) ** 2)))
    return Midrib(
        (float(origin[0]), float(origin[1])),
        (float(direction[0]), float(direction[1])),
        int(keep.sum()),
        rms,
    )
