"""Main stems seen in depth: vertical lines of brown pixels, found in world (x, y).

A tomato stem is a near-vertical cylinder, so its brown pixels, back-projected with
the depth image and moved by one stem radius horizontally away from the camera (from
the seen surface to the axis), pile up at one world (x, y) whatever their height.
:func:`find_stems` finds those piles (a 1 cm histogram's peaks); a truss is then tied
to its own stem in 3D (:func:`nearest_stem`) rather than by image columns, which
confuse the stems of neighbouring plants in a row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.geometry import median, percentile
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import nonzero


@dataclass(frozen=True)
class Stem:
    """A stem seen in depth.

    Attributes:
        xy: World (x, y) of its axis in [m].
        z_range: Lowest and highest world z of its seen pixels in [m].
        pixels: Pixels that voted for it (at the detection's subsampling).
        spread_m: Median horizontal distance of those pixels from ``xy`` in [m].
    """

    xy: tuple[float, float]
    z_range: tuple[float, float]
    pixels: int
    spread_m: float


def world_points(
    obs: Observation,
    uu: NDArray[np.float64],
    vv: NDArray[np.float64],
    z: NDArray[np.float64],
) -> NDArray[np.float64]:
    """World points (n, 3) of full-resolution pixels at depths ``z`` [m] (Eq. 6)."""
    k = obs.intrinsics
    cam = np.stack([(uu - k.cx) * z / k.fx, (vv - k.cy) * z / k.fy, z, np.ones_like(z)])
    return (obs.cam_to_world @ cam)[:3].T


def find_stems(
    obs: Observation,
    mask: NDArray[np.bool_],
    depth: NDArray[np.float32],
    scale: int,
    radius_m: float,
    min_px: int = 40,
    min_height_m: float = 0.08,
    bin_m: float = 0.01,
    max_stems: int = 8,
) -> list[Stem]:
    """Stems in a (subsampled) brown mask, largest first.

    Args:
        obs: The frame (calibration).
        mask: Brown (stem-coloured) pixels of the frame subsampled by ``scale``.
        depth: Depth of the same subsampled frame in [m], 0 where invalid.
        scale: Subsampling step of ``mask`` and ``depth``.
        radius_m: Stem radius in [m] (seen surface to axis).
        min_px: Fewest voting pixels for a stem.
        min_height_m: Least vertical extent of a stem's pixels in [m] (fruit-edge
            shading and specks are not tall).
        bin_m: Histogram cell in [m].
        max_stems: Most stems returned.
    """
    vv, uu = nonzero(mask & (depth > 0))
    if vv.size < min_px:
        return []
    step = max(1, vv.size // 1500)
    vv, uu = vv[::step], uu[::step]
    z = depth[vv, uu].astype(float)
    pts = world_points(obs, uu * scale + 0.5 * (scale - 1), vv * scale + 0.5 * (scale - 1), z)
    # Seen surface to axis: one radius horizontally along the viewing ray.
    ray = pts[:, :2] - obs.cam_to_world[:2, 3]
    ray /= np.maximum(np.linalg.norm(ray, axis=1, keepdims=True), 1e-9)
    xy = pts[:, :2] + ray * radius_m
    lo = xy.min(0)
    cells = np.floor((xy - lo) / bin_m).astype(int)
    shape = tuple(int(x) + 3 for x in cells.max(0))
    flat = (cells[:, 0] + 1) * shape[1] + cells[:, 1] + 1
    hist = np.bincount(flat, minlength=shape[0] * shape[1]).reshape(shape).astype(float)
    # 3x3 box sum: a stem's votes straddle cell borders.
    pad = np.zeros((shape[0] + 2, shape[1] + 2))  # np.pad(hist, 1), without its overhead
    pad[1:-1, 1:-1] = hist
    box = sum(pad[i : i + shape[0], j : j + shape[1]] for i in range(3) for j in range(3))
    alive = np.ones(len(xy), bool)
    stems: list[Stem] = []
    for _ in range(4 * max_stems):
        if len(stems) >= max_stems or not box.any():
            break
        i, j = np.unravel_index(int(np.argmax(box)), box.shape)
        if box[i, j] < min_px:
            break
        centre = lo + (np.array([i, j]) - 1 + 0.5) * bin_m
        near = alive & (np.linalg.norm(xy - centre, axis=1) < 2.0 * bin_m)
        if near.any():
            sel = xy[near]
            centre = np.array([median(sel[:, 0]), median(sel[:, 1])])
            near = alive & (np.linalg.norm(xy - centre, axis=1) < 2.0 * bin_m)
        if near.sum() >= min_px:
            centre = _circle_centre(pts[near, :2], centre, radius_m)
        # Suppress this peak's neighbourhood (and its votes) either way.
        r = 4
        box[max(0, i - r) : i + r + 1, max(0, j - r) : j + r + 1] = 0.0
        alive &= np.linalg.norm(xy - centre, axis=1) >= 4.0 * bin_m
        if near.sum() < min_px:
            continue
        zs = pts[near, 2]
        if float(np.ptp(zs)) < min_height_m:
            continue
        spread = median(np.linalg.norm(xy[near] - centre, axis=1))
        stems.append(
            Stem(
                (float(centre[0]), float(centre[1])),
                (float(zs.min()), float(zs.max())),
                int(near.sum()),
                spread,
            )
        )
    return stems


def _circle_centre(
    surface: NDArray[np.float64], start: NDArray[np.float64], radius_m: float, iters: int = 5
) -> NDArray[np.float64]:
    """Axis (x, y) of a circle of known radius through seen surface points (Gauss-Newton).

    Robust to stray points: residuals beyond three times their median are dropped.
    """
    a = np.asarray(start, float).copy()
    surface = surface[:: max(1, len(surface) // 200)]
    keep = np.ones(len(surface), bool)
    for it in range(iters):
        d = surface - a
        n = np.maximum(np.sqrt((d * d).sum(1)), 1e-9)
        res = n - radius_m
        if it == 0:
            keep = np.abs(res) <= 3.0 * max(median(np.abs(res)), 1e-4)
        j = -d[keep] / n[keep, None]
        r = res[keep]
        # 2x2 normal equations solved in closed form (np.linalg.solve costs more here).
        sxx, sxy, syy = (
            float(j[:, 0] @ j[:, 0]) + 1e-9,
            float(j[:, 0] @ j[:, 1]),
            float(j[:, 1] @ j[:, 1]) + 1e-9,
        )
        gx, gy = -float(j[:, 0] @ r), -float(j[:, 1] @ r)
        det = sxx * syy - sxy * sxy
        if det <= 0:
            break
        step = ((syy * gx - sxy * gy) / det, (sxx * gy - sxy * gx) / det)
        a += step
        if float(np.hypot(*step)) < 1e-5:
            break
    return a


def nearest_stem(
    stems: list[Stem], pts: NDArray[np.float64], reach_m: float, quantile: float = 5.0
) -> tuple[Stem, float] | None:
    """The stem that a set of world points (a truss's strand) comes closest to.

    The horizontal distance of the points to each stem's axis is taken at a low
    ``quantile`` [%] (robust to a few stray pixels); a peduncle starts at its own
    stem's surface, a neighbour's stem is a plant spacing away.

    Args:
        stems: Stems of the frame.
        pts: World points (n, 3) in [m].
        reach_m: Farthest accepted distance in [m].
        quantile: Percentile of the distances compared.

    Returns:
        The stem and that distance in [m], or None when none is within ``reach_m``.
    """
    if not stems or len(pts) == 0:
        return None
    best = None
    for st in stems:
        hd = np.linalg.norm(pts[:, :2] - np.asarray(st.xy), axis=1)
        d = percentile(hd, quantile)
        if best is None or d < best[1]:
            best = (st, d)
    if best is None or best[1] > reach_m:
        return None
    return best
