"""ColorPerceiver: the default perceiver, OpenCV and numpy on the RGB-D frame only.

It sees the images and the calibration, never simulator state:

- ripe fruit: red in HSV, refined by morphology, connected components grouped into
  trusses when their boxes touch (a gap scaled to metres by depth) and their depths
  agree;
- leaves: the paper's rule (hue 17-42 on OpenCV's scale, S > 40, V > 40), refined by
  morphology and connected components; a leaf pixel occludes when it is nearer than
  the truss by a margin (depth ordering);
- Q1: the share of occluding leaf pixels over the expected peduncle region, a box
  above the truss sized in metres;
- Q2: argmax of the Eq. 4 stand-in over the dominant occluding leaf;
- Q3: stem/peduncle-coloured pixels above the truss, else the truss top plus an offset;
- pixels to world by Eq. 6 (median depth window, invalid zeros ignored).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.geometry import backproject, px_per_m
from harvest_bt.perception.grasp_score import GraspScoreWeights, leaf_grasp_score
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import (
    LEAF_BAND,
    RED_BAND,
    HueBand,
    components,
    refine,
    to_hsv,
)

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class ColorConfig:
    """Thresholds and sizes of the colour perceiver.

    Attributes:
        red: HSV band of ripe fruit.
        leaf: HSV band of leaves (the paper's rule by default).
        peduncle: HSV band of peduncle and rachis (dark green; inside the paper's leaf
            hue range, told apart by lower saturation and value); removed from leaves.
        stem: HSV band of the main stem (brown); removed from leaves.
        min_fruit_px: Smallest red component kept in [px].
        min_leaf_px: Smallest leaf component kept in [px].
        group_gap_m: Red blobs closer than this (in the image, scaled by depth) join
            one truss in [m].
        group_depth_m: ... and only if their depths differ by less than this in [m].
        fruit_radius_m: Typical fruit radius, surface-to-centre depth offset in [m].
        region_height_m: Height of the expected peduncle region above the truss in [m].
        region_width_m: Width of that region in [m].
        region_overlap_m: How far the region reaches down into the truss box in [m].
        front_margin_m: A leaf pixel occludes when nearer than the truss by this in [m].
        occluded_ratio: Q1 says occluded when the ratio reaches this.
        peduncle_radius_m: Surface-to-axis depth offset of the peduncle in [m].
        min_peduncle_px: Fewest stem pixels in the region to trust them in [px].
        peduncle_fit_m: Peduncle points within this of its top are fitted in [m].
        peduncle_length_m: Nominal peduncle length in [m] (scenes: 0.06-0.08).
        cut_fraction: Cut point position along the peduncle from the stem, 0..1.
        stem_radius_m: Radius of the main stem in [m].
        fallback_offset_m: Cut point = truss top centre + this world offset when no
            peduncle is seen in [m].
        depth_window_px: Half size of the depth median window in [px].
        grasp: Weights of the Eq. 4 stand-in.
    """

    red: HueBand = RED_BAND
    leaf: HueBand = LEAF_BAND
    peduncle: HueBand = field(default_factory=lambda: HueBand(30, 46, 40, 40, 186, 135))
    stem: HueBand = field(default_factory=lambda: HueBand(10, 30, 60, 35, 255, 125))
    min_fruit_px: int = 30
    min_leaf_px: int = 60
    group_gap_m: float = 0.02
    group_depth_m: float = 0.10
    fruit_radius_m: float = 0.027
    region_height_m: float = 0.06
    region_width_m: float = 0.04
    region_overlap_m: float = 0.0
    front_margin_m: float = 0.01
    occluded_ratio: float = 0.05
    peduncle_radius_m: float = 0.004
    min_peduncle_px: int = 8
    peduncle_fit_m: float = 0.04
    peduncle_length_m: float = 0.07
    cut_fraction: float = 0.55
    stem_radius_m: float = 0.011
    fallback_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.03)
    depth_window_px: int = 2
    grasp: GraspScoreWeights = field(default_factory=GraspScoreWeights)

    def __post_init__(self) -> None:
        if not 0.0 <= self.occluded_ratio <= 1.0:
            raise ValueError(f"occluded_ratio must be in [0, 1], got {self.occluded_ratio}")
        for name in ("group_gap_m", "region_height_m", "region_width_m", "group_depth_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"ColorConfig.{name} must be > 0 m, got {getattr(self, name)}")


@dataclass(frozen=True)
class _Seg:
    """Masks of one frame, computed once per observation."""

    red: NDArray[np.bool_]
    leaf: NDArray[np.bool_]
    peduncle: NDArray[np.bool_]
    stem: NDArray[np.bool_]
    valid: NDArray[np.bool_]


@dataclass(frozen=True)
class _Group:
    box: Box
    pixels: int
    depth: float
    centroid: tuple[float, float]
    blobs: int


@dataclass(frozen=True)
class _Occ:
    group: _Group
    region: Box
    truss_depth: float
    ratio: float
    front: NDArray[np.bool_]
    leaf_px_region: int
    front_px_region: int
    leaf: NDArray[np.bool_] | None
    leaf_box: Box | None


def _union(a: Box, b: Box) -> Box:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def _touch(a: Box, b: Box, gap: float) -> bool:
    return not (a[2] + gap < b[0] or b[2] + gap < a[0] or a[3] + gap < b[1] or b[3] + gap < a[1])


def _clip(box: Box, w: int, h: int) -> Box:
    return (max(0, box[0]), max(0, box[1]), min(w, box[2]), min(h, box[3]))


class ColorPerceiver:
    """The default perceiver: colour and depth heuristics on the RGB-D frame.

    Args:
        config: Thresholds and sizes; defaults when None.
    """

    name = "color"
    upper_bound = False

    def __init__(self, config: ColorConfig | None = None) -> None:
        self.config = config or ColorConfig()
        self._cache: tuple[int, Observation, _Seg] | None = None

    def __repr__(self) -> str:
        return f"ColorPerceiver({self.config!r})"

    # -- segmentation ---------------------------------------------------------------

    def _seg(self, obs: Observation) -> _Seg:
        if self._cache is not None and self._cache[1] is obs:
            return self._cache[2]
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
        c = self.config
        hsv = to_hsv(obs.rgb)
        valid = np.isfinite(obs.depth) & (obs.depth > 0)
        red = refine(c.red.mask(hsv), 3, 5) & valid
        peduncle = c.peduncle.mask(hsv) & ~red
        stem = c.stem.mask(hsv) & ~red
        leaf = refine(c.leaf.mask(hsv) & ~peduncle & ~stem, 3, 5)
        seg = _Seg(red, leaf, peduncle & ~leaf, stem, valid)
        self._cache = (id(obs), obs, seg)
        return seg

    def _groups(self, obs: Observation, seg: _Seg) -> tuple[list[_Group], NDArray[np.int32]]:
        c = self.config
        labels, blobs = components(seg.red, c.min_fruit_px)
        if not blobs:
            return [], labels
        depth = obs.depth
        z = [
            float(
                np.median(
                    depth[b.box[1] : b.box[3], b.box[0] : b.box[2]][
                        labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
                    ]
                )
            )
            for b in blobs
        ]
        parent = list(range(len(blobs)))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for i in range(len(blobs)):
            for j in range(i + 1, len(blobs)):
                gap = c.group_gap_m * px_per_m(obs, min(z[i], z[j]))
                if abs(z[i] - z[j]) < c.group_depth_m and _touch(blobs[i].box, blobs[j].box, gap):
                    parent[find(i)] = find(j)
        members: dict[int, list[int]] = {}
        for i in range(len(blobs)):
            members.setdefault(find(i), []).append(i)
        groups = []
        for idx in members.values():
            box = blobs[idx[0]].box
            for i in idx[1:]:
                box = _union(box, blobs[i].box)
            area = sum(blobs[i].area for i in idx)
            cu = sum(blobs[i].centroid[0] * blobs[i].area for i in idx) / area
            cv = sum(blobs[i].centroid[1] * blobs[i].area for i in idx) / area
            zz = float(np.median([z[i] for i in idx]))
            groups.append(_Group(box, area, zz, (cu, cv), len(idx)))
        groups.sort(key=lambda g: g.centroid[0])
        return groups, labels

    def _locate(self, obs: Observation, seg: _Seg, truss: TrussRef, question: str) -> _Group:
        groups, _ = self._groups(obs, seg)
        best, best_overlap = None, 0
        for g in groups:
            b = truss.box
            ov = max(0, min(g.box[2], b[2]) - max(g.box[0], b[0])) * max(
                0, min(g.box[3], b[3]) - max(g.box[1], b[1])
            )
            if ov > best_overlap:
                best, best_overlap = g, ov
        if best is None:
            u, v, d = obs.world_to_pixel(np.asarray(truss.position))
            for g in groups:
                if g.box[0] <= u < g.box[2] and g.box[1] <= v < g.box[3]:
                    return g
            raise PerceptionError(
                self.name,
                question,
                f"no red fruit of truss '{truss.id}' near its box {list(truss.box)} "
                f"({len(groups)} red groups in view)",
            )
        return best

    # -- find_trusses ---------------------------------------------------------------

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        """Ripe trusses in view, left to right, ids ``truss0``, ``truss1``, ..."""
        t0 = time.perf_counter()
        seg = self._seg(obs)
        groups, _ = self._groups(obs, seg)
        refs = []
        for k, g in enumerate(groups):
            p = obs.pixel_to_world(
                g.centroid[0], g.centroid[1], g.depth + self.config.fruit_radius_m
            )
            refs.append(TrussRef(f"truss{k}", g.box, tuple(float(x) for x in p)))
        ev = {
            "perceiver": self.name,
            "red_px": int(seg.red.sum()),
            "groups": [
                {"box": g.box, "px": g.pixels, "blobs": g.blobs, "depth_m": g.depth} for g in groups
            ],
            "red_band": self.config.red.to_json(),
            "min_fruit_px": self.config.min_fruit_px,
        }
        return TrussesAnswer(
            trusses=tuple(refs),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"red_mask": seg.red},
        )

    # -- Q1 -------------------------------------------------------------------------

    def _region(self, obs: Observation, g: _Group) -> Box:
        c = self.config
        s = px_per_m(obs, g.depth)
        cu = 0.5 * (g.box[0] + g.box[2])
        hw = 0.5 * c.region_width_m * s
        top = g.box[1]
        box = (
            int(round(cu - hw)),
            int(round(top - c.region_height_m * s)),
            int(round(cu + hw)) + 1,
            int(round(top + c.region_overlap_m * s)) + 1,
        )
        return _clip(box, obs.intrinsics.width, obs.intrinsics.height)

    def _occ(self, obs: Observation, truss: TrussRef, question: str) -> _Occ:
        c = self.config
        seg = self._seg(obs)
        g = self._locate(obs, seg, truss, question)
        region = self._region(obs, g)
        u0, v0, u1, v1 = region
        if u1 <= u0 or v1 <= v0:
            raise PerceptionError(self.name, question, f"peduncle region {list(region)} is empty")
        front = seg.leaf & seg.valid & (obs.depth < g.depth - c.front_margin_m)
        rl = seg.leaf[v0:v1, u0:u1]
        rf = front[v0:v1, u0:u1]
        ratio = float(rf.mean())
        labels, blobs = components(front, c.min_leaf_px)
        leaf, leaf_box, best = None, None, 0
        rlab = labels[v0:v1, u0:u1]
        for b in blobs:
            n = int((rlab == b.label).sum())
            if n > best:
                best, leaf_box = n, b.box
                leaf = labels == b.label
        return _Occ(g, region, g.depth, ratio, front, int(rl.sum()), int(rf.sum()), leaf, leaf_box)

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        """Q1 from the leaf mask over the expected peduncle region, leaf nearer than truss."""
        t0 = time.perf_counter()
        o = self._occ(obs, truss, "occlusion")
        occluded = o.ratio >= self.config.occluded_ratio
        ev = {
            "perceiver": self.name,
            "truss_box": o.group.box,
            "truss_depth_m": o.truss_depth,
            "region": o.region,
            "region_px": (o.region[2] - o.region[0]) * (o.region[3] - o.region[1]),
            "leaf_px_in_region": o.leaf_px_region,
            "front_leaf_px_in_region": o.front_px_region,
            "dominant_leaf_box": o.leaf_box,
            "occluded_ratio_threshold": self.config.occluded_ratio,
            "front_margin_m": self.config.front_margin_m,
            "leaf_band": self.config.leaf.to_json(),
        }
        images = {"front_leaf_mask": o.front}
        if o.leaf is not None:
            images["dominant_leaf_mask"] = o.leaf
        return OcclusionAnswer(
            occluded=occluded,
            ratio=o.ratio,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images=images,
        )

    # -- Q2 -------------------------------------------------------------------------

    def _attachment(
        self, seg: _Seg, leaf: NDArray[np.bool_], box: Box
    ) -> tuple[float, float] | None:
        """Leaf pixel nearest to stem pixels around the leaf's box (the petiole), if any."""
        u0, v0, u1, v1 = box
        h, w = leaf.shape
        pad = 10
        sl = (slice(max(0, v0 - pad), min(h, v1 + pad)), slice(max(0, u0 - pad), min(w, u1 + pad)))
        stem = seg.stem[sl]
        if stem.sum() < self.config.min_peduncle_px:
            return None
        sv, su = np.nonzero(stem)
        lv, lu = np.nonzero(leaf[sl])
        if len(lv) == 0:
            return None
        step = max(1, len(lv) // 400)
        lv, lu = lv[::step], lu[::step]
        d = (lu[:, None] - su[None, ::4]) ** 2 + (lv[:, None] - sv[None, ::4]) ** 2
        i = int(np.argmin(d.min(axis=1)))
        return (float(lu[i] + sl[1].start), float(lv[i] + sl[0].start))

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        """Q2: Eq. 4's argmax over the dominant occluding leaf, back-projected on it."""
        t0 = time.perf_counter()
        o = self._occ(obs, truss, "leaf_grasp_point")
        if o.leaf is None or o.leaf_box is None:
            raise PerceptionError(
                self.name,
                "leaf_grasp_point",
                f"no leaf in front of the peduncle region {list(o.region)} of '{truss.id}'",
            )
        seg = self._seg(obs)
        u0, v0, u1, v1 = o.region
        centre = (0.5 * (u0 + u1), 0.5 * (v0 + v1))
        radius = 0.5 * float(np.hypot(u1 - u0, v1 - v0))
        att = self._attachment(seg, o.leaf, o.leaf_box)
        gs = leaf_grasp_score(o.leaf, centre, radius, att, self.config.grasp)
        u, v = gs.pixel
        p = backproject(obs, u, v, self.config.depth_window_px, mask=o.leaf)
        ev = {
            "perceiver": self.name,
            "region": o.region,
            "leaf_box": o.leaf_box,
            "leaf_px": int(o.leaf.sum()),
            "attachment": att,
            "score": gs.score,
            "room_px": gs.room_px,
            "weights": {k: getattr(self.config.grasp, k) for k in ("near", "attach", "room")},
        }
        return PointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in p),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"leaf_mask": o.leaf, "grasp_score": gs.score_map},
        )

    # -- Q3 -------------------------------------------------------------------------

    def _peduncle_points(
        self, obs: Observation, seg: _Seg, g: _Group
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """3D points (axis, not surface) of peduncle-coloured pixels above the truss."""
        c = self.config
        s = px_per_m(obs, g.depth)
        h, w = seg.peduncle.shape
        u0 = max(0, int(g.box[0] - 0.08 * s))
        u1 = min(w, int(g.box[2] + 0.08 * s))
        v0 = max(0, int(g.box[1] - c.region_height_m * 2.0 * s))
        v1 = min(h, int(g.box[1] + 0.02 * s))
        mask = np.zeros_like(seg.peduncle)
        near = seg.valid & (np.abs(obs.depth - g.depth) < c.group_depth_m)
        mask[v0:v1, u0:u1] = (seg.peduncle & near)[v0:v1, u0:u1]
        labels, blobs = components(mask, c.min_peduncle_px)
        # The peduncle/rachis strand: the component reaching nearest the fruit's top.
        best, best_d = None, np.inf
        for b in blobs:
            d = max(0, g.box[1] - b.box[3]) + max(0, b.box[0] - g.box[2], g.box[0] - b.box[2])
            if d < best_d:
                best, best_d = b, d
        if best is None:
            return np.zeros((0, 3)), np.zeros((0, 2)), mask
        strand = labels == best.label
        vv, uu = np.nonzero(strand)
        z = obs.depth[vv, uu].astype(float) + c.peduncle_radius_m
        k = obs.intrinsics
        cam = np.stack([(uu - k.cx) * z / k.fx, (vv - k.cy) * z / k.fy, z, np.ones_like(z)])
        pts = (obs.cam_to_world @ cam)[:3].T
        return pts, np.stack([uu, vv], 1).astype(float), strand

    def _stem_axis(
        self, obs: Observation, seg: _Seg, u: float, v: float
    ) -> NDArray[np.float64] | None:
        """World (x, y) of the main stem's axis near a pixel, from brown stem pixels."""
        c = self.config
        h, w = seg.stem.shape
        r = 40
        sl = (
            slice(max(0, int(v) - r), min(h, int(v) + r)),
            slice(max(0, int(u) - r), min(w, int(u) + r)),
        )
        m = seg.stem[sl] & seg.valid[sl]
        if m.sum() < c.min_peduncle_px:
            return None
        vv, uu = np.nonzero(m)
        z = obs.depth[sl][m].astype(float)
        zm = float(np.median(z))
        keep = np.abs(z - zm) < 0.05
        if keep.sum() < c.min_peduncle_px:
            return None
        uc = float(np.median(uu[keep])) + sl[1].start
        vc = float(np.median(vv[keep])) + sl[0].start
        p = obs.pixel_to_world(uc, vc, zm + c.stem_radius_m)
        return p[:2]

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: a 3D line fitted to peduncle pixels above the truss, anchored at the stem.

        The peduncle leaves the stem towards the camera; the cut point lies
        ``cut_fraction`` of the nominal peduncle length along it from the stem. Without
        a visible peduncle: the truss top plus ``fallback_offset_m``.
        """
        t0 = time.perf_counter()
        c = self.config
        seg = self._seg(obs)
        g = self._locate(obs, seg, truss, "cut_point")
        pts, pix, strand = self._peduncle_points(obs, seg, g)
        ev: dict[str, Any] = {
            "perceiver": self.name,
            "truss_box": g.box,
            "peduncle_px": len(pts),
            "peduncle_band": c.peduncle.to_json(),
        }
        axis = None
        source = "fallback_offset"
        p = None
        if len(pts) >= c.min_peduncle_px:
            top = pts[np.argsort(pix[:, 1])[: max(3, len(pts) // 20)]].mean(0)
            near = np.linalg.norm(pts - top, axis=1) < c.peduncle_fit_m
            if near.sum() >= c.min_peduncle_px:
                q = pts[near]
                ctr = q.mean(0)
                _, sv, vt = np.linalg.svd(q - ctr, full_matrices=False)
                d = vt[0]
                # Stem to truss: away from the stem means towards the fruit (lower).
                if d[2] > 0:
                    d = -d
                ext = (q - ctr) @ d
                anchor = ctr + d * (ext.min() - c.peduncle_radius_m)
                stem = self._stem_axis(obs, seg, *pix[np.argmin(pix[:, 1])])
                if stem is not None:
                    dxy = d[:2]
                    n2 = float(dxy @ dxy)
                    if n2 > 1e-6:
                        t = float((stem - ctr[:2]) @ dxy) / n2
                        anchor = ctr + d * (t + c.stem_radius_m / np.sqrt(n2))
                ev["stem_axis_xy"] = None if stem is None else [float(x) for x in stem]
                p = anchor + d * c.cut_fraction * c.peduncle_length_m
                axis = tuple(float(x) for x in d)
                ev["fit_points"] = int(near.sum())
                ev["fit_spread_m"] = [float(x) for x in sv / np.sqrt(len(q))]
                source = "peduncle"
        if p is None:
            top = obs.pixel_to_world(
                0.5 * (g.box[0] + g.box[2]), g.box[1], g.depth + c.fruit_radius_m
            )
            p = top + np.asarray(c.fallback_offset_m)
        u, v, _ = obs.world_to_pixel(p)
        ev["source"] = source
        return CutPointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in p),
            axis=axis,
            source=source,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"peduncle_mask": strand},
        )
