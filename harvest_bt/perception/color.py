"""ColorPerceiver: the default perceiver, OpenCV and numpy on the RGB-D frame only.

It sees the images and the calibration, never simulator state:

- ripe fruit: red in HSV, refined by morphology; connected components join one truss
  when their boxes touch (a gap in metres, scaled by depth) and their depths agree;
- leaves: the paper's rule (hue 17-42 on OpenCV's scale, S > 40, V > 40) minus the
  darker, less saturated peduncle/rachis green and the brown stem (both inside that
  hue range in the generated scenes, see scenes/README.md), refined by morphology and
  connected components; a leaf pixel occludes when it is nearer than the truss by a
  margin (depth ordering);
- Q1: the share of occluding leaf pixels over the expected cut-point region: a box
  beside the stem above the truss, sized in metres (the peduncle leaves the stem a few
  centimetres above the top fruit, towards the camera);
- Q2: argmax of the Eq. 4 stand-in over the dominant occluding leaf;
- Q3: a 3D line fitted to the peduncle pixels above the truss, anchored at the stem's
  axis; the cut point ``cut_fraction`` of the nominal peduncle length along it; else
  the truss top plus an offset;
- pixels to world by Eq. 6 (median depth window, invalid zeros ignored).

Each question works in a region of interest around the truss, so an answer costs a
few milliseconds at 640x480. The frame's HSV image and red groups are cached per
observation, so several questions on one frame share them.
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
        peduncle: HSV band of peduncle and rachis (dark green: inside the paper's leaf
            hue range, told apart by lower saturation and value); removed from leaves.
        stem: HSV band of the main stem (brown); removed from leaves.
        min_fruit_px: Smallest red component kept in [px].
        min_leaf_px: Smallest leaf component kept in [px].
        min_truss_px: Smallest truss (all its red pixels) find_trusses reports in [px].
        group_gap_m: Red blobs closer than this (in the image, scaled by depth) join
            one truss in [m].
        group_depth_m: ... and only if their depths differ by less than this in [m].
        bridge_gap_m: Blobs this close join when the box spanning them is mostly fruit
            and leaf (fruit seen in pieces through a leaf) in [m].
        bridge_cover: Share of fruit and leaf pixels that box needs.
        fruit_radius_m: Typical fruit radius, surface-to-centre depth offset in [m].
        region_above_m: (low, high) heights of the cut-point region above the truss
            box's top in [m].
        region_side_m: The region reaches this far from the stem towards the truss,
            and ``region_back_m`` the other way, in [m].
        region_back_m: See ``region_side_m`` [m].
        region_width_m: Region width when no stem is seen (centred on the box) [m].
        region_radius_m: Half size of the region around a cut point estimated from
            the peduncle's bend in [m].
        front_margin_m: A leaf pixel occludes when nearer than the truss by this in [m].
        occluded_ratio: Q1 says occluded when the ratio reaches this.
        fruit_cover_ratio: ... or when occluding leaf covers this share of the truss's
            box grown by ``fruit_cover_margin_m`` (the truss itself behind a leaf).
        fruit_cover_margin_m: See ``fruit_cover_ratio`` [m].
        peduncle_radius_m: Surface-to-axis depth offset of the peduncle in [m].
        min_peduncle_px: Fewest peduncle pixels to trust them in [px].
        peduncle_fit_m: Peduncle points within this of its top are fitted in [m].
        peduncle_length_m: Nominal peduncle length in [m] (scenes: 0.06-0.08).
        cut_fraction: Cut point position along the peduncle from the stem, 0..1.
        stem_radius_m: Radius of the main stem in [m].
        max_peduncle_tilt: A fitted strand steeper than this below horizontal is taken
            for the rachis (the peduncle hidden) in [rad].
        nominal_peduncle_tilt: Peduncle tilt below horizontal assumed then in [rad].
        kink_range_m: Distances from the stem's axis searched for the peduncle's end
            (its bend into the rachis) in [m].
        kink_reach_m: Strand points farther than this from the stem are not fitted [m].
        kink_min_bend: Least rachis-minus-peduncle tilt accepted as a bend in [rad].
        stem_reach_m: The truss's stem passes within this of its top fruit in [m].
        stem_min_share: Brown components smaller than this share of the largest are
            not stems (shaded fruit edges, specks).
        stem_strand_tol_m: A stem farther than this from where the truss's rachis leads
            is not its own in [m].
        strand_extension_m: The rachis line is continued this far above its top to
            place the cut-point region when the stem is not seen in [m].
        rachis_min_m: A strand this long (image box diagonal) counts as a rachis [m].
        rachis_line_tol_m: Strand pieces this close to each other's line are one
            rachis in [m].
        rachis_join_m: Strands closer than this are one truss's (peduncle and rachis,
            or a rachis broken by a fruit in front) in [m].
        grouping: ``fruits`` (3D clusters of fruit, the default) or ``blobs`` (red
            blobs joined in the image, split between rachis strands).
        fruit_link_m: Fruit centres closer than this belong to one truss in [m].
        fruit_min_radius_m: Smallest visible fruit radius counted as a fruit in [m].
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
    min_truss_px: int = 150
    group_gap_m: float = 0.02
    group_depth_m: float = 0.10
    bridge_gap_m: float = 0.06
    bridge_cover: float = 0.7
    fruit_radius_m: float = 0.027
    region_above_m: tuple[float, float] = (0.025, 0.065)
    region_side_m: float = 0.04
    region_back_m: float = 0.01
    region_width_m: float = 0.05
    region_radius_m: float = 0.02
    front_margin_m: float = 0.01
    occluded_ratio: float = 0.01
    fruit_cover_ratio: float = 0.05
    fruit_cover_margin_m: float = 0.03
    peduncle_radius_m: float = 0.004
    min_peduncle_px: int = 8
    peduncle_fit_m: float = 0.04
    peduncle_length_m: float = 0.07
    cut_fraction: float = 0.55
    stem_radius_m: float = 0.011
    max_peduncle_tilt: float = 0.45
    nominal_peduncle_tilt: float = 0.22
    kink_range_m: tuple[float, float] = (0.05, 0.10)
    kink_reach_m: float = 0.16
    kink_min_bend: float = 0.12
    stem_reach_m: float = 0.12
    stem_min_share: float = 0.25
    stem_strand_tol_m: float = 0.06
    strand_extension_m: float = 0.02
    rachis_min_m: float = 0.07
    rachis_line_tol_m: float = 0.015
    rachis_join_m: float = 0.03
    grouping: str = "fruits"
    fruit_link_m: float = 0.08
    fruit_min_radius_m: float = 0.008
    fallback_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.045)
    depth_window_px: int = 2
    grasp: GraspScoreWeights = field(default_factory=GraspScoreWeights)

    def __post_init__(self) -> None:
        if not 0.0 <= self.occluded_ratio <= 1.0:
            raise ValueError(f"occluded_ratio must be in [0, 1], got {self.occluded_ratio}")
        for name in ("group_gap_m", "group_depth_m", "region_side_m", "region_width_m"):
            if getattr(self, name) <= 0:
                raise ValueError(f"ColorConfig.{name} must be > 0 m, got {getattr(self, name)}")
        lo, hi = self.region_above_m
        if not 0 <= lo < hi:
            raise ValueError(f"ColorConfig.region_above_m needs 0 <= low < high, got {lo}, {hi}")


@dataclass(frozen=True)
class _Group:
    box: Box
    pixels: int
    depth: float
    centroid: tuple[float, float]
    blobs: int


@dataclass
class _Frame:
    """Per-observation cache: checked inputs and the ROIs computed so far."""

    obs: Observation
    trusses: TrussesAnswer | None = None
    crops: dict[Box, _Crop] = field(default_factory=dict)


@dataclass
class _Crop:
    """A crop of the frame around a truss: HSV, valid depth, red mask, red groups."""

    box: Box
    hsv: NDArray[np.uint8]
    valid: NDArray[np.bool_]
    red: NDArray[np.bool_]
    groups: list[_Group]
    depth: NDArray[np.float32]
    leafish: NDArray[np.bool_]
    roi: _Roi | None = None
    cut: _Cut | None = None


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
    group: _Group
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


def _union(a: Box, b: Box) -> Box:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def _touch(a: Box, b: Box, gap: float) -> bool:
    return not (a[2] + gap < b[0] or b[2] + gap < a[0] or a[3] + gap < b[1] or b[3] + gap < a[1])


def _clip(box: Box, w: int, h: int) -> Box:
    return (max(0, box[0]), max(0, box[1]), min(w, box[2]), min(h, box[3]))


def _overlap(a: Box, b: Box) -> int:
    return max(0, min(a[2], b[2]) - max(a[0], b[0])) * max(0, min(a[3], b[3]) - max(a[1], b[1]))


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
        rgb: NDArray[np.uint8],
        depth: NDArray[np.float32],
        scale: int,
        origin: tuple[int, int],
        split: bool = True,
    ) -> tuple[
        NDArray[np.uint8], NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_], list[_Group]
    ]:
        """HSV, valid depth, red mask, leaf-band mask and red groups of an image patch.

        ``scale`` is the patch's subsampling step and ``origin`` its top-left corner in
        full-resolution pixels; groups come back in full-resolution pixels. ``split``
        splits groups between rachis strands (find_trusses; crops reuse its boxes).
        """
        hsv = to_hsv(rgb)
        valid = depth > 0
        k = 3 if scale == 1 else 1
        red = refine(self.config.red.mask(hsv), k, k + 2) & valid
        leafish = self.config.leaf.mask(hsv)
        if self.config.grouping == "fruits":
            groups = self._fruit_groups(obs, red, depth, scale, origin)
        else:
            strands = self._rachises(obs, hsv, leafish, depth, scale) if split else None
            groups = self._groups(obs, red, depth, scale, origin, red | leafish, strands)
        return hsv, valid, red, leafish, groups

    def _rachises(
        self,
        obs: Observation,
        hsv: NDArray[np.uint8],
        leafish: NDArray[np.bool_],
        depth: NDArray[np.float32],
        scale: int,
    ) -> tuple[NDArray[np.int32], list[tuple[int, NDArray[np.float64], NDArray[np.float64]]]]:
        """Long peduncle/rachis strands outside leaves, pieces on one line merged.

        Returns the label image and, per strand, its label, centroid and unit
        direction (patch pixels). A strand split by a fruit in front is one rachis
        when each piece lies on the other's line.
        """
        c = self.config
        ped = c.peduncle.mask(hsv)
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
        leaf = refine(leafish & ~ped, 3 if scale == 1 else 1, 0)
        in_leaf = cv2.dilate(leaf.astype(np.uint8), k) > 0
        m = ped & ~in_leaf & (depth > 0)
        labels, blobs = components(m, max(4, c.min_peduncle_px // scale))
        few = depth[::8, ::8]
        zs = float(np.median(few[few > 0])) if (few > 0).any() else 0.6
        s_px = px_per_m(obs, zs) / scale
        lines = []
        for b in blobs:
            if np.hypot(b.box[2] - b.box[0], b.box[3] - b.box[1]) < c.rachis_min_m * s_px:
                continue
            vv, uu = np.nonzero(labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label)
            pts = np.stack([uu + b.box[0], vv + b.box[1]], 1).astype(float)
            ctr = pts.mean(0)
            _, sv, vt = np.linalg.svd(pts - ctr, full_matrices=False)
            # Thin and long: std across below a quarter of std along (calyx clumps fail).
            if sv[1] > 0.25 * sv[0] or 4.0 * sv[0] / np.sqrt(len(pts)) < c.rachis_min_m * s_px:
                continue
            lines.append([b.label, ctr, vt[0], pts])
        # Merge pieces of one rachis (collinear within a few millimetres).
        tol = c.rachis_line_tol_m * s_px
        merged: list[list[Any]] = []
        join = c.rachis_join_m * s_px
        for ln in lines:
            for mg in merged:
                a, b = mg[3][:: max(1, len(mg[3]) // 150)], ln[3][:: max(1, len(ln[3]) // 150)]
                gap = float(np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1).min()))
                if gap < join or all(
                    float(np.abs((q[3] - p[1]) @ np.array([-p[2][1], p[2][0]])).mean()) < tol
                    for p, q in ((mg, ln), (ln, mg))
                ):
                    labels[labels == ln[0]] = mg[0]
                    mg[3] = np.concatenate([mg[3], ln[3]])
                    break
            else:
                merged.append(ln)
        return labels, [(mg[0], mg[1], mg[2]) for mg in merged]

    def _groups(
        self,
        obs: Observation,
        red: NDArray[np.bool_],
        depth: NDArray[np.float32],
        scale: int,
        origin: tuple[int, int],
        cover: NDArray[np.bool_] | None = None,
        strands: tuple[NDArray[np.int32], list[Any]] | None = None,
    ) -> list[_Group]:
        """Red blobs grouped into trusses.

        Blobs join when their boxes touch within ``group_gap_m``, or within
        ``bridge_gap_m`` when the box spanning both is mostly fruit and leaf (fruit
        seen in pieces between the leaflets of a leaf in front), and their depths agree.
        A group that two distinct rachis strands run through is split between them,
        each red pixel going to the nearer strand (trusses of neighbouring plants
        that overlap in the image).
        """
        c = self.config
        labels, blobs = components(red, max(1, c.min_fruit_px // (scale * scale)))
        z = []
        for b in blobs:
            sl = (slice(b.box[1], b.box[3]), slice(b.box[0], b.box[2]))
            z.append(float(np.median(depth[sl][labels[sl] == b.label])))
        parent = list(range(len(blobs)))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for i in range(len(blobs)):
            for j in range(i + 1, len(blobs)):
                if abs(z[i] - z[j]) >= c.group_depth_m:
                    continue
                s_px = px_per_m(obs, min(z[i], z[j])) / scale
                a, b = blobs[i].box, blobs[j].box
                if _touch(a, b, c.group_gap_m * s_px):
                    parent[find(i)] = find(j)
                elif cover is not None and _touch(a, b, c.bridge_gap_m * s_px):
                    u = _union(a, b)
                    if cover[u[1] : u[3], u[0] : u[2]].mean() >= c.bridge_cover:
                        parent[find(i)] = find(j)
        members: dict[int, list[int]] = {}
        for i in range(len(blobs)):
            members.setdefault(find(i), []).append(i)
        ou, ov = origin
        groups = []
        for idx in members.values():
            box = blobs[idx[0]].box
            for i in idx[1:]:
                box = _union(box, blobs[i].box)
            sl = (slice(box[1], box[3]), slice(box[0], box[2]))
            mask = np.isin(labels[sl], [blobs[i].label for i in idx])
            for part, pbox in self._split(mask, box, strands, scale, obs):
                vv, uu = np.nonzero(part)
                if vv.size == 0:
                    continue
                zz = depth[pbox[1] : pbox[3], pbox[0] : pbox[2]][part]
                zz = zz[zz > 0]
                if zz.size == 0:
                    continue
                gb = (
                    (int(uu.min()) + pbox[0]) * scale + ou,
                    (int(vv.min()) + pbox[1]) * scale + ov,
                    (int(uu.max()) + 1 + pbox[0]) * scale + ou,
                    (int(vv.max()) + 1 + pbox[1]) * scale + ov,
                )
                cu = (float(uu.mean()) + pbox[0]) * scale + ou
                cv = (float(vv.mean()) + pbox[1]) * scale + ov
                groups.append(
                    _Group(
                        gb, int(vv.size) * scale * scale, float(np.median(zz)), (cu, cv), len(idx)
                    )
                )
        groups.sort(key=lambda g: g.centroid[0])
        return groups

    def _fruit_groups(
        self,
        obs: Observation,
        red: NDArray[np.bool_],
        depth: NDArray[np.float32],
        scale: int,
        origin: tuple[int, int],
    ) -> list[_Group]:
        """Trusses as 3D clusters of fruit.

        Fruit are the peaks of the red mask's distance transform (one per visible
        sphere); each is back-projected to its centre (surface depth plus its radius);
        fruit closer than ``fruit_link_m`` in 3D join one truss (single linkage). Red
        pixels go to the truss of their component's fruit, or of the nearest fruit
        where a component holds fruit of several trusses; pieces without a fruit peak
        (fruit seen through leaves) join the truss nearest in 3D.
        """
        c = self.config
        ou, ov = origin
        m8 = red.astype(np.uint8)
        dt = cv2.distanceTransform(m8, cv2.DIST_L2, 3)
        labels, blobs = components(red, max(1, c.min_fruit_px // (scale * scale)))
        if not blobs:
            return []
        zs = [
            float(
                np.median(
                    depth[b.box[1] : b.box[3], b.box[0] : b.box[2]][
                        labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
                    ]
                )
            )
            for b in blobs
        ]
        s_px = [px_per_m(obs, z) / scale for z in zs]
        # Peaks: local maxima of the distance transform, large enough to be a fruit.
        dil = cv2.dilate(dt, np.ones((5, 5), np.uint8))
        r_floor = max(2.0, c.fruit_min_radius_m * min(s_px))
        pv, pu = np.nonzero((dt >= dil) & (dt >= r_floor))
        order = np.argsort(-dt[pv, pu])
        fruits: list[tuple[float, float, float, int]] = []  # u, v, r_px, blob index
        acc = np.zeros((0, 3))
        blob_of = {b.label: i for i, b in enumerate(blobs)}
        for i in order:
            u, v, r = float(pu[i]), float(pv[i]), float(dt[pv[i], pu[i]])
            if len(acc) and bool(
                (np.hypot(acc[:, 0] - u, acc[:, 1] - v) < 0.9 * np.maximum(acc[:, 2], r)).any()
            ):
                continue
            bi = blob_of.get(int(labels[pv[i], pu[i]]))
            if bi is None or r < c.fruit_min_radius_m * s_px[bi]:
                continue
            fruits.append((u, v, r, bi))
            acc = np.vstack([acc, [u, v, r]])
        centres = []
        for u, v, r, bi in fruits:
            win = depth[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2]
            win = win[win > 0]
            d = float(np.median(win)) if win.size else zs[bi]
            rad = r / s_px[bi]
            uf, vf = u * scale + ou, v * scale + ov
            centres.append(obs.pixel_to_world(uf, vf, d + rad))
        n = len(fruits)
        parent = list(range(n))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        if n:
            cc = np.asarray(centres)
            near = np.linalg.norm(cc[:, None, :] - cc[None, :, :], axis=-1) < c.fruit_link_m
            for i, j in zip(*np.nonzero(np.triu(near, 1)), strict=True):
                parent[find(int(i))] = find(int(j))
        truss_of_fruit = [find(i) for i in range(n)]
        # Blobs: their fruit's truss; without fruit, the nearest truss in 3D.
        pixel_truss: dict[int, list[tuple[NDArray[np.bool_], Box]]] = {}
        for bi, b in enumerate(blobs):
            sl = (slice(b.box[1], b.box[3]), slice(b.box[0], b.box[2]))
            mask = labels[sl] == b.label
            own = [fi for fi, f in enumerate(fruits) if f[3] == bi]
            tids = {truss_of_fruit[fi] for fi in own}
            if len(tids) == 1:
                pixel_truss.setdefault(tids.pop(), []).append((mask, b.box))
            elif len(tids) > 1:
                vv, uu = np.mgrid[b.box[1] : b.box[3], b.box[0] : b.box[2]]
                dist = np.stack(
                    [np.hypot(uu - fruits[fi][0], vv - fruits[fi][1]) / fruits[fi][2] for fi in own]
                )
                near = np.argmin(dist, axis=0)
                for t in tids:
                    sel = np.isin(near, [i for i, fi in enumerate(own) if truss_of_fruit[fi] == t])
                    pixel_truss.setdefault(t, []).append((mask & sel, b.box))
            else:
                cu, cv = b.centroid
                p = obs.pixel_to_world(cu * scale + ou, cv * scale + ov, zs[bi] + 0.02)
                best = min(
                    range(n), key=lambda fi: float(np.linalg.norm(centres[fi] - p)), default=None
                )
                if best is not None and np.linalg.norm(centres[best] - p) < c.fruit_link_m:
                    pixel_truss.setdefault(truss_of_fruit[best], []).append((mask, b.box))
                else:
                    pixel_truss.setdefault(-1 - bi, []).append((mask, b.box))
        groups = []
        for parts in pixel_truss.values():
            us, vs, ds = [], [], []
            for mask, box in parts:
                vv, uu = np.nonzero(mask)
                us.append(uu + box[0])
                vs.append(vv + box[1])
                ds.append(depth[box[1] : box[3], box[0] : box[2]][mask])
            uu, vv, dd = np.concatenate(us), np.concatenate(vs), np.concatenate(ds)
            dd = dd[dd > 0]
            if uu.size == 0 or dd.size == 0:
                continue
            gb = (
                int(uu.min()) * scale + ou,
                int(vv.min()) * scale + ov,
                (int(uu.max()) + 1) * scale + ou,
                (int(vv.max()) + 1) * scale + ov,
            )
            groups.append(
                _Group(
                    gb,
                    int(uu.size) * scale * scale,
                    float(np.median(dd)),
                    (float(uu.mean()) * scale + ou, float(vv.mean()) * scale + ov),
                    len(parts),
                )
            )
        groups.sort(key=lambda g: g.centroid[0])
        return groups

    def _split(
        self,
        mask: NDArray[np.bool_],
        box: Box,
        strands: tuple[NDArray[np.int32], list[Any]] | None,
        scale: int,
        obs: Observation,
    ) -> list[tuple[NDArray[np.bool_], Box]]:
        """Split a group's mask between the distinct rachis strands running through it."""
        if strands is None:
            return [(mask, box)]
        labels, lines = strands
        sl = (slice(box[1], box[3]), slice(box[0], box[2]))
        inside = set(np.unique(labels[sl][labels[sl] > 0]).tolist())
        own = [ln for ln in lines if ln[0] in inside]
        if len(own) < 2:
            return [(mask, box)]
        dists = []
        for lab, _, _ in own:
            free = (labels[sl] != lab).astype(np.uint8)
            dists.append(cv2.distanceTransform(free, cv2.DIST_L2, 3))
        nearest = np.argmin(np.stack(dists), axis=0)
        min_px = max(1, self.config.min_fruit_px // (scale * scale))
        parts = [(mask & (nearest == i), box) for i in range(len(own))]
        return [p for p in parts if int(p[0].sum()) >= min_px] or [(mask, box)]

    def _crop(self, f: _Frame, truss: TrussRef) -> _Crop:
        """The crop around a truss's box: generous enough for the region and the leaf."""
        obs = f.obs
        k = obs.intrinsics
        z = obs.world_to_pixel(np.asarray(truss.position, float))[2]
        s = px_per_m(obs, z if z > 0.05 else 0.6)
        b = truss.box
        box = _clip(
            (
                int(b[0] - 0.10 * s),
                int(b[1] - 0.14 * s),
                int(b[2] + 0.10 * s),
                int(min(b[3], b[1] + 0.12 * s) + 0.03 * s),
            ),
            k.width,
            k.height,
        )
        if box in f.crops:
            return f.crops[box]
        sl = (slice(box[1], box[3]), slice(box[0], box[2]))
        hsv, valid, red, leafish, groups = self._detect(
            obs, obs.rgb[sl], obs.depth[sl], 1, box[:2], split=False
        )
        crop = _Crop(box, hsv, valid, red, groups, obs.depth[sl], leafish)
        f.crops[box] = crop
        return crop

    def _locate(self, f: _Frame, truss: TrussRef, question: str) -> tuple[_Group, _Crop]:
        crop = self._crop(f, truss)
        best = max(crop.groups, key=lambda g: _overlap(g.box, truss.box), default=None)
        if best is not None and _overlap(best.box, truss.box) > 0:
            b, t = best.box, truss.box
            if (b[2] - b[0]) * (b[3] - b[1]) > 1.5 * (t[2] - t[0]) * (t[3] - t[1]):
                # Merged with a neighbour here but split by find_trusses: keep to the
                # truss's own box (a few pixels of slack for the subsampled detection).
                m = 3
                box = (
                    max(b[0], t[0] - m),
                    max(b[1], t[1] - m),
                    min(b[2], t[2] + m),
                    min(b[3], t[3] + m),
                )
                best = _Group(box, best.pixels, best.depth, best.centroid, best.blobs)
            return best, crop
        u, v, z = f.obs.world_to_pixel(np.asarray(truss.position, float))
        reach = 0.05 * px_per_m(f.obs, z if z > 0.05 else 0.6)
        bu, bv = 0.5 * (truss.box[0] + truss.box[2]), 0.5 * (truss.box[1] + truss.box[3])
        for g in sorted(
            crop.groups, key=lambda g: np.hypot(g.centroid[0] - bu, g.centroid[1] - bv)
        ):
            if g.box[0] <= u < g.box[2] and g.box[1] <= v < g.box[3]:
                return g, crop
            if np.hypot(g.centroid[0] - bu, g.centroid[1] - bv) < reach:
                return g, crop
        raise PerceptionError(
            self.name,
            question,
            f"no red fruit of truss '{truss.id}' near its box {list(truss.box)} "
            f"({len(crop.groups)} red groups around it)",
        )

    def _roi(self, crop: _Crop) -> _Roi:
        if crop.roi is not None:
            return crop.roi
        c = self.config
        hsv = crop.hsv
        ped = c.peduncle.mask(hsv) & ~crop.red
        stem = c.stem.mask(hsv) & ~crop.red
        leaf = refine(crop.leafish & ~ped & ~stem, 3, 5)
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
        _, _, red, _, groups = self._detect(obs, obs.rgb[::2, ::2], obs.depth[::2, ::2], 2, (0, 0))
        groups = [g for g in groups if g.pixels >= self.config.min_truss_px]
        refs = []
        for k, g in enumerate(groups):
            p = obs.pixel_to_world(
                g.centroid[0], g.centroid[1], g.depth + self.config.fruit_radius_m
            )
            refs.append(TrussRef(f"truss{k}", g.box, tuple(float(x) for x in p)))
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
            images={"red_mask_half": red},
        )
        return f.trusses

    # -- Q1 -------------------------------------------------------------------------

    def _stem(self, roi: _Roi, g: _Group, s: float) -> tuple[float, float, float, float] | None:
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

    def _find_stem(
        self, roi: _Roi, g: _Group, s: float
    ) -> tuple[float, float, float, float] | None:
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
        red_top = np.nonzero(roi.red[top : top + 3])[1] if top >= 0 else np.zeros(0)
        u_top = float(np.mean(red_top)) + roi.box[0] if red_top.size else None
        if u_top is None:
            u_top = 0.5 * (g.box[0] + g.box[2])
        v_at = g.box[1] - 0.5 * (c.region_above_m[0] + c.region_above_m[1]) * s
        best = None
        big = [b for b in blobs if b.area >= c.stem_min_share * blobs[0].area]
        for b in big[:6]:
            sub = labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
            vv, uu = np.nonzero(sub)
            step = max(1, vv.size // 200)
            vv = vv[::step] + b.box[1] + r0 + roi.box[1]
            uu = uu[::step] + b.box[0] + roi.box[0]
            if np.ptp(vv) >= 4:
                slope, icpt = np.polyfit(vv, uu, 1)
            else:
                slope, icpt = 0.0, float(np.mean(uu))
            u_at = float(slope * v_at + icpt)
            dist = abs(u_at - u_top)
            if best is None or dist < best[0]:
                dz = roi.depth[rows][b.box[1] : b.box[3], b.box[0] : b.box[2]][sub]
                z = float(np.median(dz))
                best = (dist, u_at, b.centroid[0] + roi.box[0], b.centroid[1] + r0 + roi.box[1], z)
        if best is None or best[0] > c.stem_reach_m * s:
            return None
        return best[1], best[2], best[3], best[4]

    def _stem_u(self, roi: _Roi, g: _Group, s: float) -> float | None:
        st = self._stem(roi, g, s)
        return None if st is None else st[0]

    def _region(self, obs: Observation, g: _Group, stem_u: float | None) -> Box:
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
        return _clip(box, obs.intrinsics.width, obs.intrinsics.height)

    def _occ(self, obs: Observation, truss: TrussRef, question: str) -> _Occ:
        c = self.config
        f = self._frame(obs)
        g, crop = self._locate(f, truss, question)
        roi = self._roi(crop)
        s = px_per_m(obs, g.depth)
        stem_u = self._stem_u(roi, g, s)
        cut = self._estimate_cut(obs, g, crop)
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
            ext = self._strand_extension(cut.strand, roi, s)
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
        region = _clip(region, ox + w, oy + h)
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

        The leaf's attachment is taken as its pixel nearest the stem's column (the
        petiole joins the stem).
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
        if o.stem_u is not None:
            vv, uu = np.nonzero(crop)
            i = int(np.argmin(np.abs(uu + cx - o.stem_u) + 0.25 * vv))
            att = (float(uu[i]), float(vv[i]))
        gs = leaf_grasp_score(crop, centre, radius, att, self.config.grasp)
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
        }
        return PointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in p),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=ev,
            images={"leaf_mask_crop": crop, "grasp_score_crop": gs.score_map},
        )

    # -- Q3 -------------------------------------------------------------------------

    def _strand(self, obs: Observation, roi: _Roi, g: _Group) -> NDArray[np.bool_] | None:
        """The peduncle/rachis strand: the peduncle component reaching nearest the fruit."""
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
        best, best_d = None, np.inf
        for b in blobs:
            d = max(0, gb[1] - b.box[3]) + max(0, b.box[0] - gb[2], gb[0] - b.box[2])
            if d < best_d:
                best, best_d = b, d
        return None if best is None else labels == best.label

    def _stem_axis(self, obs: Observation, roi: _Roi, g: _Group) -> NDArray[np.float64] | None:
        """World (x, y) of the main stem's axis above the truss."""
        st = self._stem(roi, g, px_per_m(obs, g.depth))
        if st is None:
            return None
        return obs.pixel_to_world(st[1], st[2], st[3] + self.config.stem_radius_m)[:2]

    def _strand_extension(
        self, strand: NDArray[np.bool_] | None, roi: _Roi, s: float
    ) -> tuple[float, float] | None:
        """Where the strand leads above its top: its image line continued upwards."""
        c = self.config
        if strand is None or int(strand.sum()) < 2 * c.min_peduncle_px:
            return None
        vv, uu = np.nonzero(strand)
        pts = np.stack([uu, vv], 1).astype(float)
        ctr = pts.mean(0)
        _, sv, vt = np.linalg.svd(pts - ctr, full_matrices=False)
        if sv[1] > 0.3 * sv[0]:
            return None
        d = vt[0] if vt[0][1] < 0 else -vt[0]  # upwards in the image
        top = pts[np.argmax((pts - ctr) @ d)]
        e = top + d * c.strand_extension_m * s
        return float(e[0] + roi.box[0]), float(e[1] + roi.box[1])

    def _kink(
        self, pts: NDArray[np.float64], stem: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, Any]] | None:
        """Peduncle from the strand's bend where it turns into the steeper rachis.

        In the vertical plane through the stem's axis and the strand, height against
        the distance from the stem is fitted by two joined lines (a hinge); the flat
        first part is the peduncle, the bend its end. None when no clear bend is seen
        (too few points on either side, or slopes that are not peduncle-then-rachis).
        """
        c = self.config
        rel = pts[:, :2] - stem
        hd = np.linalg.norm(rel, axis=1)
        keep = (hd > c.stem_radius_m) & (hd < c.kink_reach_m)
        if keep.sum() < 4 * c.min_peduncle_px:
            return None
        horiz = np.median(rel[keep] / hd[keep, None], axis=0)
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

    def _peduncle_prior(
        self,
        on_stem: NDArray[np.float64],
        stem: NDArray[np.float64],
        dxy: NDArray[np.float64],
        slope: float,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Peduncle direction and start from a rachis line met at the stem's axis."""
        c = self.config
        horiz = np.array([dxy[0], dxy[1], 0.0]) / np.linalg.norm(dxy)
        tilt = c.nominal_peduncle_tilt
        run = c.peduncle_length_m * np.cos(tilt)
        z = on_stem[2] - run * (slope - np.tan(tilt))
        anchor = np.array([stem[0], stem[1], z]) + horiz * c.stem_radius_m
        d = horiz * np.cos(tilt) - np.array([0.0, 0.0, np.sin(tilt)])
        return d, anchor

    def _estimate_cut(self, obs: Observation, g: _Group, crop: _Crop) -> _Cut:
        """The cut point of a located truss (cached on the crop; see :meth:`cut_point`)."""
        if crop.cut is not None:
            return crop.cut
        c = self.config
        roi = self._roi(crop)
        strand = self._strand(obs, roi, g)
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
            vv, uu = np.nonzero(strand)
            z = roi.depth[vv, uu].astype(float) + c.peduncle_radius_m
            uf = uu + roi.box[0]
            vf = vv + roi.box[1]
            k = obs.intrinsics
            cam = np.stack([(uf - k.cx) * z / k.fx, (vf - k.cy) * z / k.fy, z, np.ones_like(z)])
            pts = (obs.cam_to_world @ cam)[:3].T
            order = np.argsort(vv)
            top = pts[order[: max(3, len(pts) // 20)]].mean(0)
            near = np.linalg.norm(pts - top, axis=1) < c.peduncle_fit_m
            stem = self._stem_axis(obs, roi, g)
            kink = None if stem is None else self._kink(pts, stem)
            if kink is not None:
                p, d, info = kink
                axis = tuple(float(x) for x in d)
                source = "peduncle_kink"
                ev.update(info)
                ev["stem_axis_xy"] = [float(x) for x in stem]
            elif near.sum() >= c.min_peduncle_px:
                q = pts[near]
                ctr = q.mean(0)
                _, sv, vt = np.linalg.svd(q - ctr, full_matrices=False)
                d = vt[0] if vt[0][2] <= 0 else -vt[0]  # stem to truss: downwards
                anchor = ctr + d * (float(((q - ctr) @ d).min()) - c.peduncle_radius_m)
                dxy = d[:2]
                n2 = float(dxy @ dxy)
                slope = float(-d[2] / np.sqrt(max(n2, 1e-9)))
                source = "peduncle"
                if stem is not None and n2 > 1e-4:
                    t = float((stem - ctr[:2]) @ dxy) / n2
                    anchor = ctr + d * (t + c.stem_radius_m / np.sqrt(n2))
                    if slope > np.tan(c.max_peduncle_tilt):
                        # Too steep for a peduncle: the rachis is seen, the peduncle hidden.
                        # Take the rachis line back to the stem, drop to where a peduncle
                        # of nominal tilt would leave it, and use that tilt.
                        d, anchor = self._peduncle_prior(ctr + d * t, stem, dxy, slope)
                        source = "peduncle_prior"
                ev["stem_axis_xy"] = None if stem is None else [float(x) for x in stem]
                ev["fit_slope"] = slope
                p = anchor + d * c.cut_fraction * c.peduncle_length_m
                axis = tuple(float(x) for x in d)
                ev["fit_points"] = int(near.sum())
                ev["fit_spread_m"] = [float(x) for x in sv / np.sqrt(len(q))]
        if p is None:
            top = obs.pixel_to_world(
                0.5 * (g.box[0] + g.box[2]), g.box[1], g.depth + c.fruit_radius_m
            )
            p = top + np.asarray(c.fallback_offset_m)
        u, v, _ = obs.world_to_pixel(p)
        ev["source"] = source
        crop.cut = _Cut(np.asarray(p, float), (float(u), float(v)), axis, source, ev, strand)
        return crop.cut

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: the peduncle's cut point from a 3D fit of its pixels, anchored at the stem.

        The strand of peduncle-coloured pixels above the truss is back-projected; its
        height against the distance from the stem's axis is fitted by a hinge (the
        peduncle's bend into the rachis), and the cut point lies ``cut_fraction`` of
        the peduncle from the stem's surface. Without a bend: a straight fit of the
        strand's top anchored at the stem (with a nominal peduncle when the strand is
        too steep to be one); without a strand: the truss top plus
        ``fallback_offset_m``.
        """
        t0 = time.perf_counter()
        f = self._frame(obs)
        g, crop = self._locate(f, truss, "cut_point")
        cut = self._estimate_cut(obs, g, crop)
        return CutPointAnswer(
            pixel=cut.pixel,
            point=tuple(float(x) for x in cut.point),
            axis=cut.axis,
            source=cut.source,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=dict(cut.evidence),
            images={} if cut.strand is None else {"peduncle_mask_roi": cut.strand},
        )
