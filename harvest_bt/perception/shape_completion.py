"""Fruit shape completion from one RGB-D frame, without learned weights.

The shape-completion paper completes each partly hidden tomato to a full shape and
places the cut point above the completed truss (its Eq. 7). Here the shape is a sphere
per fruit, fitted to what the camera saw:

1. red pixels (HSV, :data:`~harvest_bt.perception.segmentation.RED_BAND`) with a valid
   depth, inside the truss's image box, are back-projected to 3D (pinhole, Eq. 6);
2. fruits are split and fitted by iterative RANSAC: a 4-point sphere from a local
   neighbourhood, radius within a plausible range, scored by the inliers on its
   camera-facing half; the best sphere is refined by least squares (Gauss-Newton on
   the geometric distance), its points removed, and the search repeats;
3. each fitted fruit reports how much of it was visible: its inlier pixels over the
   pixels of the projected disc of the fitted sphere;
4. the truss axis is the first principal direction of the fitted centres, pointing up
   (bottom fruit to top fruit, towards the peduncle); a single fruit gives world +z;
5. Eq. 7: the cut point is the highest point of the completed shape along that axis,
   ``max_k(c_k . a + r_k)`` taken on the axis line through the centres' mean, plus the
   tool's offset (along the axis, and optionally up, perpendicular to it).

Only the images and the calibration are used, never simulator state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.answers import jsonable
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import RED_BAND, HueBand, refine, to_hsv

Box = tuple[int, int, int, int]
Array = NDArray[np.float64]

#: Name used in :class:`PerceptionError` messages.
QUESTION = "shape_completion"


@dataclass(frozen=True)
class CompletionConfig:
    """Settings of the sphere fits and of Eq. 7.

    Attributes:
        red: HSV band of ripe fruit.
        radius_range_m: Plausible fruit radii (min, max) in [m].
        inlier_tol_m: A point is on a sphere when within this of its surface in [m].
        iterations: RANSAC samples per fruit.
        max_points: Points kept (seeded subsample) for the RANSAC search.
        min_inliers: Fewest inliers (in the subsample) to accept a fruit.
        max_fruits: Most fruits fitted per truss.
        box_margin_px: The truss box is grown by this before collecting pixels [px].
        erode_px: Red mask eroded by this (silhouette pixels mix depths) [px].
        lsq_iterations: Gauss-Newton steps of the least-squares refinement.
        axis_offset_m: Eq. 7 tool offset along the truss axis, above the top of the
            completed shape [m].
        up_offset_m: Eq. 7 tool offset perpendicular to the axis, towards world up [m]
            (the peduncle leaves the truss above its axis line). The defaults of both
            offsets are the medians of the cut point relative to the completed top over
            the plant model's truss geometry (``plant.sample_truss``, seeds 1000-1299,
            disjoint from the test and benchmark seeds); with perfect spheres they
            leave a median error of 15 mm (the peduncle's own spread).
        seed: Seed of the RANSAC sampler (deterministic answers).
    """

    red: HueBand = RED_BAND
    radius_range_m: tuple[float, float] = (0.015, 0.045)
    inlier_tol_m: float = 0.003
    iterations: int = 300
    max_points: int = 4000
    min_inliers: int = 30
    max_fruits: int = 12
    box_margin_px: int = 12
    erode_px: int = 1
    lsq_iterations: int = 15
    axis_offset_m: float = 0.04
    up_offset_m: float = 0.012
    seed: int = 0

    def __post_init__(self) -> None:
        lo, hi = self.radius_range_m
        if not 0 < lo < hi:
            raise ValueError(f"radius_range_m must be 0 < min < max [m], got {self.radius_range_m}")
        for name in ("inlier_tol_m",):
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"CompletionConfig.{name} must be > 0 [m], got {getattr(self, name)}"
                )
        for name in ("iterations", "max_points", "min_inliers", "max_fruits"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"CompletionConfig.{name} must be >= 1, got {getattr(self, name)}")


@dataclass(frozen=True)
class FruitFit:
    """One fruit completed to a sphere.

    Attributes:
        centre: Sphere centre in [m], world.
        radius: Sphere radius in [m].
        visible_fraction: Red pixels of the disc whose depth lies on the fitted surface,
            over the pixels of the sphere's projected disc (a calyx counts as hidden).
        inliers: Points on the fitted surface (full resolution).
        rms_m: Root-mean-square distance of the inliers to the surface in [m].
        pixel: Projected centre (u, v) in [px].
    """

    centre: tuple[float, float, float]
    radius: float
    visible_fraction: float
    inliers: int
    rms_m: float
    pixel: tuple[float, float]

    def to_json(self) -> dict[str, Any]:
        """JSON-able dict of the fit."""
        return jsonable(self.__dict__)


@dataclass(frozen=True)
class TrussShape:
    """A truss completed from one frame.

    Attributes:
        fruits: Fitted fruits, top (along the axis) first.
        axis: Unit truss axis, world, pointing up (bottom fruit to top fruit).
        top_point: Highest point of the completed shape along the axis, on the axis
            line through the centres' mean, in [m].
        cut_point: Eq. 7 cut point (top point plus the tool's offset) in [m].
        latency_ms: Wall time of the completion in [ms].
        evidence: Pixel counts and settings, for the recording.
    """

    fruits: tuple[FruitFit, ...]
    axis: tuple[float, float, float]
    top_point: tuple[float, float, float]
    cut_point: tuple[float, float, float]
    latency_ms: float
    evidence: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        """JSON-able dict of the shape."""
        return jsonable(self.__dict__)


# -- sphere fitting -------------------------------------------------------------------


def sphere_from_points(points: Array) -> tuple[Array, float] | None:
    """Algebraic sphere through >= 4 points (least squares); None if degenerate.

    Solves ``|p|^2 = 2 p . c + (r^2 - |c|^2)`` for ``c`` and ``r``.

    Args:
        points: (n, 3) points in [m], n >= 4.
    """
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    b = np.einsum("ij,ij->i", points, points)
    sol, _, rank, _ = np.linalg.lstsq(a, b, rcond=None)
    if rank < 4:
        return None
    c = sol[:3]
    r2 = sol[3] + c @ c
    if not r2 > 0:
        return None
    return c, float(np.sqrt(r2))


def refine_sphere(
    points: Array, centre: Array, radius: float, iterations: int = 15
) -> tuple[Array, float]:
    """Least-squares sphere by Gauss-Newton on the geometric residual ``|p - c| - r``.

    Args:
        points: (n, 3) points in [m].
        centre: Initial centre in [m].
        radius: Initial radius in [m].
        iterations: Gauss-Newton steps.

    Returns:
        The refined (centre, radius).
    """
    c = np.asarray(centre, dtype=float).copy()
    r = float(radius)
    for _ in range(iterations):
        diff = points - c
        dist = np.linalg.norm(diff, axis=1)
        dist = np.maximum(dist, 1e-9)
        res = dist - r
        jac = np.column_stack([-diff / dist[:, None], -np.ones(len(points))])
        step, *_ = np.linalg.lstsq(jac, -res, rcond=None)
        c += step[:3]
        r += float(step[3])
        if np.linalg.norm(step) < 1e-7:
            break
    return c, r


def _facing(points: Array, centre: Array, eye: Array) -> NDArray[np.bool_]:
    """Points on the half of the sphere that faces the camera."""
    return (points - centre) @ (eye - centre) > 0.0


def _inliers(
    points: Array, centre: Array, radius: float, eye: Array, tol: float
) -> NDArray[np.bool_]:
    dist = np.linalg.norm(points - centre, axis=1)
    return (np.abs(dist - radius) < tol) & _facing(points, centre, eye)


def _ransac(
    points: Array, eye: Array, cfg: CompletionConfig, rng: np.random.Generator
) -> tuple[Array, float, int] | None:
    """Best sphere (centre, radius, inlier count) among local 4-point samples."""
    lo, hi = cfg.radius_range_m
    n = len(points)
    best: tuple[Array, float, int] | None = None
    seeds = rng.integers(0, n, size=cfg.iterations)
    for s in seeds:
        near = np.flatnonzero(np.linalg.norm(points - points[s], axis=1) < 1.5 * hi)
        if len(near) < 4:
            continue
        pick = points[rng.choice(near, size=4, replace=False)]
        fit = sphere_from_points(pick)
        if fit is None:
            continue
        c, r = fit
        if not lo <= r <= hi or (c - eye) @ (c - eye) <= (pick.mean(axis=0) - eye) @ (
            pick.mean(axis=0) - eye
        ):
            continue
        count = int(_inliers(points, c, r, eye, cfg.inlier_tol_m).sum())
        if best is None or count > best[2]:
            best = (c, r, count)
    return best


# -- image side ------------------------------------------------------------------------


def _rays(obs: Observation, us: NDArray[Any], vs: NDArray[Any]) -> Array:
    """Unit ray directions in the world for pixels (u, v)."""
    k = obs.intrinsics
    d_cam = np.column_stack([(us - k.cx) / k.fx, (vs - k.cy) / k.fy, np.ones(len(us))])
    d = d_cam @ obs.cam_to_world[:3, :3].T
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def disc_mask(obs: Observation, centre: Array, radius: float) -> NDArray[np.bool_]:
    """Pixels whose ray passes within ``radius`` of ``centre``: the sphere's projection.

    Args:
        obs: The frame (its calibration is used).
        centre: Sphere centre in [m], world.
        radius: Sphere radius in [m].
    """
    k = obs.intrinsics
    eye = obs.cam_to_world[:3, 3]
    mask = np.zeros((k.height, k.width), dtype=bool)
    u, v, z = obs.world_to_pixel(centre)
    if z <= radius:
        return mask
    half = int(np.ceil(1.2 * k.fx * radius / np.sqrt(z * z - radius * radius))) + 2
    u0, u1 = max(0, int(u) - half), min(k.width, int(u) + half + 1)
    v0, v1 = max(0, int(v) - half), min(k.height, int(v) + half + 1)
    if u0 >= u1 or v0 >= v1:
        return mask
    vv, uu = np.mgrid[v0:v1, u0:u1]
    rays = _rays(obs, uu.ravel().astype(float), vv.ravel().astype(float))
    to_c = centre - eye
    along = rays @ to_c
    perp2 = to_c @ to_c - along**2
    mask[v0:v1, u0:u1] = ((perp2 < radius * radius) & (along > 0)).reshape(vv.shape)
    return mask


def red_mask(obs: Observation, cfg: CompletionConfig, box: Box | None = None) -> NDArray[np.bool_]:
    """Ripe-fruit pixels with a valid depth, inside ``box`` (grown by the margin)."""
    import cv2

    red = refine(cfg.red.mask(to_hsv(obs.rgb)), 3, 5)
    if cfg.erode_px > 0:
        kernel = np.ones((2 * cfg.erode_px + 1, 2 * cfg.erode_px + 1), np.uint8)
        red = cv2.erode(red.astype(np.uint8), kernel).astype(bool)
    red &= np.isfinite(obs.depth) & (obs.depth > 0)
    if box is not None:
        m = cfg.box_margin_px
        keep = np.zeros_like(red)
        h, w = red.shape
        keep[max(0, box[1] - m) : min(h, box[3] + m), max(0, box[0] - m) : min(w, box[2] + m)] = (
            True
        )
        red &= keep
    return red


def backproject_mask(obs: Observation, mask: NDArray[np.bool_]) -> tuple[Array, NDArray[np.int64]]:
    """World points of every masked pixel (Eq. 6 per pixel) and their (v, u) indices."""
    vs, us = np.nonzero(mask)
    k = obs.intrinsics
    d = obs.depth[vs, us].astype(float)
    p_cam = np.column_stack([(us - k.cx) * d / k.fx, (vs - k.cy) * d / k.fy, d])
    pts = p_cam @ obs.cam_to_world[:3, :3].T + obs.cam_to_world[:3, 3]
    return pts, np.column_stack([vs, us])


# -- truss -----------------------------------------------------------------------------


def truss_axis(centres: Array) -> Array:
    """Unit truss axis from fruit centres: first principal direction, pointing up.

    One fruit (or coincident centres) gives world +z.
    """
    if len(centres) < 2:
        return np.array([0.0, 0.0, 1.0])
    x = centres - centres.mean(axis=0)
    _, s, vt = np.linalg.svd(x, full_matrices=False)
    if s[0] < 1e-6:
        return np.array([0.0, 0.0, 1.0])
    a = vt[0]
    return a if a[2] >= 0 else -a


def eq7_cut_point(
    centres: Array, radii: Array, axis: Array, axis_offset: float, up_offset: float = 0.0
) -> tuple[Array, Array]:
    """Eq. 7: the highest point of the completed shape along the axis, plus the offset.

    Args:
        centres: (n, 3) fruit centres in [m].
        radii: (n,) fruit radii in [m].
        axis: Unit truss axis, pointing up.
        axis_offset: Tool offset along the axis [m].
        up_offset: Tool offset perpendicular to the axis, towards world up [m].

    Returns:
        (top point, cut point) in [m], world.
    """
    mean = centres.mean(axis=0)
    heights = (centres - mean) @ axis + radii
    top = mean + axis * float(heights.max())
    up = np.array([0.0, 0.0, 1.0]) - axis * axis[2]
    norm = np.linalg.norm(up)
    up = up / norm if norm > 1e-6 else np.zeros(3)
    return top, top + axis * axis_offset + up * up_offset


def complete_truss(
    obs: Observation, box: Box | None = None, config: CompletionConfig | None = None
) -> TrussShape:
    """Fit the visible fruits of one truss and place its cut point (Eq. 7).

    Args:
        obs: The RGB-D frame.
        box: The truss's image box (u0, v0, u1, v1) in [px]; the whole image if None.
        config: Settings; defaults when None.

    Raises:
        PerceptionError: no ripe fruit pixels, or no sphere met the settings.
    """
    t0 = time.perf_counter()
    cfg = config or CompletionConfig()
    mask = red_mask(obs, cfg, box)
    if int(mask.sum()) < cfg.min_inliers:
        raise PerceptionError(
            "color", QUESTION, f"{int(mask.sum())} red pixels in box {box}; need {cfg.min_inliers}"
        )
    full = red_mask(
        obs, CompletionConfig(red=cfg.red, box_margin_px=cfg.box_margin_px, erode_px=0), box
    )
    pts, _ = backproject_mask(obs, mask)
    eye = obs.cam_to_world[:3, 3].copy()
    rng = np.random.default_rng(cfg.seed)
    sub = np.arange(len(pts))
    if len(sub) > cfg.max_points:
        sub = np.sort(rng.choice(len(pts), size=cfg.max_points, replace=False))
    alive = np.ones(len(pts), dtype=bool)
    alive_sub = np.ones(len(sub), dtype=bool)
    fits: list[FruitFit] = []
    tol = cfg.inlier_tol_m
    while len(fits) < cfg.max_fruits and int(alive_sub.sum()) >= cfg.min_inliers:
        cand = pts[sub[alive_sub]]
        best = _ransac(cand, eye, cfg, rng)
        if best is None or best[2] < cfg.min_inliers:
            break
        c, r, _ = best
        rest = pts[alive]
        for _ in range(2):
            inl = _inliers(rest, c, r, eye, 2.0 * tol)
            if inl.sum() < 4:
                break
            c, r = refine_sphere(rest[inl], c, r, cfg.lsq_iterations)
        idx_alive = np.flatnonzero(alive)
        inl = _inliers(rest, c, r, eye, tol)
        lo, hi = cfg.radius_range_m
        # Points inside the fitted sphere (or on it) belong to it: remove them.
        gone = np.linalg.norm(rest - c, axis=1) < r + 1.5 * tol
        alive[idx_alive[gone]] = False
        alive_sub = alive[sub]
        if not lo <= r <= hi or int(inl.sum()) < cfg.min_inliers:
            continue
        disc = disc_mask(obs, c, r)
        on_disc = disc & full
        seen_pts, _ = backproject_mask(obs, on_disc)
        seen = int(_inliers(seen_pts, c, r, eye, 3.0 * tol).sum())
        frac = seen / max(1, int(disc.sum()))
        res = np.linalg.norm(rest[inl] - c, axis=1) - r
        u, v, _ = obs.world_to_pixel(c)
        fits.append(
            FruitFit(
                centre=(float(c[0]), float(c[1]), float(c[2])),
                radius=float(r),
                visible_fraction=float(min(1.0, frac)),
                inliers=int(inl.sum()),
                rms_m=float(np.sqrt(np.mean(res**2))),
                pixel=(float(u), float(v)),
            )
        )
    if not fits:
        raise PerceptionError(
            "color",
            QUESTION,
            f"no sphere with >= {cfg.min_inliers} inliers among {len(pts)} points",
        )
    centres = np.array([f.centre for f in fits])
    radii = np.array([f.radius for f in fits])
    axis = truss_axis(centres)
    top, cut = eq7_cut_point(centres, radii, axis, cfg.axis_offset_m, cfg.up_offset_m)
    order = np.argsort(-(centres @ axis + radii))
    evidence = {
        "red_px": int(mask.sum()),
        "points": len(pts),
        "fruits": len(fits),
        "unexplained_points": int(alive.sum()),
        "box": box,
        "visible_fraction": [round(fits[i].visible_fraction, 3) for i in order],
        "axis_offset_m": cfg.axis_offset_m,
        "up_offset_m": cfg.up_offset_m,
    }
    return TrussShape(
        fruits=tuple(fits[i] for i in order),
        axis=tuple(float(x) for x in axis),
        top_point=tuple(float(x) for x in top),
        cut_point=tuple(float(x) for x in cut),
        latency_ms=1000.0 * (time.perf_counter() - t0),
        evidence=jsonable(evidence),
    )


def visible_only_cut_point(
    obs: Observation, box: Box | None = None, config: CompletionConfig | None = None
) -> tuple[Array, Array]:
    """The same Eq. 7 rule on the raw visible points, without completion (a baseline).

    The axis is the first principal direction of the visible red points (pointing up),
    the top is the highest visible point along it (99th percentile, points farther
    than 0.15 m from the median point dropped), and the same tool offset is added.

    Returns:
        (top point, cut point) in [m], world.

    Raises:
        PerceptionError: no ripe fruit pixels in the box.
    """
    cfg = config or CompletionConfig()
    mask = red_mask(obs, cfg, box)
    if int(mask.sum()) < cfg.min_inliers:
        raise PerceptionError("color", QUESTION, f"{int(mask.sum())} red pixels in box {box}")
    pts, _ = backproject_mask(obs, mask)
    # Silhouette pixels can carry the background's depth: keep the truss's depth layer.
    med = np.median(pts, axis=0)
    pts = pts[np.linalg.norm(pts - med, axis=1) < 0.15]
    axis = truss_axis(pts)
    heights = (pts - pts.mean(axis=0)) @ axis
    top_k = np.flatnonzero(heights >= np.percentile(heights, 99.0))
    return eq7_cut_point(pts[top_k], np.zeros(len(top_k)), axis, cfg.axis_offset_m, cfg.up_offset_m)
