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
from harvest_bt.perception.geometry import backproject, px_per_m, window_depth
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
        stem: HSV band of stem and peduncle (must not overlap ``leaf``).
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
        cut_above_m: Cut this far above the lowest peduncle pixel found in [m].
        fallback_offset_m: Cut point = truss top centre + this world offset when no
            peduncle is seen in [m].
        depth_window_px: Half size of the depth median window in [px].
        grasp: Weights of the Eq. 4 stand-in.
    """

    red: HueBand = RED_BAND
    leaf: HueBand = LEAF_BAND
    stem: HueBand = field(default_factory=lambda: HueBand(43, 90, 40, 25))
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
    cut_above_m: float = 0.015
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
        leaf = refine(c.leaf.mask(hsv), 3, 5)
        stem = c.stem.mask(hsv) & ~leaf & ~red
        seg = _Seg(red, leaf, stem, valid)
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

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: from stem/peduncle pixels above the truss, else the truss top + offset."""
        t0 = time.perf_counter()
        c = self.config
        seg = self._seg(obs)
        g = self._locate(obs, seg, truss, "cut_point")
        region = self._region(obs, g)
        u0, v0, u1, v1 = region
        s = px_per_m(obs, g.depth)
        near = seg.valid & (np.abs(obs.depth - g.depth) < c.group_depth_m)
        ped = (seg.stem & near)[v0:v1, u0:u1]
        n = int(ped.sum())
        ev: dict[str, Any] = {
            "perceiver": self.name,
            "truss_box": g.box,
            "region": region,
            "peduncle_px": n,
            "stem_band": c.stem.to_json(),
        }
        axis = None
        if n >= c.min_peduncle_px:
            vv, uu = np.nonzero(ped)
            vv = vv + v0
            uu = uu + u0
            v_low = float(vv.max())
            v_cut = max(float(vv.min()), v_low - c.cut_above_m * s)
            rows = np.abs(vv - v_cut) <= 1.5
            u_cut = float(np.median(uu[rows])) if rows.any() else float(np.median(uu))
            mask = np.zeros_like(seg.stem)
            mask[v0:v1, u0:u1] = ped
            d = window_depth(obs.depth, u_cut, v_cut, 3, mask=mask) + c.peduncle_radius_m
            p = obs.pixel_to_world(u_cut, v_cut, d)
            if len(uu) >= 2 and float(np.ptp(vv)) > 2:
                pts = np.stack([uu, vv], 1).astype(float)
                pts -= pts.mean(0)
                _, _, vt = np.linalg.svd(pts, full_matrices=False)
                du, dv = vt[0]
                q = obs.pixel_to_world(u_cut + du * 10, v_cut + dv * 10, d)
                a = q - p
                if a[2] < 0:
                    a = -a
                axis = tuple(float(x) for x in a / np.linalg.norm(a))
            pixel = (u_cut, v_cut)
            source = "peduncle"
        else:
            top = obs.pixel_to_world(
                0.5 * (g.box[0] + g.box[2]), g.box[1], g.depth + c.fruit_radius_m
            )
            p = top + np.asarray(c.fallback_offset_m)
            uf, vf, _ = obs.world_to_pixel(p)
            pixel = (float(uf), float(vf))
            source = "fallback_offset"
        ev["source"] = source
        return CutPointAnswer(
            pixel=pixel,
            point=tuple(float(x) for x in p),
            axis=axis,
            source=source,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"peduncle_mask": seg.stem & near},
        )
