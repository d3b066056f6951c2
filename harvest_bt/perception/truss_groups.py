"""Ripe trusses in a red mask: fruit found, back-projected and clustered in 3D.

The colour perceiver's detection step. :func:`fruit_groups` (the default) finds each
visible fruit as a peak of the red mask's distance transform, back-projects it to its
centre and joins fruit closer than a truss's fruit spacing (single linkage), so trusses
of neighbouring plants that overlap in the image stay apart. :func:`blob_groups` is the
simpler alternative: red blobs joined when they touch in the image, split between the
rachis strands (:func:`rachises`) that run through them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.color_config import ColorConfig
from harvest_bt.perception.geometry import median, px_per_m
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.segmentation import components, nonzero, refine

Box = tuple[int, int, int, int]


@dataclass(frozen=True)
class Group:
    """A truss as found in the image: box, red pixel count, depth, centroid, parts.

    ``axis`` is the world direction its fruit centres line up along (its rachis,
    pointing down), when three fruit or more span at least 4 cm; else None.
    ``parts`` are its red pixels as (mask, box) pieces in the patch's own pixels (the
    subsampled grid, before ``origin``), where the grouping keeps them.
    """

    box: Box
    pixels: int
    depth: float
    centroid: tuple[float, float]
    blobs: int
    axis: tuple[float, float, float] | None = None
    parts: tuple[tuple[NDArray[np.bool_], Box], ...] | None = field(
        default=None, compare=False, repr=False
    )


def fruit_axis(pts: NDArray[np.float64]) -> tuple[float, float, float] | None:
    """Downward principal direction of fruit centres (n, 3) [m], or None if too few."""
    if len(pts) < 3:
        return None
    ctr = pts.mean(0)
    _, sv, vt = np.linalg.svd(pts - ctr, full_matrices=False)
    if 4.0 * sv[0] / np.sqrt(len(pts)) < 0.04:
        return None
    d = vt[0] if vt[0][2] <= 0 else -vt[0]
    return (float(d[0]), float(d[1]), float(d[2]))


def union(a: Box, b: Box) -> Box:
    """Smallest box holding both."""
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def touch(a: Box, b: Box, gap: float) -> bool:
    """Whether two boxes come within ``gap`` pixels of each other."""
    return not (a[2] + gap < b[0] or b[2] + gap < a[0] or a[3] + gap < b[1] or b[3] + gap < a[1])


def clip(box: Box, w: int, h: int) -> Box:
    """A box clipped to a w x h image."""
    return (max(0, box[0]), max(0, box[1]), min(w, box[2]), min(h, box[3]))


def overlap(a: Box, b: Box) -> int:
    """Pixel area two boxes share."""
    return max(0, min(a[2], b[2]) - max(a[0], b[0])) * max(0, min(a[3], b[3]) - max(a[1], b[1]))


def rachises(
    cfg: ColorConfig,
    obs: Observation,
    hsv: NDArray[np.uint8],
    leafish: NDArray[np.bool_],
    depth: NDArray[np.float32],
    scale: int,
    ped: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.int32], list[tuple[int, NDArray[np.float64], NDArray[np.float64]]]]:
    """Long peduncle/rachis strands outside leaves, pieces on one line merged.

    Returns the label image and, per strand, its label, centroid and unit
    direction (patch pixels). A strand split by a fruit in front is one rachis
    when each piece lies on the other's line. ``ped`` is the peduncle band's mask of
    ``hsv`` when the caller has it.
    """
    c = cfg
    if ped is None:
        ped = c.peduncle.mask(hsv)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
    leaf = refine(leafish & ~ped, 3 if scale == 1 else 1, 0)
    in_leaf = cv2.dilate(leaf.astype(np.uint8), k) > 0
    m = ped & ~in_leaf & (depth > 0)
    labels, blobs = components(m, max(4, c.min_peduncle_px // scale))
    few = depth[::8, ::8]
    few = few[few > 0]
    zs = _np_median(few) if few.size else 0.6
    s_px = px_per_m(obs, zs) / scale
    lines = []
    for b in blobs:
        if np.hypot(b.box[2] - b.box[0], b.box[3] - b.box[1]) < c.rachis_min_m * s_px:
            continue
        own = labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
        # The shape test below from the blob's moments first (most pieces fail it),
        # the pixels and their principal axes only for those that pass.
        # Thin and long: std across below a quarter of std along (calyx clumps fail).
        # The singular values of the centred pixel coordinates and the principal
        # direction come from the blob's second moments (as an SVD of its pixels).
        sv0, sv1, direction = _moment_axes(own, with_direction=True)
        if sv1 > 0.25 * sv0 or 4.0 * sv0 / np.sqrt(b.area) < c.rachis_min_m * s_px:
            continue
        vv, uu = nonzero(own)
        pts = np.stack([uu + b.box[0], vv + b.box[1]], 1).astype(float)
        lines.append([b.label, pts.mean(0), direction, pts])
    # Merge pieces of one rachis (collinear within a few millimetres).
    tol = c.rachis_line_tol_m * s_px
    merged: list[list[Any]] = []
    join = c.rachis_join_m * s_px

    def sampled(entry: list[Any]) -> tuple[NDArray[np.float64], Any, Any]:
        # At most ~150-300 of a strand's points, with their bounds (cached per entry
        # until its points grow by a merge).
        if len(entry) < 5 or entry[4][0] is not entry[3]:
            sub = entry[3][:: max(1, len(entry[3]) // 150)]
            entry[4:] = [(entry[3], sub, sub.min(0), sub.max(0))]
        return entry[4][1], entry[4][2], entry[4][3]

    for ln in lines:
        b, b_lo, b_hi = sampled(ln)
        for mg in merged:
            a, a_lo, a_hi = sampled(mg)
            # The boxes' distance bounds the points' from below: no pairs when it is
            # already too far to join. Only whether the nearest points come within
            # ``join`` counts: a pair that does lies within ``join`` of the other's box
            # on both axes, so the points outside it are left out first.
            box_gap = np.maximum(0.0, np.maximum(a_lo - b_hi, b_lo - a_hi))
            gap = join
            if float(np.hypot(*box_gap)) < join:
                na = a[((a > b_lo - join) & (a < b_hi + join)).all(1)]
                nb = b[((b > a_lo - join) & (b < a_hi + join)).all(1)]
                if len(na) and len(nb):
                    gap = float(np.sqrt(((na[:, None, :] - nb[None, :, :]) ** 2).sum(-1).min()))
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


def _np_median(values: NDArray[np.floating]) -> float:
    """``np.median`` of a 1D array without NaN, in the array's own precision, faster."""
    n = values.size
    lo, hi = (n - 1) // 2, n // 2
    s = np.partition(values, (lo, hi))
    return float((s[lo] + s[hi]) / 2)


def _moment_axes(mask: NDArray[np.bool_], with_direction: bool = False) -> Any:
    """Singular values of a mask's centred pixel coordinates, from its image moments.

    With ``with_direction``, also the unit principal direction (u, v) of its pixels.
    """
    mo = cv2.moments(mask.view(np.uint8), binaryImage=True)
    sxx, syy, sxy = mo["mu20"], mo["mu02"], mo["mu11"]
    mid = 0.5 * (sxx + syy)
    r = float(np.hypot(0.5 * (sxx - syy), sxy))
    sv0, sv1 = float(np.sqrt(max(mid + r, 0.0))), float(np.sqrt(max(mid - r, 0.0)))
    if not with_direction:
        return sv0, sv1
    ang = 0.5 * float(np.arctan2(2.0 * sxy, sxx - syy))
    return sv0, sv1, np.array([np.cos(ang), np.sin(ang)])


def blob_groups(
    cfg: ColorConfig,
    obs: Observation,
    red: NDArray[np.bool_],
    depth: NDArray[np.float32],
    scale: int,
    origin: tuple[int, int],
    cover: NDArray[np.bool_] | None = None,
    strands: tuple[NDArray[np.int32], list[Any]] | None = None,
) -> list[Group]:
    """Red blobs grouped into trusses.

    Blobs join when their boxes touch within ``group_gap_m``, or within
    ``bridge_gap_m`` when the box spanning both is mostly fruit and leaf (fruit
    seen in pieces between the leaflets of a leaf in front), and their depths agree.
    A group that two distinct rachis strands run through is split between them,
    each red pixel going to the nearer strand (trusses of neighbouring plants
    that overlap in the image).
    """
    c = cfg
    labels, blobs = components(red, max(1, c.min_fruit_px // (scale * scale)))
    z = []
    for b in blobs:
        sl = (slice(b.box[1], b.box[3]), slice(b.box[0], b.box[2]))
        z.append(median(depth[sl][labels[sl] == b.label]))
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
            if touch(a, b, c.group_gap_m * s_px):
                parent[find(i)] = find(j)
            elif cover is not None and touch(a, b, c.bridge_gap_m * s_px):
                u = union(a, b)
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
            box = union(box, blobs[i].box)
        sl = (slice(box[1], box[3]), slice(box[0], box[2]))
        mask = np.isin(labels[sl], [blobs[i].label for i in idx])
        for part, pbox in split_by_rachis(cfg, mask, box, strands, scale, obs):
            vv, uu = nonzero(part)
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
            groups.append(Group(gb, int(vv.size) * scale * scale, median(zz), (cu, cv), len(idx)))
    groups.sort(key=lambda g: g.centroid[0])
    return groups


def fruit_groups(
    cfg: ColorConfig,
    obs: Observation,
    red: NDArray[np.bool_],
    depth: NDArray[np.float32],
    scale: int,
    origin: tuple[int, int],
    strands: tuple[NDArray[np.int32], list[Any]] | None = None,
) -> list[Group]:
    """Trusses as 3D clusters of fruit.

    Fruit are the peaks of the red mask's distance transform (one per visible
    sphere); each is back-projected to its centre (surface depth plus its radius);
    fruit closer than ``fruit_link_m`` in 3D join one truss (single linkage). Red
    pixels go to the truss of their component's fruit, or of the nearest fruit
    where a component holds fruit of several trusses; pieces without a fruit peak
    (fruit seen through leaves) join the truss nearest in 3D. With ``strands``
    (:func:`rachises`), a cluster that two distinct rachises run through is split
    between them, each fruit going to the nearer one (trusses of neighbouring plants
    hanging into each other).
    """
    c = cfg
    ou, ov = origin
    labels, blobs = components(red, max(1, c.min_fruit_px // (scale * scale)))
    if not blobs:
        return []
    # The distance transform and its peaks on the red pixels' rows only, with a margin
    # of background rows (the same values: every pixel outside is background). Full
    # rows: on a narrower crop OpenCV rounds some values differently in the last bit,
    # which moves peaks on plateaus. Peaks are then searched on the bounding box.
    m8 = red.astype(np.uint8)
    x0, y0, w0, h0 = cv2.boundingRect(m8)
    pad = 3
    x0, y0 = max(0, x0 - pad), max(0, y0 - pad)
    x1, y1 = min(red.shape[1], x0 + w0 + 2 * pad), min(red.shape[0], y0 + h0 + 2 * pad)
    dt = cv2.distanceTransform(m8[y0:y1], cv2.DIST_L2, 3)[:, x0:x1]
    zs = [
        median(
            depth[b.box[1] : b.box[3], b.box[0] : b.box[2]][
                labels[b.box[1] : b.box[3], b.box[0] : b.box[2]] == b.label
            ]
        )
        for b in blobs
    ]
    s_px = [px_per_m(obs, z) / scale for z in zs]
    # Peaks: local maxima of the distance transform, large enough to be a fruit.
    dil = cv2.dilate(dt, np.ones((5, 5), np.uint8))
    r_floor = max(2.0, c.fruit_min_radius_m * min(s_px))
    pv, pu = nonzero((dt >= dil) & (dt >= r_floor))
    order = np.argsort(-dt[pv, pu])
    pv, pu = pv + y0, pu + x0
    fruits: list[tuple[float, float, float, int]] = []  # u, v, r_px, blob index
    blob_of = {b.label: i for i, b in enumerate(blobs)}
    cand_u, cand_v = pu[order].tolist(), pv[order].tolist()
    cand_r = dt[pv[order] - y0, pu[order] - x0].tolist()
    cand_l = labels[pv[order], pu[order]].tolist()
    # Greedy suppression, largest first: a peak within 0.9 of the larger radius of a
    # kept fruit is that fruit's (squared distances, hypot within rounding of the limit).
    # Peaks too small for their blob's depth are dropped first (they never suppress).
    # Plain floats, kept fruit in order: a peak is mostly suppressed by one of the first
    # (largest) fruit, and a few scalar steps cost less than array ones per peak.
    for u, v, r, lab in zip(cand_u, cand_v, cand_r, cand_l, strict=True):
        bi = blob_of.get(int(lab))
        if bi is None or r < c.fruit_min_radius_m * s_px[bi]:
            continue
        u, v = float(u), float(v)
        for ku, kv, kr, _ in fruits:
            du, dv = ku - u, kv - v
            lim = 0.9 * (kr if kr > r else r)
            d2, l2 = du * du + dv * dv, lim * lim
            if d2 < l2 * (1.0 - 1e-9) or (
                d2 <= l2 * (1.0 + 1e-9) and float(np.hypot(du, dv)) < lim
            ):
                break
        else:
            fruits.append((u, v, r, bi))
    centres = []
    for u, v, r, bi in fruits:
        win = depth[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2]
        win = win[win > 0]
        d = median(win) if win.size else zs[bi]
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
    if n:
        truss_of_fruit = split_by_lines(cfg, np.asarray(centres), truss_of_fruit)
    if strands is not None:
        truss_of_fruit = _split_fruit_by_rachis(
            cfg, fruits, truss_of_fruit, strands, scale, np.asarray(centres)
        )
    if n and cfg.join_gap_m > 0:
        truss_of_fruit = join_collinear(cfg, np.asarray(centres), truss_of_fruit)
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
            # Each pixel to the nearest of the blob's fruit (distance over its radius).
            vv, uu = nonzero(mask)
            fu = np.array([fruits[fi][0] for fi in own]) - b.box[0]
            fv = np.array([fruits[fi][1] for fi in own]) - b.box[1]
            fr = np.array([fruits[fi][2] for fi in own])
            dist = np.hypot(uu[None, :] - fu[:, None], vv[None, :] - fv[:, None]) / fr[:, None]
            near = np.argmin(dist, axis=0)
            owner = np.array([truss_of_fruit[fi] for fi in own])[near]
            for t in tids:
                sel = np.zeros_like(mask)
                hit = owner == t
                sel[vv[hit], uu[hit]] = True
                pixel_truss.setdefault(t, []).append((sel, b.box))
        else:
            cu, cv = b.centroid
            p = obs.pixel_to_world(cu * scale + ou, cv * scale + ov, zs[bi] + 0.02)
            best = None
            if n:
                best = int(np.argmin(np.linalg.norm(np.asarray(centres) - p, axis=1)))
            if best is not None and np.linalg.norm(centres[best] - p) < c.fruit_link_m:
                pixel_truss.setdefault(truss_of_fruit[best], []).append((mask, b.box))
            else:
                pixel_truss.setdefault(-1 - bi, []).append((mask, b.box))
    groups = []
    cc = np.asarray(centres).reshape(-1, 3)
    for tid, parts in pixel_truss.items():
        us, vs, ds = [], [], []
        for mask, box in parts:
            vv, uu = nonzero(mask)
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
            Group(
                gb,
                int(uu.size) * scale * scale,
                median(dd),
                (float(uu.mean()) * scale + ou, float(vv.mean()) * scale + ov),
                len(parts),
                fruit_axis(cc[[i for i in range(n) if truss_of_fruit[i] == tid]]),
                tuple(parts),
            )
        )
    groups.sort(key=lambda g: g.centroid[0])
    return groups


def _line_res(pts: NDArray[np.float64], sel: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Distances of points to the principal-axis line of the selected ones [m]."""
    q = pts[sel]
    ctr = q.mean(0)
    d = np.linalg.svd(q - ctr, full_matrices=False)[2][0]
    rel = pts - ctr
    return np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)


def _join_on_line(
    cfg: ColorConfig, pts: NDArray[np.float64], part: NDArray[np.int_]
) -> NDArray[np.int_]:
    """Parts of a fruit split joined again where they lie along one rachis line in 3D.

    Two parts (each of two fruit or more) join when one's fruit lie within
    ``rachis_one_line_m`` (mean) of the other's principal line: pieces of one rachis
    broken in the image by a leaf or a fruit in front.
    """
    out = part.copy()
    ids = [k for k in np.unique(part).tolist() if int((part == k).sum()) >= 2]
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            sel = (part == a) | (part == b)
            sub, sa = pts[sel], part[sel] == a
            ra, rb = _line_res(sub, sa), _line_res(sub, ~sa)
            if min(float(ra[~sa].mean()), float(rb[sa].mean())) < cfg.rachis_one_line_m:
                out[out == out[part == b][0]] = out[part == a][0]
    return out


def _connected(pts: NDArray[np.float64], link_m: float) -> bool:
    """Whether points form one cluster by single linkage at ``link_m`` [m]."""
    near = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1) < link_m
    seen = np.zeros(len(pts), bool)
    seen[0] = True
    while True:
        grow = near[seen].any(0) & ~seen
        if not grow.any():
            return bool(seen.all())
        seen |= grow


def _two_lines(
    cfg: ColorConfig, pts: NDArray[np.float64], rms1: float, tries: int = 8
) -> NDArray[np.bool_] | None:
    """The best split of fruit centres between two rachis lines, or None.

    Candidate lines pass through pairs of fruit one fruit spacing apart; pairs of
    candidates are tried cheapest first (squared distance of each fruit to the nearer
    line), each refined by principal axes; the first split whose parts each hold
    connected fruit (single linkage at ``fruit_link_m``: a truss is a chain), lie
    ``rachis_split_m`` apart and fit with 30 % less RMS than one line is taken.
    """
    c = cfg
    ia, ib = np.triu_indices(len(pts), 1)
    d = pts[ib] - pts[ia]
    n = np.linalg.norm(d, axis=1)
    ok = (n >= 0.02) & (n <= c.fruit_link_m + 0.02)
    if ok.sum() < 2:
        return None
    ia, d = ia[ok], d[ok] / n[ok, None]
    rel = pts[None, :, :] - pts[ia][:, None, :]  # (lines, fruit, 3)
    along = np.einsum("pfk,pk->pf", rel, d)
    res = np.linalg.norm(rel - along[..., None] * d[:, None, :], axis=2) ** 2
    cost = np.minimum(res[:, None, :], res[None, :, :]).sum(2)  # (lines, lines)
    cost[np.tril_indices(len(res))] = np.inf
    flat = np.argsort(cost, axis=None)[:tries]
    seen: set[bytes] = set()
    for f in flat:
        i, j = np.unravel_index(int(f), cost.shape)
        if not np.isfinite(cost[i, j]):
            break
        part = res[i] <= res[j]
        fitted = None  # (part, ra, rb) of the last fit, reused below when it is final
        for _ in range(3):
            if part.sum() < 2 or (~part).sum() < 2:
                break
            ra, rb = _line_res(pts, part), _line_res(pts, ~part)
            fitted = (part, ra, rb)
            new = ra <= rb
            if (new == part).all():
                break
            part = new
        key = (part if part[0] else ~part).tobytes()
        if key in seen:
            continue
        seen.add(key)
        na, nb = int(part.sum()), int((~part).sum())
        if min(na, nb) < max(2, c.min_fruit_per_rachis):
            continue
        if fitted is not None and fitted[0] is part:
            ra, rb = fitted[1], fitted[2]
        else:
            ra, rb = _line_res(pts, part), _line_res(pts, ~part)
        rms2 = float(np.sqrt(np.mean(np.where(part, ra, rb) ** 2)))
        apart = min(float(ra[~part].mean()), float(rb[part].mean()))
        if (
            rms2 <= 0.7 * rms1
            and apart >= c.rachis_split_m
            and _connected(pts[part], c.fruit_link_m)
            and _connected(pts[~part], c.fruit_link_m)
        ):
            return part
    return None


def split_by_lines(
    cfg: ColorConfig,
    centres: NDArray[np.float64],
    truss_of_fruit: list[int],
) -> list[int]:
    """Split fruit clusters that hold two trusses' rachis lines (neighbour plants).

    A truss's fruit centres lie along its rachis, a straight 3D line, within about a
    fruit radius of it (they alternate sides); a neighbouring plant's truss touching
    it joins the cluster by single linkage, but its fruit lie along another line. A
    cluster whose fruit stray more than ``rachis_fruit_tol_m`` (RMS) from one line is
    fitted by two (every pair of lines through pairs of fruit, each fruit to the
    nearer, then refined by principal axes); it is split when two lines fit far
    better and each part lies at least ``rachis_split_m`` (mean) off the other's
    line, each part with at least ``min_fruit_per_rachis`` fruit. Parts are split
    again the same way.

    Args:
        cfg: Colour perceiver configuration.
        centres: World fruit centres (n, 3) in [m].
        truss_of_fruit: Cluster id per fruit.

    Returns:
        The cluster id per fruit, new ids for split-off parts.
    """
    c = cfg
    out = list(truss_of_fruit)
    next_id = max(out, default=0) + 1
    todo = list(set(out))
    while todo:
        cid = todo.pop()
        members = [i for i, t in enumerate(out) if t == cid]
        if len(members) < 2 * c.min_fruit_per_rachis:
            continue
        pts = centres[members]
        one = _line_res(pts, np.ones(len(pts), bool))
        rms1 = float(np.sqrt(np.mean(one**2)))
        if rms1 < c.rachis_fruit_tol_m:
            continue
        part = _two_lines(c, pts, rms1)
        if part is None:
            continue
        for k in np.flatnonzero(~part):
            out[members[int(k)]] = next_id
        todo += [cid, next_id]
        next_id += 1
    return out


def join_collinear(
    cfg: ColorConfig,
    centres: NDArray[np.float64],
    truss_of_fruit: list[int],
) -> list[int]:
    """Join fruit clusters that are pieces of one truss's rachis line.

    A truss whose middle fruit are hidden (behind a neighbour plant's truss, or a
    leaf) falls apart by single linkage. Two clusters, one of at least three fruit,
    join when the other's fruit lie within ``rachis_one_line_m`` (mean) of its
    principal line, all their fruit together fit one line within
    ``rachis_fruit_tol_m`` (RMS: the rule :func:`split_by_lines` keeps a truss whole
    by) and their nearest fruit are at most ``join_gap_m`` apart. Closest pairs first.

    Args:
        cfg: Colour perceiver configuration.
        centres: World fruit centres (n, 3) in [m].
        truss_of_fruit: Cluster id per fruit.

    Returns:
        The cluster id per fruit, joined clusters under one id.
    """
    c = cfg
    out = np.asarray(truss_of_fruit)
    while True:
        ids = [k for k in np.unique(out).tolist() if int((out == k).sum()) >= 2]
        best = None
        for i, a in enumerate(ids):
            for b in ids[i + 1 :]:
                pa, pb = centres[out == a], centres[out == b]
                if max(len(pa), len(pb)) < 3:
                    continue
                gap = float(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=-1).min())
                if gap > c.join_gap_m or (best is not None and gap >= best[0]):
                    continue
                both = np.concatenate([pa, pb])
                sa = np.arange(len(both)) < len(pa)
                fits = []
                if len(pa) >= 3:
                    fits.append(float(_line_res(both, sa)[~sa].mean()))
                if len(pb) >= 3:
                    fits.append(float(_line_res(both, ~sa)[sa].mean()))
                if min(fits) >= c.rachis_one_line_m:
                    continue
                one = _line_res(both, np.ones(len(both), bool))
                if float(np.sqrt(np.mean(one**2))) >= c.rachis_fruit_tol_m:
                    continue
                best = (gap, a, b)
        if best is None:
            return out.tolist()
        out = np.where(out == best[2], best[1], out)


def split_by_rachis(
    cfg: ColorConfig,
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
    min_px = max(1, cfg.min_fruit_px // (scale * scale))
    parts = [(mask & (nearest == i), box) for i in range(len(own))]
    return [p for p in parts if int(p[0].sum()) >= min_px] or [(mask, box)]


def _split_fruit_by_rachis(
    cfg: ColorConfig,
    fruits: list[tuple[float, float, float, int]],
    truss_of_fruit: list[int],
    strands: tuple[NDArray[np.int32], list[Any]],
    scale: int,
    centres: NDArray[np.float64] | None = None,
) -> list[int]:
    """Split fruit clusters between distinct rachis strands running through them.

    With ``centres`` (world fruit centres), parts that continue one another's 3D line
    stay together (:func:`_join_on_line`).
    """
    labels, lines = strands
    if len(lines) < 2:
        return truss_of_fruit
    line_labels = {ln[0] for ln in lines}
    out = list(truss_of_fruit)
    next_id = max(out, default=0) + 1
    for cid in set(truss_of_fruit):
        members = [i for i, t in enumerate(truss_of_fruit) if t == cid]
        if len(members) < 2 * cfg.min_fruit_per_rachis:
            continue
        us = [fruits[i][0] for i in members]
        vs = [fruits[i][1] for i in members]
        rs = [fruits[i][2] for i in members]
        r = max(rs)
        box = (
            max(0, int(min(us) - r)),
            max(0, int(min(vs) - r)),
            int(max(us) + r) + 1,
            int(max(vs) + r) + 1,
        )
        sub = labels[box[1] : box[3], box[0] : box[2]]
        own = [lab for lab in np.unique(sub[sub > 0]).tolist() if lab in line_labels]
        if len(own) < 2:
            continue
        dists = np.stack(
            [cv2.distanceTransform((sub != lab).astype(np.uint8), cv2.DIST_L2, 3) for lab in own]
        )
        pick = [
            int(np.argmin(dists[:, int(fruits[i][1]) - box[1], int(fruits[i][0]) - box[0]]))
            for i in members
        ]
        counts = np.bincount(pick, minlength=len(own))
        if (counts[counts > 0] < cfg.min_fruit_per_rachis).any() or (counts > 0).sum() < 2:
            continue
        if centres is not None:
            pick = _join_on_line(cfg, centres[members], np.asarray(pick)).tolist()
            if len(set(pick)) < 2:
                continue
        for k in range(1, len(own)):
            for i, pk in zip(members, pick, strict=True):
                if pk == k:
                    out[i] = next_id
            next_id += 1
    return out
