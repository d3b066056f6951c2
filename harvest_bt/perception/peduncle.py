"""Peduncle geometry from back-projected strand pixels: where the truss is cut.

The peduncle leaves the stem (near-horizontally, towards the camera) and bends into
the steeper rachis that carries the fruit. :func:`kink_fit` finds that bend by a hinge
fit of height against distance from the stem's axis; :func:`peduncle_prior` stands in
when only the rachis is seen; :func:`strand_extension` says where a strand leads in
the image.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.color_config import ColorConfig
from harvest_bt.perception.geometry import median
from harvest_bt.perception.segmentation import nonzero


def kink_fit(
    cfg: ColorConfig, pts: NDArray[np.float64], stem: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]] | None:
    """Peduncle from the strand's bend where it turns into the steeper rachis.

    In the vertical plane through the stem's axis and the strand, height against
    the distance from the stem is fitted by two joined lines (a hinge); the flat
    first part is the peduncle, the bend its end. None when no clear bend is seen
    (too few points on either side, or slopes that are not peduncle-then-rachis).
    """
    c = cfg
    rel = pts[:, :2] - stem
    hd = np.linalg.norm(rel, axis=1)
    keep = (hd > c.stem_radius_m) & (hd < c.kink_reach_m)
    if keep.sum() < 4 * c.min_peduncle_px:
        return None
    idx = np.flatnonzero(keep)
    keep = idx[:: max(1, len(idx) // 300)]  # enough for a hinge; the batch costs O(n)
    unit = rel[keep] / hd[keep, None]
    horiz = np.array([median(unit[:, 0]), median(unit[:, 1])])
    horiz /= np.linalg.norm(horiz)
    sd = rel[keep] @ horiz
    zz = pts[keep, 2]
    # Every candidate bend at once: a batch of 3x3 normal equations.
    bs = np.arange(c.kink_range_m[0], c.kink_range_m[1] + 1e-9, 0.002)
    m1 = np.minimum(sd[None, :], bs[:, None])
    m2 = np.maximum(sd[None, :] - bs[:, None], 0.0)
    n_in = (sd[None, :] < bs[:, None]).sum(1)
    ok = (n_in >= c.min_peduncle_px) & (len(sd) - n_in >= c.min_peduncle_px)
    if not ok.any():
        return None
    one = np.ones_like(m1)
    cols = np.stack([one, m1, m2], axis=1)  # (m, 3, n)
    xtx = cols @ cols.transpose(0, 2, 1) + np.eye(3) * 1e-12
    xty = cols @ zz
    coef = np.linalg.solve(xtx, xty[..., None])[..., 0]
    sse = float(zz @ zz) - np.einsum("ij,ij->i", coef, xty)
    sse[~ok] = np.inf
    i = int(np.argmin(sse))
    best = (max(float(sse[i]), 0.0), float(bs[i]), coef[i], int(n_in[i]))
    sse, b, (z0, s1, s2), n_in = best
    tilt, beta = float(np.arctan(-s1)), float(np.arctan(-s2))
    if not (-0.1 <= tilt <= c.max_peduncle_tilt and beta - tilt >= c.kink_min_bend):
        return None
    h = np.array([horiz[0], horiz[1], 0.0])
    base = np.array([stem[0], stem[1], 0.0])
    a = base + h * c.stem_radius_m + np.array([0, 0, z0 + s1 * c.stem_radius_m])
    r = base + h * b + np.array([0, 0, z0 + s1 * b])
    d = (r - a) / np.linalg.norm(r - a)
    info = {
        "kink_m": b,
        "peduncle_tilt_rad": tilt,
        "rachis_tilt_rad": beta,
        "peduncle_points": n_in,
        "fit_rms_m": float(np.sqrt(sse / len(sd))),
    }
    return a + (r - a) * c.cut_fraction, d, info


def near_stem_fit(
    cfg: ColorConfig, pts: NDArray[np.float64], stem: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]] | None:
    """Peduncle from strand points seen near the stem, when no bend is seen.

    Points within ``peduncle_zone_m`` of the stem's axis (horizontally) lie on the
    peduncle whatever its length (a rachis starts farther out). Height against
    distance from the axis is fitted by a line, its tilt clipped to the peduncle's
    range (``peduncle_tilt_range``), and the cut point is where a nominal peduncle's
    ``cut_fraction`` falls on it. None when fewer than ``min_peduncle_px`` points
    lie in the zone.
    """
    c = cfg
    rel = pts[:, :2] - stem
    hd = np.linalg.norm(rel, axis=1)
    keep = (hd > c.stem_radius_m) & (hd < c.peduncle_zone_m)
    if keep.sum() < c.min_peduncle_px:
        return None
    unit = rel[keep] / hd[keep, None]
    horiz = np.array([median(unit[:, 0]), median(unit[:, 1])])
    horiz /= np.linalg.norm(horiz)
    sd = rel[keep] @ horiz
    zz = pts[keep, 2]
    sm, zm = median(sd), median(zz)
    var = float(((sd - sm) ** 2).sum())
    slope = float(((sd - sm) * (zz - zm)).sum() / var) if var > 1e-8 else 0.0
    lo, hi = c.peduncle_tilt_range
    tilt = float(np.clip(np.arctan(-slope), lo, hi))
    h_cut = c.stem_radius_m + c.cut_fraction * c.peduncle_length_m * np.cos(tilt)
    z_cut = zm + (sm - h_cut) * np.tan(tilt)
    p = np.array([stem[0], stem[1], 0.0]) + np.array([horiz[0], horiz[1], 0.0]) * h_cut
    p[2] = z_cut
    d = np.array([horiz[0] * np.cos(tilt), horiz[1] * np.cos(tilt), -np.sin(tilt)])
    info = {
        "zone_points": int(keep.sum()),
        "zone_from_m": float(sd.min()),
        "fit_tilt_rad": float(np.arctan(-slope)),
        "peduncle_tilt_rad": tilt,
    }
    return p, d, info


def peduncle_prior(
    cfg: ColorConfig,
    on_stem: NDArray[np.float64],
    stem: NDArray[np.float64],
    dxy: NDArray[np.float64],
    slope: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Peduncle direction and start from a rachis line met at the stem's axis."""
    c = cfg
    horiz = np.array([dxy[0], dxy[1], 0.0]) / np.linalg.norm(dxy)
    tilt = c.nominal_peduncle_tilt
    run = c.peduncle_length_m * np.cos(tilt)
    # The line meets the peduncle's end one stem radius plus its run from the axis.
    z = on_stem[2] - (c.stem_radius_m + run) * slope + run * np.tan(tilt)
    anchor = np.array([stem[0], stem[1], z]) + horiz * c.stem_radius_m
    d = horiz * np.cos(tilt) - np.array([0.0, 0.0, np.sin(tilt)])
    return d, anchor


def strand_extension(
    cfg: ColorConfig, strand: NDArray[np.bool_] | None, origin: tuple[int, int], s: float
) -> tuple[float, float] | None:
    """Where a strand leads above its top: its image line continued upwards.

    Args:
        cfg: Colour perceiver configuration.
        strand: Strand mask of a patch, None if none.
        origin: (u, v) of the patch's top-left corner in [px].
        s: Image scale at the truss in [px/m].
    """
    c = cfg
    if strand is None or int(strand.sum()) < 2 * c.min_peduncle_px:
        return None
    vv, uu = nonzero(strand)
    pts = np.stack([uu, vv], 1).astype(float)
    ctr = pts.mean(0)
    _, sv, vt = np.linalg.svd(pts - ctr, full_matrices=False)
    if sv[1] > 0.3 * sv[0]:
        return None
    d = vt[0] if vt[0][1] < 0 else -vt[0]  # upwards in the image
    top = pts[np.argmax((pts - ctr) @ d)]
    e = top + d * c.strand_extension_m * s
    return float(e[0] + origin[0]), float(e[1] + origin[1])


def stem_prior(
    cfg: ColorConfig, stem: NDArray[np.float64], toward: NDArray[np.float64], z: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Cut point and peduncle direction from the stem's axis alone, at a given height.

    For when neither the peduncle nor a rachis line is seen (a leaf hides them): the
    peduncle leaves the stem towards the truss at the nominal tilt, and the cut point
    lies ``cut_fraction`` of a nominal peduncle from the stem's surface, at height
    ``z`` (the caller's guess from the seen fruit, good to a few centimetres).

    Args:
        cfg: Colour perceiver configuration.
        stem: World (x, y) of the stem's axis in [m].
        toward: World point of the seen fruit in [m] (only its x, y are used).
        z: World height of the cut point in [m].
    """
    c = cfg
    rel = np.asarray(toward[:2], float) - stem
    n = float(np.linalg.norm(rel))
    horiz = rel / n if n > 1e-6 else np.array([1.0, 0.0])
    tilt = c.nominal_peduncle_tilt
    h_cut = c.stem_radius_m + c.cut_fraction * c.peduncle_length_m * np.cos(tilt)
    p = np.array([stem[0] + horiz[0] * h_cut, stem[1] + horiz[1] * h_cut, float(z)])
    d = np.array([horiz[0] * np.cos(tilt), horiz[1] * np.cos(tilt), -np.sin(tilt)])
    return p, d
