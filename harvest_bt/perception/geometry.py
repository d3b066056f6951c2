"""Pixel to world by the pinhole model with the depth image (the paper's Eq. 6).

p_cam = d * K^-1 [u, v, 1]^T, p_world = T_world_cam p_cam, with d the median of the
valid (non-zero) depths in a small window around the pixel, optionally restricted to
pixels of a mask (so a leaf point takes the leaf's depth, not the background's).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.observation import Observation


def median(values: NDArray[np.floating]) -> float:
    """Median of an array's values, as ``np.median`` but without its overhead.

    ``np.median`` costs ~20-40 us a call on small arrays; this sorts (small arrays) or
    partitions (large ones) directly.

    Args:
        values: A non-empty array of any shape.
    """
    a = np.asarray(values).ravel()
    n = a.size
    if n == 0:
        raise ValueError("median of an empty array")
    lo, hi = (n - 1) // 2, n // 2
    s = np.sort(a) if n < 256 else np.partition(a, (lo, hi))
    return 0.5 * (float(s[lo]) + float(s[hi]))


def percentile(values: NDArray[np.floating], q: float) -> float:
    """The ``q``-th percentile, as ``np.percentile`` (linear method) but without its overhead.

    The same arithmetic as numpy's (its interpolation from the nearer neighbour), so
    the same result, in a fraction of ``np.percentile``'s ~50-100 us a call.

    Args:
        values: A non-empty array of any shape, without NaN.
        q: Percentile in [0, 100].
    """
    a = np.asarray(values, dtype=float).ravel()
    n = a.size
    if n == 0:
        raise ValueError("percentile of an empty array")
    if not 0.0 <= q <= 100.0:
        raise ValueError(f"percentile: q must be in [0, 100], got {q}")
    vi = (n - 1) * (q / 100.0)
    if vi >= n - 1:
        return float(a.max())
    lo = int(np.floor(vi))
    s = np.sort(a) if n < 256 else np.partition(a, (lo, lo + 1))
    x0, x1 = float(s[lo]), float(s[lo + 1])
    t = vi - lo
    d = x1 - x0
    return x1 - d * (1.0 - t) if t >= 0.5 else x0 + d * t


def elongation(centred: NDArray[np.float64], ratio: float) -> bool:
    """Whether 2D points' second singular value is below ``ratio`` times the first.

    As ``s[1] < ratio * s[0]`` with ``s = np.linalg.svd(centred, compute_uv=False)``,
    decided from the 2x2 scatter matrix in closed form (an SVD costs ~50-100 us); a
    case within rounding of the boundary is left to the SVD.

    Args:
        centred: Points (n, 2) minus their mean.
        ratio: The ratio compared, > 0.
    """
    sxx = float(centred[:, 0] @ centred[:, 0])
    syy = float(centred[:, 1] @ centred[:, 1])
    sxy = float(centred[:, 0] @ centred[:, 1])
    mid = 0.5 * (sxx + syy)
    r = float(np.hypot(0.5 * (sxx - syy), sxy))
    big, small = mid + r, max(mid - r, 0.0)  # squared singular values
    lhs, rhs = small, ratio * ratio * big
    if abs(lhs - rhs) > 1e-9 * max(big, 1e-300):
        return lhs < rhs
    s = np.linalg.svd(centred, compute_uv=False)
    return bool(s[1] < ratio * s[0])


def window_depth(
    depth: NDArray[np.float32],
    u: float,
    v: float,
    half: int = 2,
    mask: NDArray[np.bool_] | None = None,
    max_half: int = 8,
) -> float:
    """Median valid depth around a pixel in [m].

    The window grows from ``half`` up to ``max_half`` until it holds a valid depth.

    Args:
        depth: Depth image in [m], 0 where invalid.
        u: Column in [px].
        v: Row in [px].
        half: Initial half size of the window in [px].
        mask: If given, only depths under the mask count.
        max_half: Largest half size tried in [px].

    Raises:
        PerceptionError: No valid depth within the largest window.
    """
    h, w = depth.shape
    ui, vi = int(round(u)), int(round(v))
    if not (0 <= ui < w and 0 <= vi < h):
        raise PerceptionError("geometry", "depth", f"pixel ({u:.1f}, {v:.1f}) outside {w}x{h}")
    r = max(0, half)
    while True:
        sl = (slice(max(0, vi - r), vi + r + 1), slice(max(0, ui - r), ui + r + 1))
        d = depth[sl]
        ok = np.isfinite(d) & (d > 0)
        if mask is not None:
            ok &= mask[sl]
        if ok.any():
            return median(d[ok])
        if r >= max_half:
            raise PerceptionError(
                "geometry", "depth", f"no valid depth within {r} px of ({u:.1f}, {v:.1f})"
            )
        r = min(max_half, max(1, 2 * r))


def backproject(
    obs: Observation,
    u: float,
    v: float,
    half: int = 2,
    mask: NDArray[np.bool_] | None = None,
    extra_depth: float = 0.0,
) -> NDArray[np.float64]:
    """World point of a pixel (Eq. 6), depth from a median window.

    Args:
        obs: The frame.
        u: Column in [px].
        v: Row in [px].
        half: Half size of the depth window in [px].
        mask: Restrict depth samples to this mask.
        extra_depth: Added to the measured depth in [m] (e.g. a radius, to go from a
            surface to an axis).
    """
    d = window_depth(obs.depth, u, v, half, mask) + extra_depth
    return obs.pixel_to_world(u, v, d)


def px_per_m(obs: Observation, depth: float) -> float:
    """Image scale at a depth in [px/m] (mean of fx and fy)."""
    k = obs.intrinsics
    return 0.5 * (k.fx + k.fy) / max(depth, 1e-6)
