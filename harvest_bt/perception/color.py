"""ColorPerceiver: the default perceiver, OpenCV and numpy on the RGB-D frame only.

It sees the images and the calibration, never simulator state:

- ripe fruit: red in HSV, refined by morphology; fruit found as distance-transform
  peaks, back-projected and clustered in 3D into trusses
  (:mod:`harvest_bt.perception.truss_groups`);
- leaves: the paper's rule (hue 17-42 on OpenCV's scale, S > 40, V > 40) minus the
  darker, less saturated peduncle/rachis green and the brown stem (both inside that
  hue range in the generated scenes), refined by morphology and connected components;
  a leaf pixel occludes when it is nearer than the cut point (or the fruit) by a
  margin (depth ordering);
- Q1: the share of occluding leaf pixels over the expected cut-point region: around
  the cut point estimated from the peduncle's bend when it is seen, else a box beside
  the truss's own stem above the fruit, or where its rachis leads; a leaf over the
  fruit themselves also means occluded;
- Q2: argmax of the Eq. 4 stand-in over the dominant occluding leaf;
- Q3: the peduncle from a hinge fit of its back-projected pixels against distance from
  the stem's axis (:mod:`harvest_bt.perception.peduncle`); a rachis seen only far from
  the stem leads back to it along its line; with the peduncle hidden (a leaf still in
  front, only a calyx seen) a guess from the stem seen in depth and the seen fruit,
  said in the evidence (``peduncle_seen``, ``expected_error_m``); with no stem either,
  the truss top plus an offset;
- pixels to world by Eq. 6 (median depth window, invalid zeros ignored);
- Q3 answers are remembered per truss (world position): a later frame's answer of a
  less sure kind (larger ``expected_error_m``) gives way to the earlier one.

Detection runs on the frame subsampled by two (the stems in depth too, once per frame,
by the first question that needs them); each question then works at full resolution in
a crop around its truss. Every HSV band's mask of an
image comes from one lookup-table pass (``segmentation.BandTable``). Work on one frame
is cached (``forget()`` drops it), so several questions on one frame share it: Q2
reuses Q1's occlusion, Q3 its cut-point estimate.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.color_config import ColorConfig
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.geometry import (
    backproject,
    elongation,
    median,
    percentile,
    px_per_m,
)
from harvest_bt.perception.grasp_score import leaf_grasp_score
from harvest_bt.perception.midrib import midrib_line
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.peduncle import (
    kink_fit,
    near_stem_fit,
    peduncle_prior,
    stem_prior,
    strand_extension,
)
from harvest_bt.perception.segmentation import (
    BandMasks,
    BandTable,
    components,
    nonzero,
    refine,
    subsample,
    to_hsv,
)
from harvest_bt.perception.stems import Stem, find_stems, nearest_stem, world_points
from harvest_bt.perception.truss_groups import (
    Group,
    blob_groups,
    clip,
    fruit_groups,
    rachises,
)

Box = tuple[int, int, int, int]

# Sources that saw the peduncle or the rachis line leading to it.
_SEEN = ("peduncle_kink", "peduncle_near_stem", "peduncle", "peduncle_prior", "rachis_prior")
# Typical 3D error of each source's cut point [m], measured over the copick hard and
# moderate seeds 0-15 (every Q3 asked): p90 kink 6 mm, priors 16 mm; stem_prior with the
# truss top hidden at most 41 mm, seen 11 mm (and one 159 mm before a lift, not yet
# explained), a sliver of fruit 82 mm; near-stem fits 2 answers (30, 44 mm), straight
# fits 3 > 290 mm. A bend's grows with a thin or far fit (``_kink_error``).
_EXPECTED_ERROR_M = {
    "peduncle_kink": 0.007,
    "peduncle_near_stem": 0.05,
    "peduncle_prior": 0.02,
    "rachis_prior": 0.02,
    "peduncle": 0.1,
    "stem_prior": 0.05,
    "fallback_offset": 0.15,
}


@dataclass
class _Frame:
    """Per-observation cache: checked inputs and the ROIs computed so far."""

    obs: Observation
    trusses: TrussesAnswer | None = None
    crops: dict[Box, _Crop] = field(default_factory=dict)
    crop_boxes: dict[Any, Box] = field(default_factory=dict)
    half: BandMasks | None = None
    half_depth: NDArray[np.float32] | None = None
    stems: list[Stem] | None = None
    axes: dict[Box, tuple[float, float, float] | None] = field(default_factory=dict)


@dataclass
class _Crop:
    """A crop of the frame around a truss: band masks, valid depth, red mask and groups."""

    box: Box
    bands: BandMasks
    valid: NDArray[np.bool_]
    red: NDArray[np.bool_]
    groups: list[Group]
    depth: NDArray[np.float32]
    leafish: NDArray[np.bool_]
    roi: _Roi | None = None
    cut: _Cut | None = None
    located: dict[Box, Group] = field(default_factory=dict)
    occ: dict[Box, _Occ] = field(default_factory=dict)


@dataclass(frozen=True)
class _Roi:
    """Masks of a region of interest (ROI coordinates; ``box`` gives its origin)."""

    box: Box
    leaf: NDArray[np.bool_]
    peduncle: NDArray[np.bool_]
    stem: NDArray[np.bool_]
    depth: NDArray[np.float32]
    valid: NDArray[np.bool_]
    red: NDArray[np.bool_]
    stems: dict[Any, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class _Cut:
    """A cut-point estimate: world point, pixel, axis, how, evidence, strand mask."""

    point: NDArray[np.float64]
    pixel: tuple[float, float]
    axis: tuple[float, float, float] | None
    source: str
    evidence: dict[str, Any]
    strand: NDArray[np.bool_] | None


@dataclass(frozen=True)
class _Occ:
    group: Group
    roi: _Roi
    region: Box
    stem_u: float | None
    ratio: float
    leaf_px_region: int
    front_px_region: int
    front: NDArray[np.bool_]
    leaf: NDArray[np.bool_] | None
    leaf_box: Box | None
    fruit_cover: float


@dataclass(frozen=True)
class _Remembered:
    """A cut point answered on a frame, with the truss's world position [m] then."""

    position: NDArray[np.float64]
    answer: CutPointAnswer
    frame: Observation


def _kink_error(c: ColorConfig, err: float, points: int, kink_m: float) -> float:
    """A peduncle bend's expected error [m]: the kind's, more for a thin or far fit.

    Measured over every cut estimate of colour copick moderate and hard seeds 0-199
    at aa73a9a (1242 bends; error against the truss's live cut point): bends on
    fewer than 25 peduncle points were off by 7-9 mm median (p90 17 mm), on 40 or
    more by 2-3 mm (p90 3-6 mm); bends found farther than ``kink_far_m`` from the
    stem's axis (beyond any true peduncle's end) by 19 mm median, mostly low.
    """
    if c.kink_full_points > 0:
        err *= max(1.0, c.kink_full_points / max(1, points))
    if kink_m > c.kink_far_m:
        err = max(err, c.kink_far_error_m)
    return err


def _line_fit(
    q: NDArray[np.float64],
) -> tuple[
    NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float
]:
    """A 3D line through points: points, centre, singular values, direction, slope.

    The direction points downwards (stem to truss); the slope is its fall over its
    horizontal run.
    """
    ctr = q.mean(0)
    _, sv, vt = np.linalg.svd(q - ctr, full_matrices=False)
    d = vt[0] if vt[0][2] <= 0 else -vt[0]
    n2 = float(d[:2] @ d[:2])
    return q, ctr, sv, d, float(-d[2] / np.sqrt(max(n2, 1e-9)))


def _line_height(
    centre: NDArray[np.float64],
    axis: tuple[float, float, float],
    stem: NDArray[np.float64],
    rho: float,
) -> float:
    """Height [m] of a truss's fruit line where it comes within ``rho`` of its stem.

    The line through ``centre`` along ``axis`` (downwards), followed upwards to the
    point ``rho`` from the stem's axis horizontally (the nearest point when it never
    comes that close).
    """
    c = np.asarray(centre, float)
    d = -np.asarray(axis, float)
    rel = c[:2] - np.asarray(stem, float)
    a = float(d[:2] @ d[:2])
    b = 2.0 * float(rel @ d[:2])
    k = float(rel @ rel) - rho * rho
    disc = b * b - 4.0 * a * k
    if a < 1e-9:
        return float(c[2])
    if disc < 0:
        t = -b / (2.0 * a)
    else:
        t = (-b - float(np.sqrt(disc))) / (2.0 * a)
        if t < 0:
            t = (-b + float(np.sqrt(disc))) / (2.0 * a)
    return float(c[2] + max(0.0, t) * d[2])


class ColorPerceiver:
    """The default perceiver: colour and depth heuristics on the RGB-D frame.

    Args:
        config: Thresholds and sizes; defaults when None.
    """

    name = "color"
    upper_bound = False

    def __init__(self, config: ColorConfig | None = None) -> None:
        self.config = config or ColorConfig()
        self._frame_cache: _Frame | None = None
        # Cut points answered on earlier frames, per truss.
        self._cuts: list[_Remembered] = []
        c = self.config
        bands = tuple(dict.fromkeys((c.red, c.leaf, c.peduncle, c.stem, *c.not_leaf)))
        # Every band's mask of an image in one pass (bands past eight: one pass each).
        self._bands = BandTable(bands[:8])

    def __repr__(self) -> str:
        return f"ColorPerceiver({self.config!r})"

    def forget(self) -> None:
        """Drop the per-frame cache (the next question recomputes everything)."""
        self._frame_cache = None

    # -- frame and ROI --------------------------------------------------------------

    def _frame(self, obs: Observation) -> _Frame:
        f = self._frame_cache
        if f is not None and f.obs is obs:
            return f
        if obs.rgb.ndim != 3 or obs.rgb.shape[2] != 3 or obs.rgb.dtype != np.uint8:
            raise PerceptionError(
                self.name,
                "segment",
                f"rgb must be uint8 HxWx3, got {obs.rgb.dtype} {obs.rgb.shape}",
            )
        if obs.depth.shape != obs.rgb.shape[:2]:
            raise PerceptionError(
                self.name,
                "segment",
                f"depth shape {obs.depth.shape} differs from rgb {obs.rgb.shape[:2]}",
            )
        f = _Frame(obs)
        self._frame_cache = f
        return f

    def _detect(
        self,
        obs: Observation,
        bands: BandMasks,
        depth: NDArray[np.float32],
        scale: int,
        origin: tuple[int, int],
        split: bool = True,
        grouped: bool = True,
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_], list[Group]]:
        """Valid depth, red mask, leaf-band mask and red groups of an image patch.

        ``scale`` is the patch's subsampling step and ``origin`` its top-left corner in
        full-resolution pixels; groups come back in full-resolution pixels. ``split``
        splits groups between rachis strands (find_trusses; crops reuse its boxes).
        """
        valid = depth > 0
        k = 3 if scale == 1 else 1
        red = refine(bands[self.config.red], k, k + 2) & valid
        leafish = bands[self.config.leaf]
        if not grouped:
            return valid, red, leafish, []
        ped = bands[self.config.peduncle]
        hsv = bands.hsv
        if self.config.grouping == "fruits":
            strands = rachises(self.config, obs, hsv, leafish, depth, scale, ped) if split else None
            groups = fruit_groups(self.config, obs, red, depth, scale, origin, strands)
        else:
            strands = rachises(self.config, obs, hsv, leafish, depth, scale, ped) if split else None
            groups = blob_groups(
                self.config, obs, red, depth, scale, origin, red | leafish, strands
            )
        return valid, red, leafish, groups

    def _crop(self, f: _Frame, truss: TrussRef) -> _Crop:
        """The crop around a truss's box: generous enough for the region and the leaf."""
        key = (truss.box, truss.position)
        box = f.crop_boxes.get(key)
        if box is None:
            box = f.crop_boxes[key] = self._crop_box(f.obs, truss)
        if box in f.crops:
            return f.crops[box]
        obs = f.obs
        sl = (slice(box[1], box[3]), slice(box[0], box[2]))
        depth = np.ascontiguousarray(obs.depth[sl])
        bands = self._bands.masks(to_hsv(obs.rgb[sl]))
        valid, red, leafish, groups = self._detect(
            obs, bands, depth, 1, box[:2], split=False, grouped=False
        )
        crop = _Crop(box, bands, valid, red, groups, depth, leafish)
        f.crops[box] = crop
        return crop

    @staticmethod
    def _crop_box(obs: Observation, truss: TrussRef) -> Box:
        """The crop's box: the truss box grown by 10 cm sideways and 14 cm up."""
        k = obs.intrinsics
        z = obs.world_to_pixel(np.asarray(truss.position, float))[2]
        s = px_per_m(obs, z if z > 0.05 else 0.6)
        b = truss.box
        return clip(
            (
                int(b[0] - 0.10 * s),
                int(b[1] - 0.14 * s),
                int(b[2] + 0.10 * s),
                int(min(b[3], b[1] + 0.12 * s) + 0.03 * s),
            ),
            k.width,
            k.height,
        )

    def _locate(self, f: _Frame, truss: TrussRef, question: str) -> tuple[Group, _Crop]:
        """The truss at full resolution: the red pixels of its crop inside its box.

        find_trusses' box (from the frame subsampled by two) is grown by a few pixels
        of slack; the red pixels inside give the full-resolution box, depth and
        centroid (fruit of a neighbour's truss outside the box are not counted).
        """
        crop = self._crop(f, truss)
        hit = crop.located.get(truss.box)
        if hit is not None:
            return hit, crop
        m = 3  # slack for find_trusses' subsampled boxes [px]
        t, ox, oy = truss.box, crop.box[0], crop.box[1]
        h, w = crop.red.shape
        b = (
            max(0, t[0] - m - ox),
            max(0, t[1] - m - oy),
            min(w, t[2] + m - ox),
            min(h, t[3] + m - oy),
        )
        if b[2] > b[0] and b[3] > b[1]:
            sub = (slice(b[1], b[3]), slice(b[0], b[2]))
            vv, uu = nonzero(crop.red[sub])
            if vv.size >= self.config.min_fruit_px:
                dz = crop.depth[sub][vv, uu]
                box = (
                    int(uu.min()) + b[0] + ox,
                    int(vv.min()) + b[1] + oy,
                    int(uu.max()) + 1 + b[0] + ox,
                    int(vv.max()) + 1 + b[1] + oy,
                )
                cen = (float(uu.mean()) + b[0] + ox, float(vv.mean()) + b[1] + oy)
                g = Group(box, int(vv.size), median(dz), cen, 1)
                crop.located[truss.box] = g
                return g, crop
        raise PerceptionError(
            self.name,
            question,
            f"no red fruit of truss '{truss.id}' in its box {list(truss.box)}",
        )

    def _roi(self, crop: _Crop) -> _Roi:
        if crop.roi is not None:
            return crop.roi
        c = self.config
        bands = crop.bands
        ped = bands[c.peduncle] & ~crop.red
        stem = bands[c.stem] & ~crop.red
        other = np.zeros_like(ped)
        for band in c.not_leaf:
            other |= bands[band]
        leaf = refine(crop.leafish & ~ped & ~stem & ~other, 3, 5)
        crop.roi = _Roi(crop.box, leaf, ped & ~leaf, stem, crop.depth, crop.valid, crop.red)
        return crop.roi

    # -- find_trusses ---------------------------------------------------------------

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        """Ripe trusses in view, left to right, ids ``truss0``, ``truss1``, ...

        Detection runs on the frame subsampled by two (boxes within about 2 px); each
        question then re-locates its truss at full resolution.
        """
        t0 = time.perf_counter()
        f = self._frame(obs)
        if f.trusses is not None:
            return f.trusses
        bands, depth = self._half(f)
        _, red, _, groups = self._detect(obs, bands, depth, 2, (0, 0))
        groups = [g for g in groups if g.pixels >= self.config.min_truss_px]
        refs = []
        labels = np.zeros(red.shape, np.int16)
        for k, g in enumerate(groups):
            for mask, box in g.parts or ():
                labels[box[1] : box[3], box[0] : box[2]][mask] = k + 1
            p = obs.pixel_to_world(
                g.centroid[0], g.centroid[1], g.depth + self.config.fruit_radius_m
            )
            refs.append(TrussRef(f"truss{k}", g.box, tuple(float(x) for x in p)))
            f.axes[g.box] = g.axis
        ev = {
            "perceiver": self.name,
            "red_px": int(red.sum()) * 4,
            "groups": [
                {"box": g.box, "px": g.pixels, "blobs": g.blobs, "depth_m": g.depth} for g in groups
            ],
            "red_band": self.config.red.to_json(),
            "min_fruit_px": self.config.min_fruit_px,
            "subsample": 2,
        }
        f.trusses = TrussesAnswer(
            trusses=tuple(refs),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"red_mask_half": red, "truss_labels_half": labels},
        )
        return f.trusses

    # -- Q1 -------------------------------------------------------------------------

    def _stem(self, roi: _Roi, g: Group, s: float) -> tuple[float, float, float, float] | None:
        """The truss's own stem: (u at the cut-point height, centroid u, v, depth).

        Brown components in the rows above the truss box, behind the fruit; each gets a
        line u(v) (stems look slanted off the image centre); the one passing nearest
        the truss's top fruit is its stem (a neighbour plant's stem is ~0.2 m away).
        The first value is that line's column at ``region_above_m``'s middle height;
        the others are the component's centroid and median depth (for 3D).
        """
        key = (g.box, round(s, 3))
        if key in roi.stems:
            return roi.stems[key]
        roi.stems[key] = out = self._find_stem(roi, g, s)
        return out

    def _find_stem(self, roi: _Roi, g: Group, s: float) -> tuple[float, float, float, float] | None:
        c = self.config
        top = g.box[1] - roi.box[1]
        r0 = max(0, int(top - 0.12 * s))
        rows = slice(r0, max(0, int(top)))
        m = roi.stem[rows] & roi.valid[rows] & (roi.depth[rows] > g.depth - 0.03)
        if m.sum() < c.min_peduncle_px:
            return None
        labels, blobs = components(m, c.min_peduncle_px)
        if not blobs:
            return None
        red_top = nonzero(roi.red[top : top + 3])[1] if top >= 0 else np.zeros(0)
        u_top = float(np.mean(red_top)) + roi.box[0] if red_top.size else None
        if u_top is None:
            u_top = 0.5 * (g.box[0] + g.box[2])
        v_at = g.box[1] - 0.5 * (c.region_above_m[0] + c.region_above_m[1]) * s
        best = None
        big = [b for b in blobs if b.area >= c.stem_min_share * blobs[0].area]
        for b in big[:6]:
            sub = labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
            vv, uu = nonzero(sub)
            step = max(1, vv.size // 200)
            vv = vv[::step] + b.box[1] + r0 + roi.box[1]
            uu = uu[::step] + b.box[0] + roi.box[0]
            if np.ptp(vv) >= 4:
                # Least-squares line u(v), closed form (as np.polyfit(vv, uu, 1), faster).
                vm, um = float(vv.mean()), float(uu.mean())
                dv = vv - vm
                slope = float(dv @ (uu - um)) / float(dv @ dv)
                icpt = um - slope * vm
            else:
                slope, icpt = 0.0, float(np.mean(uu))
            u_at = float(slope * v_at + icpt)
            dist = abs(u_at - u_top)
            if best is None or dist < best[0]:
                dz = roi.depth[rows][b.box[1] : b.box[3], b.box[0] : b.box[2]][sub]
                z = median(dz)
                best = (dist, u_at, b.centroid[0] + roi.box[0], b.centroid[1] + r0 + roi.box[1], z)
        if best is None or best[0] > c.stem_reach_m * s:
            return None
        return best[1], best[2], best[3], best[4]

    def _stem_u(self, roi: _Roi, g: Group, s: float) -> float | None:
        st = self._stem(roi, g, s)
        return None if st is None else st[0]

    def _region(self, obs: Observation, g: Group, stem_u: float | None) -> Box:
        c = self.config
        s = px_per_m(obs, g.depth)
        top = g.box[1]
        v0 = top - c.region_above_m[1] * s
        v1 = top - c.region_above_m[0] * s
        cu = 0.5 * (g.box[0] + g.box[2])
        if stem_u is None:
            u0, u1 = cu - 0.5 * c.region_width_m * s, cu + 0.5 * c.region_width_m * s
        else:
            side = 1.0 if cu >= stem_u else -1.0
            a = stem_u - side * c.region_back_m * s
            b = stem_u + side * c.region_side_m * s
            u0, u1 = min(a, b), max(a, b)
        box = (int(round(u0)), int(round(v0)), int(round(u1)) + 1, int(round(v1)) + 1)
        return clip(box, obs.intrinsics.width, obs.intrinsics.height)

    def _occ(self, obs: Observation, truss: TrussRef, question: str) -> _Occ:
        """The occlusion of a truss (cached on its crop: Q1 and Q2 share it)."""
        f = self._frame(obs)
        g, crop = self._locate(f, truss, question)
        hit = crop.occ.get(truss.box)
        if hit is None:
            hit = crop.occ[truss.box] = self._measure_occ(obs, f, g, crop, truss, question)
        return hit

    def _measure_occ(
        self, obs: Observation, f: _Frame, g: Group, crop: _Crop, truss: TrussRef, question: str
    ) -> _Occ:
        c = self.config
        roi = self._roi(crop)
        s = px_per_m(obs, g.depth)
        stem_u = self._stem_u(roi, g, s)
        cut = self._estimate_cut(
            obs, g, crop, np.asarray(truss.position, float), f.axes.get(truss.box)
        )
        ref_depth = g.depth
        if cut.source == "peduncle_kink":
            # The peduncle's bend was seen: the region is centred on the estimate, and
            # a leaf occludes when nearer than the cut point (which may lie behind the
            # fruit's surface).
            r = c.region_radius_m * s
            cu, cv = cut.pixel
            region = (int(cu - r), int(cv - r), int(cu + r) + 1, int(cv + r) + 1)
            ref_depth = max(g.depth, obs.world_to_pixel(cut.point)[2])
        else:
            region = self._region(obs, g, stem_u)
            ext = strand_extension(self.config, cut.strand, roi.box[:2], s)
            if ext is not None and (
                stem_u is None or abs(stem_u - ext[0]) > c.stem_strand_tol_m * s
            ):
                # The stem seen is not where the truss's own rachis leads (a neighbour's,
                # the own one hidden): the region goes where the rachis leads.
                r = c.region_radius_m * s
                region = (
                    int(ext[0] - r),
                    int(ext[1] - r),
                    int(ext[0] + r) + 1,
                    int(ext[1] + r) + 1,
                )
                stem_u = None
        ox, oy = roi.box[0], roi.box[1]
        h, w = roi.leaf.shape
        region = clip(region, ox + w, oy + h)
        region = (max(region[0], ox), max(region[1], oy), region[2], region[3])
        u0, v0, u1, v1 = region[0] - ox, region[1] - oy, region[2] - ox, region[3] - oy
        if u1 <= u0 or v1 <= v0:
            raise PerceptionError(
                self.name, question, f"cut-point region {list(region)} is outside the image"
            )
        front = roi.leaf & roi.valid & (roi.depth < ref_depth - c.front_margin_m)
        rf = front[v0:v1, u0:u1]
        ratio = float(rf.mean())
        labels, blobs = components(front, c.min_leaf_px)
        leaf, leaf_box, best = None, None, 0
        rlab = labels[v0:v1, u0:u1]
        for b in blobs:
            n = int((rlab == b.label).sum())
            if n > best:
                best = n
                leaf_box = (b.box[0] + ox, b.box[1] + oy, b.box[2] + ox, b.box[3] + oy)
                leaf = labels == b.label
        if leaf is None and blobs and rf.any():
            # Front leaf pixels in the region but no large leaf through it: the nearest
            # large front leaf (a leaf split by a fold or a depth edge).
            cu, cv = 0.5 * (u0 + u1), 0.5 * (v0 + v1)

            def gap(b: Any) -> float:
                du = max(b.box[0] - cu, 0.0, cu - b.box[2])
                dv = max(b.box[1] - cv, 0.0, cv - b.box[3])
                return float(np.hypot(du, dv))

            b = min(blobs, key=gap)
            if gap(b) < 0.05 * s:
                leaf_box = (b.box[0] + ox, b.box[1] + oy, b.box[2] + ox, b.box[3] + oy)
                leaf = labels == b.label
        # Leaf in front of the fruit themselves (the box grown by a margin): a truss
        # hidden behind a leaf hides its peduncle too, wherever the region was put.
        m = int(c.fruit_cover_margin_m * s)
        fb = (
            max(0, g.box[0] - m - ox),
            max(0, g.box[1] - m - oy),
            max(0, g.box[2] + m - ox),
            max(0, g.box[3] + m - oy),
        )
        fl = labels[fb[1] : fb[3], fb[0] : fb[2]]
        cover = float(front[fb[1] : fb[3], fb[0] : fb[2]].mean()) if fl.size else 0.0
        if leaf is None and blobs and cover >= c.fruit_cover_ratio:
            b = max(blobs, key=lambda b: int((fl == b.label).sum()))
            if int((fl == b.label).sum()) > 0:
                leaf_box = (b.box[0] + ox, b.box[1] + oy, b.box[2] + ox, b.box[3] + oy)
                leaf = labels == b.label
        return _Occ(
            g,
            roi,
            region,
            stem_u,
            ratio,
            int(roi.leaf[v0:v1, u0:u1].sum()),
            int(rf.sum()),
            front,
            leaf,
            leaf_box,
            cover,
        )

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        """Q1 from the leaf mask over the expected cut-point region, leaf nearer than truss."""
        t0 = time.perf_counter()
        o = self._occ(obs, truss, "occlusion")
        c = self.config
        by_region = o.ratio >= c.occluded_ratio
        by_fruit = o.fruit_cover >= c.fruit_cover_ratio
        occluded = by_region or by_fruit
        ev = {
            "perceiver": self.name,
            "truss_box": o.group.box,
            "truss_depth_m": o.group.depth,
            "roi": o.roi.box,
            "stem_u": o.stem_u,
            "region": o.region,
            "region_px": (o.region[2] - o.region[0]) * (o.region[3] - o.region[1]),
            "leaf_px_in_region": o.leaf_px_region,
            "front_leaf_px_in_region": o.front_px_region,
            "dominant_leaf_box": o.leaf_box,
            "occluded_ratio_threshold": self.config.occluded_ratio,
            "fruit_cover": o.fruit_cover,
            "fruit_cover_threshold": c.fruit_cover_ratio,
            "occluded_by": ("region" if by_region else "")
            + ("+fruit_cover" if by_fruit and by_region else "fruit_cover" if by_fruit else ""),
            "front_margin_m": self.config.front_margin_m,
            "leaf_band": self.config.leaf.to_json(),
        }
        images = {"front_leaf_mask_roi": o.front}
        if o.leaf is not None:
            images["dominant_leaf_mask_roi"] = o.leaf
        return OcclusionAnswer(
            occluded=occluded,
            ratio=o.ratio,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images=images,
        )

    # -- Q2 -------------------------------------------------------------------------

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        """Q2: Eq. 4's argmax over the dominant occluding leaf, back-projected on it.

        The argmax is taken on the leaf's midrib (pixels within ``grasp_midrib_px`` of
        the line through its mask's chord midpoints, :mod:`~harvest_bt.perception.midrib`)
        where a pinch holds the leaf, not on a leaflet beside it. The leaf's attachment
        is taken as its pixel nearest the stem's column (the petiole joins the stem).
        """
        t0 = time.perf_counter()
        o = self._occ(obs, truss, "leaf_grasp_point")
        if o.leaf is None or o.leaf_box is None:
            raise PerceptionError(
                self.name,
                "leaf_grasp_point",
                f"no leaf in front of the cut-point region {list(o.region)} of '{truss.id}'",
            )
        ox, oy = o.roi.box[0], o.roi.box[1]
        lb = (o.leaf_box[0] - ox, o.leaf_box[1] - oy, o.leaf_box[2] - ox, o.leaf_box[3] - oy)
        crop = o.leaf[lb[1] : lb[3], lb[0] : lb[2]]
        cx = ox + lb[0]
        cy = oy + lb[1]
        u0, v0, u1, v1 = o.region
        centre = (0.5 * (u0 + u1) - cx, 0.5 * (v0 + v1) - cy)
        radius = 0.5 * float(np.hypot(u1 - u0, v1 - v0))
        att = None
        vv, uu = nonzero(crop)
        if o.stem_u is not None:
            i = int(np.argmin(np.abs(uu + cx - o.stem_u) + 0.25 * vv))
            att = (float(uu[i]), float(vv[i]))
        c = self.config
        rib = midrib_line(crop, c.midrib_bin_px, pixels=(vv, uu)) if c.grasp_midrib_px > 0 else None
        on_rib = None
        if rib is not None:
            on_rib = np.zeros_like(crop)
            near = rib.distance(uu, vv) <= c.grasp_midrib_px
            on_rib[vv[near], uu[near]] = True
        gs = leaf_grasp_score(crop, centre, radius, att, c.grasp, on_rib)
        u, v = gs.pixel[0] + cx, gs.pixel[1] + cy
        full = np.zeros(obs.depth.shape, bool)
        full[cy : cy + crop.shape[0], cx : cx + crop.shape[1]] = crop
        p = backproject(obs, u, v, self.config.depth_window_px, mask=full)
        ev = {
            "perceiver": self.name,
            "region": o.region,
            "leaf_box": o.leaf_box,
            "leaf_px": int(crop.sum()),
            "attachment": None if att is None else (att[0] + cx, att[1] + cy),
            "score": gs.score,
            "room_px": gs.room_px,
            "weights": {k: getattr(self.config.grasp, k) for k in ("near", "attach", "room")},
            "midrib": None
            if rib is None
            else {
                "point": (rib.origin[0] + cx, rib.origin[1] + cy),
                "direction": rib.direction,
                "bins": rib.bins,
                "rms_px": rib.rms_px,
                "band_px": c.grasp_midrib_px,
                "on_midrib": bool(on_rib is not None and on_rib[gs.pixel[1], gs.pixel[0]]),
            },
        }
        return PointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in p),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"leaf_mask_crop": crop, "grasp_score_crop": gs.score_map},
        )

    # -- Q3 -------------------------------------------------------------------------

    def _strand(
        self,
        obs: Observation,
        roi: _Roi,
        g: Group,
        centre: NDArray[np.float64] | None = None,
        axis: tuple[float, float, float] | None = None,
    ) -> NDArray[np.bool_] | None:
        """The truss's peduncle/rachis strand (a component of peduncle-coloured pixels).

        With ``centre`` (the truss's world position from find_trusses), strands that
        pass no nearer than ``strand_reach_m`` to it in 3D are a neighbour's (crossing
        the truss's box in the image at another depth), unless no strand is near;
        with ``axis`` (the line its fruit lie along), so are strands running more than
        ``strand_axis_angle`` across it (a neighbour's rachis crossing it).
        """
        c = self.config
        # Near the fruit's depth (the peduncle sits above the fruit, so a little nearer
        # to a camera looking down), and not inside a leaf (leaf midribs share the
        # peduncle's colour).
        near = roi.valid & (np.abs(roi.depth - g.depth) < c.group_depth_m)
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9))
        in_leaf = cv2.dilate(roi.leaf.astype(np.uint8), k) > 0
        labels, blobs = components(roi.peduncle & near & ~in_leaf, c.min_peduncle_px)
        gb = (
            g.box[0] - roi.box[0],
            g.box[1] - roi.box[1],
            g.box[2] - roi.box[0],
            g.box[3] - roi.box[1],
        )
        # The truss's own strand runs among its fruit (the rachis) and up out of them
        # (the peduncle): most pixels inside the fruit box, preferring strands that
        # reach above it; else the strand nearest the box.
        inside = labels[max(0, gb[1]) : gb[3], max(0, gb[0]) : gb[2]]
        counts = np.bincount(inside.ravel(), minlength=len(labels) and int(labels.max()) + 1)
        ranked = []
        for b in blobs:
            n_in = int(counts[b.label]) if b.label < len(counts) else 0
            d = max(0, gb[1] - b.box[3]) + max(0, b.box[0] - gb[2], gb[0] - b.box[2])
            ranked.append(((n_in * (2 if b.box[1] < gb[1] else 1), -d), b))
        ranked.sort(key=lambda kb: kb[0], reverse=True)
        best = ranked[0][1] if ranked else None
        if centre is not None:
            # The best-ranked strand near the truss in 3D (checked in rank order).
            for _, b in ranked:
                if self._near_strand(obs, roi, labels, b, centre, axis):
                    best = b
                    break
        if best is None:
            return None
        return self._chain_up(obs, roi, labels, blobs, best.label, g)

    def _near_strand(
        self,
        obs: Observation,
        roi: _Roi,
        labels: NDArray[np.int32],
        b: Any,
        centre: NDArray[np.float64],
        axis: tuple[float, float, float] | None = None,
    ) -> bool:
        """Whether a strand piece could be the truss's own.

        It must be elongated, pass within ``strand_reach_m`` of ``centre`` and, when
        long enough to tell, run along ``axis``.
        """
        c = self.config
        sub = (slice(b.box[1], b.box[3]), slice(b.box[0], b.box[2]))
        bv, bu = nonzero(labels[sub] == b.label)
        step = max(1, bv.size // 100)
        bv, bu = bv[::step] + b.box[1], bu[::step] + b.box[0]
        q = np.stack([bu, bv], 1).astype(float)
        if elongation(q - q.mean(0), 0.5) is not True:
            return False  # compact: a calyx, not a strand
        z = roi.depth[bv, bu].astype(float) + c.peduncle_radius_m
        pts = world_points(obs, q[:, 0] + roi.box[0], q[:, 1] + roi.box[1], z)
        if float(np.linalg.norm(pts - centre, axis=1).min()) >= c.strand_reach_m:
            return False
        if axis is not None and len(pts) >= 10:
            _, sv3, vt3 = np.linalg.svd(pts - pts.mean(0), full_matrices=False)
            if 4.0 * sv3[0] / np.sqrt(len(pts)) >= 0.04:  # long enough to have a direction
                return abs(float(vt3[0] @ np.asarray(axis))) >= np.cos(c.strand_axis_angle)
        return True

    def _chain_up(
        self,
        obs: Observation,
        roi: _Roi,
        labels: NDArray[np.int32],
        blobs: list[Any],
        first: int,
        g: Group,
    ) -> NDArray[np.bool_]:
        """The strand continued upwards across the gaps a leaf in front leaves in it.

        A leaf over the peduncle cuts the strand into pieces; pieces above the strand's
        top, within ``strand_gap_m`` of it in the image and ``strand_gap_depth_m`` of
        its top's depth, are the same peduncle/rachis (joined one at a time, from the
        truss up towards the stem).
        """
        c = self.config
        s = px_per_m(obs, g.depth)
        strand = labels == first
        used = {first}
        reach = c.strand_gap_m * s
        vv, uu = nonzero(strand)
        pix = np.stack([uu, vv], 1).astype(float)
        pieces: dict[int, Any] = {}
        for _ in range(6):
            top_v = percentile(pix[:, 1], 10)
            upper = pix[pix[:, 1] <= top_v + reach]
            upper = upper[:: max(1, len(upper) // 200)]
            lo, hi = upper.min(0) - reach, upper.max(0) + reach
            near = [
                b
                for b in blobs
                if b.label not in used
                and b.centroid[1] < top_v
                and not (
                    b.box[2] < lo[0] or b.box[0] > hi[0] or b.box[3] < lo[1] or b.box[1] > hi[1]
                )
            ]
            if not near:
                break
            q = pix[:: max(1, len(pix) // 300)]
            axis = np.linalg.svd(q - q.mean(0), full_matrices=False)[2][0]
            top = pix[pix[:, 1] <= top_v + 2].astype(int)
            z_top = median(roi.depth[top[:, 1], top[:, 0]])
            pick, pick_gap, pick_pix = None, reach, None
            for b in near:
                piece = pieces.get(b.label)
                if piece is None:
                    piece = pieces[b.label] = self._piece(roi, labels, b)
                if piece is None:
                    continue  # too small, or compact: a calyx on a fruit, not strand
                bp, few, direction, bz = piece
                # Only points of the strand's top within pick_gap of the piece's box can
                # come nearer than pick_gap (the same minimum, fewer pairs).
                flo, fhi = few.min(0) - pick_gap, few.max(0) + pick_gap
                cand = upper[
                    (upper[:, 0] > flo[0])
                    & (upper[:, 0] < fhi[0])
                    & (upper[:, 1] > flo[1])
                    & (upper[:, 1] < fhi[1])
                ]
                if not len(cand):
                    continue
                du = few[:, None, 0] - cand[None, :, 0]
                dv = few[:, None, 1] - cand[None, :, 1]
                gap = float(np.sqrt((du * du + dv * dv).min()))
                if gap >= pick_gap:
                    continue
                if abs(float(direction @ axis)) < np.cos(c.strand_gap_angle):
                    continue  # across the strand: a calyx's rim, not its continuation
                if abs(bz - z_top) < c.strand_gap_depth_m:
                    pick, pick_gap, pick_pix = b, gap, bp
            if pick is None:
                break
            used.add(pick.label)
            strand[pick.box[1] : pick.box[3], pick.box[0] : pick.box[2]] |= (
                labels[pick.box[1] : pick.box[3], pick.box[0] : pick.box[2]] == pick.label
            )
            pix = np.concatenate([pix, pick_pix])
        return strand

    @staticmethod
    def _piece(
        roi: _Roi, labels: NDArray[np.int32], b: Any
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float] | None:
        """A strand piece's pixels, its subsample, image direction and median depth.

        None when it has fewer than 4 pixels or is compact (a calyx, not strand).
        """
        sub = (slice(b.box[1], b.box[3]), slice(b.box[0], b.box[2]))
        own = labels[sub] == b.label
        bv, bu = nonzero(own)
        if bv.size < 4:
            return None
        bp = np.stack([bu + b.box[0], bv + b.box[1]], 1).astype(float)
        few = bp[:: max(1, len(bp) // 100)]
        _, sv, bvt = np.linalg.svd(few - few.mean(0), full_matrices=False)
        if sv[1] > 0.5 * sv[0]:
            return None
        return bp, few, bvt[0], median(roi.depth[sub][own])

    def _half(self, f: _Frame) -> tuple[BandMasks, NDArray[np.float32]]:
        """Band masks and depth of the frame subsampled by two (cached per frame)."""
        if f.half is None or f.half_depth is None:
            f.half = self._bands.masks(to_hsv(subsample(f.obs.rgb, 2)))
            f.half_depth = subsample(f.obs.depth, 2)
        return f.half, f.half_depth

    def _stems(self, f: _Frame) -> list[Stem]:
        """Stems seen in depth in the whole frame (subsampled by two), cached per frame."""
        if f.stems is None:
            bands, depth = self._half(f)
            mask = bands[self.config.stem] & ~bands[self.config.red]
            f.stems = find_stems(f.obs, mask, depth, 2, self.config.stem_radius_m)
        return f.stems

    def _stem_axis(
        self, obs: Observation, roi: _Roi, g: Group, pts: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.float64] | None, str]:
        """World (x, y) of the truss's own stem's axis, and how it was found.

        In 3D first: of the stems seen in depth, the one the truss's strand comes
        closest to (a peduncle starts at its stem; a neighbour's is a plant spacing
        away), among those behind the truss's fruit (a rachis hanging vertically, or a
        lifted leaf's petiole, among the fruit piles up like a stem too); else the
        brown component above the truss in the image.
        """
        if pts is not None and len(pts):
            c = self.config
            cam = obs.cam_to_world[:2, 3]
            fruit = obs.pixel_to_world(g.centroid[0], g.centroid[1], g.depth + c.fruit_radius_m)
            reach = float(np.linalg.norm(fruit[:2] - cam)) + c.stem_behind_m
            behind = [
                st
                for st in self._stems(self._frame(obs))
                if float(np.linalg.norm(np.asarray(st.xy) - cam)) >= reach
            ]
            hit = nearest_stem(behind, pts, c.kink_reach_m)
            if hit is not None:
                return np.asarray(hit[0].xy, float), "depth"
        st = self._stem(roi, g, px_per_m(obs, g.depth))
        if st is None:
            return None, "none"
        xy = obs.pixel_to_world(st[1], st[2], st[3] + self.config.stem_radius_m)[:2]
        return xy, "image"

    def _stem_near_fruit(self, obs: Observation, g: Group) -> NDArray[np.float64] | None:
        """World (x, y) of the stem seen in depth behind the truss and nearest its fruit.

        For when the strand does not lead to a stem (a leaf hides the peduncle): among
        the stems behind the fruit (as in :meth:`_stem_axis`), the one nearest the
        fruit's centroid horizontally, within ``stem_fruit_reach_m``; else the only
        such stem within ``stem_fruit_far_m`` (none when two are that near); else None.
        """
        c = self.config
        cam = obs.cam_to_world[:2, 3]
        fruit = obs.pixel_to_world(g.centroid[0], g.centroid[1], g.depth + c.fruit_radius_m)
        reach = float(np.linalg.norm(fruit[:2] - cam)) + c.stem_behind_m
        best, best_d = None, c.stem_fruit_reach_m
        far: list[NDArray[np.float64]] = []
        for st in self._stems(self._frame(obs)):
            xy = np.asarray(st.xy, float)
            if float(np.linalg.norm(xy - cam)) < reach:
                continue
            d = float(np.linalg.norm(xy - fruit[:2]))
            if d < best_d:
                best, best_d = xy, d
            if d < c.stem_fruit_far_m:
                far.append(xy)
        if best is None and len(far) == 1:
            # The fruit seen are the truss's nearest to the camera (the rest hidden):
            # their centroid lies farther from the own stem than the truss's does.
            best = far[0]
        return best

    def _estimate_cut(
        self,
        obs: Observation,
        g: Group,
        crop: _Crop,
        centre: NDArray[np.float64] | None = None,
        axis: tuple[float, float, float] | None = None,
    ) -> _Cut:
        """The cut point of a located truss (cached on the crop; see :meth:`cut_point`)."""
        if crop.cut is not None:
            return crop.cut
        c = self.config
        roi = self._roi(crop)
        fruit_axis = axis
        strand = self._strand(obs, roi, g, centre, axis)
        ev: dict[str, Any] = {
            "perceiver": self.name,
            "truss_box": g.box,
            "roi": roi.box,
            "peduncle_px": 0 if strand is None else int(strand.sum()),
            "peduncle_band": c.peduncle.to_json(),
        }
        axis = None
        source = "fallback_offset"
        p = None
        if strand is not None:
            vv, uu = nonzero(strand)
            z = roi.depth[vv, uu].astype(float) + c.peduncle_radius_m
            uf = uu + roi.box[0]
            vf = vv + roi.box[1]
            pts = world_points(obs, uf.astype(float), vf.astype(float), z)
            order = np.argsort(vv)
            top = pts[order[: max(3, len(pts) // 20)]].mean(0)
            near = np.linalg.norm(pts - top, axis=1) < c.peduncle_fit_m
            stem, ev["stem_from"] = self._stem_axis(obs, roi, g, pts)
            if ev["stem_from"] == "image":
                # A stem seen in depth behind the fruit beats a brown image column (a
                # lifted leaf's petiole, or a stem's edge beside a leaf, looks alike).
                alt = self._stem_near_fruit(obs, g)
                if alt is not None:
                    stem, ev["stem_from"] = alt, "depth_near_fruit"
            if stem is None:
                stem = self._stem_near_fruit(obs, g)
                if stem is not None:
                    ev["stem_from"] = "depth_near_fruit"
            kink = None if stem is None else kink_fit(self.config, pts, stem)
            zone = None if stem is None or kink is not None else near_stem_fit(c, pts, stem)
            if kink is not None:
                p, d, info = kink
                axis = tuple(float(x) for x in d)
                source = "peduncle_kink"
                ev.update(info)
                ev["stem_axis_xy"] = [float(x) for x in stem]
            elif zone is not None and stem is not None:
                p, d, info = zone
                axis = tuple(float(x) for x in d)
                source = "peduncle_near_stem"
                ev.update(info)
                ev["stem_axis_xy"] = [float(x) for x in stem]
            elif near.sum() >= c.min_peduncle_px:
                steep = float(np.tan(c.max_peduncle_tilt))
                far = None
                if stem is not None:
                    far = percentile(np.linalg.norm(pts[:, :2] - stem, axis=1), 5.0)
                    ev["strand_from_stem_m"] = far
                q, ctr, sv, d, slope = _line_fit(pts[near])
                if far is not None and far > c.peduncle_zone_m and slope <= steep:
                    # Seen only far from the stem and not steep at its top: a rachis
                    # seen whole is one line over its length (a piece of calyx or leaf
                    # vein at its top bends a fit of the top alone).
                    q, ctr, sv, d, slope = _line_fit(pts[:: max(1, len(pts) // 400)])
                anchor = ctr + d * (float(((q - ctr) @ d).min()) - c.peduncle_radius_m)
                dxy = d[:2]
                n2 = float(dxy @ dxy)
                source = "peduncle"
                length = 4.0 * float(sv[0]) / np.sqrt(len(q))
                ev["fit_length_m"] = float(length)
                if (
                    far is not None
                    and far > c.peduncle_zone_m
                    and (length < c.rachis_piece_m or slope < c.rachis_min_slope)
                ):
                    # Seen only far from the stem, and short or flat: a calyx or a
                    # fragment, not a line that leads to the peduncle.
                    source = "stem_prior"
                elif stem is not None and n2 > 1e-4:
                    t = float((stem - ctr[:2]) @ dxy) / n2
                    anchor = ctr + d * (t + c.stem_radius_m / np.sqrt(n2))
                    if slope > steep:
                        # Too steep for a peduncle: the rachis is seen, the peduncle hidden.
                        # Take the rachis line back to the stem, drop to where a peduncle
                        # of nominal tilt would leave it, and use that tilt.
                        d, anchor = peduncle_prior(self.config, ctr + d * t, stem, dxy, slope)
                        source = "peduncle_prior"
                    elif far is not None and far > c.peduncle_zone_m:
                        # A rachis piece seen far from the stem: its line leads back to
                        # the stem, the peduncle (hidden) at nominal tilt from there.
                        d, anchor = peduncle_prior(self.config, ctr + d * t, stem, dxy, slope)
                        source = "rachis_prior"
                ev["stem_axis_xy"] = None if stem is None else [float(x) for x in stem]
                ev["fit_slope"] = slope
                ev["fit_points"] = int(near.sum())
                ev["fit_spread_m"] = [float(x) for x in sv / np.sqrt(len(q))]
                if source != "stem_prior":
                    p = anchor + d * c.cut_fraction * c.peduncle_length_m
                    axis = tuple(float(x) for x in d)
        if p is None:
            stem_xy = ev.get("stem_axis_xy")
            if stem_xy is None and "stem_from" not in ev:
                stem_xy = self._stem_near_fruit(obs, g)
                ev["stem_from"] = "none" if stem_xy is None else "depth_near_fruit"
            elif stem_xy is None and strand is not None:
                stem_xy = stem
            if stem_xy is not None:
                fruit = obs.pixel_to_world(g.centroid[0], g.centroid[1], g.depth + c.fruit_radius_m)
                z, ev["truss_top"] = self._hang_height(obs, roi, g, fruit)
                p, d = stem_prior(c, np.asarray(stem_xy, float), fruit, z)
                axis = tuple(float(x) for x in d)
                source = "stem_prior"
                ev["stem_axis_xy"] = [float(x) for x in stem_xy]
        clean_kink = source == "peduncle_kink" and ev.get("fit_rms_m", 1.0) < c.kink_clean_rms_m
        if p is not None and centre is not None and fruit_axis is not None and not clean_kink:
            own = self._stem_on_fruit_line(obs, centre, fruit_axis, ev.get("stem_axis_xy"))
            if own is not None:
                # The answer's stem is off the line the truss's fruit lead back along,
                # another stem is on it: the answer followed a neighbour plant's
                # strand (trusses crossing). A nominal peduncle from the own stem.
                ev["off_fruit_line"] = {"source": source, "stem_axis_xy": ev["stem_axis_xy"]}
                fruit = obs.pixel_to_world(g.centroid[0], g.centroid[1], g.depth + c.fruit_radius_m)
                # The box's top may be the neighbour's (its fruit in the box): the
                # height from the own fruit line, followed back towards the stem, near
                # the truss's position from find_trusses (its own fruit's centroid).
                z = _line_height(centre, fruit_axis, own, c.fruit_line_rho_m)
                lo, hi = c.fruit_line_hang_m
                z = float(np.clip(z + c.fruit_line_rise_m, centre[2] + lo, centre[2] + hi))
                ev["truss_top"] = "fruit_line"
                p, d = stem_prior(c, own, fruit, z)
                axis = tuple(float(x) for x in d)
                source = "stem_prior"
                ev["stem_from"] = "fruit_line"
                ev["stem_axis_xy"] = [float(x) for x in own]
        if p is None:
            top = obs.pixel_to_world(
                0.5 * (g.box[0] + g.box[2]), g.box[1], g.depth + c.fruit_radius_m
            )
            p = top + np.asarray(c.fallback_offset_m)
        u, v, _ = obs.world_to_pixel(p)
        ev["source"] = source
        ev["peduncle_seen"] = source in _SEEN
        err = _EXPECTED_ERROR_M.get(source, 0.15)
        if source == "peduncle_kink":
            err = _kink_error(c, err, int(ev["peduncle_points"]), float(ev["kink_m"]))
        if ev.get("truss_top") == "seen":
            err = c.truss_top_error_m
        elif ev.get("truss_top") == "sliver":
            err = 2.5 * err
        ev["expected_error_m"] = err
        crop.cut = _Cut(np.asarray(p, float), (float(u), float(v)), axis, source, ev, strand)
        return crop.cut

    def _stem_on_fruit_line(
        self,
        obs: Observation,
        centre: NDArray[np.float64],
        fruit_axis: tuple[float, float, float],
        used: list[float] | None,
    ) -> NDArray[np.float64] | None:
        """The truss's own stem by its fruit line, when the stem used is off that line.

        A truss's peduncle and rachis leave its stem in one vertical plane, so the
        line its fruit lie along, followed back up, passes the own stem (within a
        few centimetres: the fruit alternate sides of the rachis); a neighbour
        plant's stem is a plant spacing to the side. Returns the stem seen in depth
        behind the truss nearest that line (within ``stem_line_match_m``, at least
        3 cm back along it) when the stem ``used`` lies farther than
        ``stem_line_veto_m`` from it; else None.
        """
        c = self.config
        if used is None or c.stem_line_veto_m <= 0:
            return None
        d = -np.asarray(fruit_axis[:2], float)
        n = float(np.linalg.norm(d))
        if n < 0.2:
            return None  # a truss hanging near vertical: the line says little
        d /= n
        side = np.array([-d[1], d[0]])
        ctr = np.asarray(centre[:2], float)
        off = abs(float((np.asarray(used, float) - ctr) @ side))
        if off <= c.stem_line_veto_m:
            return None
        cam = obs.cam_to_world[:2, 3]
        reach = float(np.linalg.norm(ctr - cam)) + c.stem_behind_m
        best, best_off = None, c.stem_line_match_m
        for st in self._stems(self._frame(obs)):
            xy = np.asarray(st.xy, float)
            if float(np.linalg.norm(xy - cam)) < reach or float((xy - ctr) @ d) < 0.03:
                continue
            o = abs(float((xy - ctr) @ side))
            if o < best_off and float(np.linalg.norm(xy - np.asarray(used, float))) > 0.05:
                best, best_off = xy, o
        return best

    def _hang_height(
        self, obs: Observation, roi: _Roi, g: Group, fruit: NDArray[np.float64]
    ) -> tuple[float, str]:
        """Cut-point height guessed from the seen fruit, and whether the truss top is seen.

        A leaf in front over most of the band just above the fruit box hides the
        truss's top: ``truss_hang_m`` above the seen fruit's centroid (``hidden``;
        ``sliver`` when the seen fruit are shorter than one fruit, a guess either way).
        Else the box top is the truss's top: ``truss_top_hang_m`` above it (``seen``).
        """
        c = self.config
        s = px_per_m(obs, g.depth)
        t = g.box[1] - roi.box[1]
        rows = slice(max(0, t - int(c.truss_top_band_m * s)), max(0, t))
        cols = slice(max(0, g.box[0] - roi.box[0]), max(0, g.box[2] - roi.box[0]))
        front = roi.leaf[rows, cols] & roi.valid[rows, cols]
        front &= roi.depth[rows, cols] < g.depth - c.front_margin_m
        if front.size and float(front.mean()) < c.truss_top_leaf_share:
            top = obs.pixel_to_world(
                0.5 * (g.box[0] + g.box[2]), g.box[1], g.depth + c.fruit_radius_m
            )
            return float(top[2]) + c.truss_top_hang_m, "seen"
        short = g.box[3] - g.box[1] < 2.0 * c.fruit_radius_m * s
        return float(fruit[2]) + c.truss_hang_m, "sliver" if short else "hidden"

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: the peduncle's cut point from a 3D fit of its pixels, anchored at the stem.

        The strand of peduncle-coloured pixels above the truss is back-projected; its
        height against the distance from the stem's axis is fitted by a hinge (the
        peduncle's bend into the rachis), and the cut point lies ``cut_fraction`` of
        the peduncle from the stem's surface. Without a bend: a straight fit of the
        strand's top anchored at the stem (with a nominal peduncle when the strand is
        too steep to be one, or seen only far from the stem: ``peduncle_prior``,
        ``rachis_prior``). When the strand is only a calyx or a flat fragment far from
        the stem, or there is none, but a stem is seen in depth behind the fruit:
        ``stem_prior``, a nominal peduncle leaving that stem towards the fruit at a
        height guessed from the seen fruit (``truss_top`` in the evidence says how).
        With no stem either: the truss top plus ``fallback_offset_m``. The evidence's
        ``expected_error_m`` is the typical error of the answer's kind [m] (for a bend,
        more when it was fitted on few peduncle points or found beyond a peduncle's
        reach: ``kink_full_points``, ``kink_far_m``). An answer
        on an earlier frame for the same truss (its world position within
        ``recall_reach_m``) of a smaller expected error stands instead (the peduncle
        seen before a hand lifting the leaf hid it); the evidence's ``recalled`` then
        holds this frame's answer. :meth:`forget_history` drops those (a new scene).
        """
        t0 = time.perf_counter()
        f = self._frame(obs)
        g, crop = self._locate(f, truss, "cut_point")
        cut = self._estimate_cut(
            obs, g, crop, np.asarray(truss.position, float), f.axes.get(truss.box)
        )
        point = tuple(float(x) for x in cut.point)
        pixel, axis, source, ev = cut.pixel, cut.axis, cut.source, dict(cut.evidence)
        earlier = self._recall(f, truss, float(ev["expected_error_m"]))
        if earlier is not None:
            # An earlier frame's answer for this truss was of a surer kind (e.g. the
            # peduncle seen before a lifted leaf's hand hid it): it stands, this
            # frame's said in the evidence. Trusses hang still from their stem.
            ev = dict(earlier.evidence)
            ev["recalled"] = {
                "from_time_s": earlier.evidence.get("frame_time_s"),
                "this_frame": {
                    "source": source,
                    "point": point,
                    "expected_error_m": cut.evidence["expected_error_m"],
                },
            }
            point, axis, source = earlier.point, earlier.axis, earlier.source
            u, v, _ = obs.world_to_pixel(np.asarray(point))
            pixel = (float(u), float(v))
        ev["frame_time_s"] = float(obs.sim_time)
        answer = CutPointAnswer(
            pixel=pixel,
            point=point,
            axis=axis,
            source=source,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={} if cut.strand is None else {"peduncle_mask_roi": cut.strand},
        )
        if earlier is None and self.config.recall_reach_m > 0:
            self._remember(f, truss, answer)
        return answer

    def forget_history(self) -> None:
        """Drop the cut points remembered from earlier frames (a new scene)."""
        self._cuts = []

    def _recall(self, f: _Frame, truss: TrussRef, expected_error_m: float) -> CutPointAnswer | None:
        """An earlier frame's answer for this truss of a smaller expected error, or None.

        The truss is the one remembered nearest its world position, within
        ``recall_reach_m``, answered on another frame; when this frame's trusses were
        found, this truss must also be the one of them nearest the remembered position
        (neighbour plants' trusses can hang a few centimetres apart).
        """
        reach = self.config.recall_reach_m
        if reach <= 0 or not self._cuts:
            return None
        pos = np.asarray(truss.position, float)
        d = [float(np.linalg.norm(m.position - pos)) for m in self._cuts]
        k = int(np.argmin(d))
        m = self._cuts[k]
        if d[k] >= reach or m.frame is f.obs:
            return None
        if f.trusses is not None:
            others = [
                float(np.linalg.norm(np.asarray(t.position, float) - m.position))
                for t in f.trusses.trusses
                if t.box != truss.box
            ]
            if others and min(others) <= d[k]:
                return None
        a = m.answer
        return a if float(a.evidence["expected_error_m"]) < expected_error_m else None

    def _remember(self, f: _Frame, truss: TrussRef, answer: CutPointAnswer) -> None:
        pos = np.asarray(truss.position, float)
        reach = self.config.recall_reach_m
        self._cuts = [
            m
            for m in self._cuts
            if m.frame is f.obs or float(np.linalg.norm(m.position - pos)) >= reach
        ]
        self._cuts.append(_Remembered(pos, answer, f.obs))
