"""Accuracy and latency of a perceiver against ground truth on generated scenes.

For every difficulty and seed: generate a one-plant scene, render the head camera with
the default noise model, and ask the perceiver. Scored per ripe truss in view, each
matched to one detection (``--match pixels``, the default: by the detections' own red
pixels, ``images['truss_labels_half']`` of the colour perceiver's find_trusses, against the
truss's fruit pixels in a segmentation render, an optimal one-to-one assignment by IoU
(:func:`match_by_pixels`; by the pixels inside the detection's box for perceivers without
the label image), so a detection that merged two trusses answers for one of them and the
other is not found; ``--match centre``: the old rule, the detection nearest its mean fruit
centre, which can score one detection's answer against two trusses):

- occlusion: precision, recall and F1 of ``occluded`` against the measured class
  (ground truth: cut-point region occluded share >= 0.05, i.e. moderate and hard);
- leaf grasp point (on occluded trusses): share of points whose pixel shows, in a
  segmentation render, a leaf the manifest lists as occluding that truss; for those,
  the distance of the world point from that leaf's midrib (the segment from its petiole
  base to its tip at rest, mm) and of the pixel from the projected midrib (px);
- cut point: 2D error (px) against the true cut point projected with the true camera
  pose, 3D error (mm) against the manifest; easy and moderate as seen; hard with the
  truss's occluding leaves hidden from the render (their geom group switched off),
  standing in for the lifted leaf;
- latency per answer (rendering excluded): wall time, main-thread CPU time
  (``time.thread_time``, the figure that compares versions on a shared machine) and
  process CPU time (with OpenCV's worker threads), per question.

Latency is timed per answer in the order the tree asks (find_trusses, then per truss
occlusion, leaf point, cut point), so answers after the first on a frame reuse its
per-frame work; ``--cold`` times every answer as the first on its frame.

Usage: ``python benchmarks/bench_perception.py --seeds 50 [--perceiver color|oracle]
[--plants N] [--cold] [--cv-threads N] [--match pixels|centre] [--worst N]
[--json out.json]``.

Measured (colour perceiver, seeds 0-49 per class; README "Perception" has the rest):
one plant F1 1.00, cut 2D RMSE 1.49 / 3.08 / 1.46 px and 3D 2.22 / 3.46 / 2.11 mm
(easy / moderate / hard), leaf points on the occluder 99 %, every answer type within
5 ms CPU on average; rows of 3 (``--plants 3``) F1 0.99, 5.28 / 21.55 / 18.98 px,
4.05 / 9.42 / 6.16 mm, 94.5 %, find_trusses 5.0 / 8.2 ms wall mean / p95 (held-out seeds
50-99: 24.07 / 33.90 / 17.07 px): a few trusses far off where a neighbour plant's truss
hangs into the truss's own (``--worst 10`` lists them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import harvest_bt.perception.color as color_module  # noqa: E402
import harvest_bt.perception.truss_groups as truss_groups  # noqa: E402
from harvest_bt.perception import ColorPerceiver, Observation, PerceptionError  # noqa: E402
from harvest_bt.perception.oracle import OCCLUDED_RATIO, OraclePerceiver  # noqa: E402
from harvest_bt.scene import DIFFICULTIES, SceneError, generate  # noqa: E402
from harvest_bt.scene.plant import LEAF_GROUP  # noqa: E402
from harvest_bt.scene.sensors import HeadCamera  # noqa: E402


def _observe(cam: HeadCamera, data: mujoco.MjData, option: mujoco.MjvOption | None) -> Observation:
    rgb, depth = cam.renderer.rgbd(data, option)
    pose = cam.renderer.cam_to_world(data) @ cam.calibration_error
    return Observation(
        cam.noise.apply_color(rgb, cam.rng),
        cam.noise.apply_depth(depth, cam.rng),
        cam.intrinsics,
        pose,
        float(data.time),
    )


def _match(refs, truth):
    """The detection nearest a truth truss's mean fruit centre (within 0.12 m), or None.

    The old rule (``--match centre``): it can give two truth trusses the same detection.
    """
    centre = np.mean(truth.fruit_centres, 0)
    best = min(refs, key=lambda r: np.linalg.norm(np.asarray(r.position) - centre), default=None)
    if best is None or np.linalg.norm(np.asarray(best.position) - centre) > 0.12:
        return None
    return best


# A detection is a truth truss's when its box holds at least this share of the truss's
# fruit pixels seen in the frame.
MIN_OWN_SHARE = 0.1


def fruit_owner(model: mujoco.MjModel, trusses) -> dict[int, str]:
    """Geom id -> truth truss id for every fruit geom of the given trusses."""
    out = {}
    for t in trusses:
        for name in t.fruit_geoms:
            out[int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name))] = t.id
    return out


def match_by_pixels(
    refs, trusses, seg, owner: dict[int, str], labels: np.ndarray | None = None
) -> dict[str, object]:
    """One detection per truth truss, by the trusses' fruit pixels.

    With ``labels`` (the colour perceiver's ``truss_labels_half``: detection k's red
    pixels marked k + 1 on the frame subsampled by two), each (detection, truth) pair
    scores the intersection over union of the detection's pixels and the truth's fruit
    pixels (segmentation render, subsampled the same way). Without it (perceivers that
    give boxes only), the truth's fruit pixels inside the detection's box over the union
    with all fruit pixels in the box. A pair is eligible when the detection holds at
    least ``MIN_OWN_SHARE`` of the truth's fruit pixels in the frame. The assignment,
    each detection and each truth at most once, is the one with the most pairs and,
    among those, the largest summed IoU (exhaustive over eligible pairs: an optimal
    assignment, as detection benchmarks match). A truth left without one is not found;
    a detection left without one is a duplicate or a fragment (counted, not scored).
    Truths with no fruit pixel in view fall back to the centre rule.
    """
    lut = np.full(int(seg.max()) + 2, -1, np.int32)
    ids = [t.id for t in trusses]
    for gid, tid in owner.items():
        if gid < len(lut) - 1 and tid in ids:
            lut[gid + 1] = ids.index(tid)
    own = lut[seg + 1]
    options: list[list[tuple[float, int]]] = [[] for _ in ids]
    if labels is not None:
        own = own[::2, ::2][: labels.shape[0], : labels.shape[1]]
        total = np.bincount(own[own >= 0].ravel(), minlength=len(ids))
        both = own >= 0
        det = labels[: own.shape[0], : own.shape[1]]
        size = np.bincount(det.ravel(), minlength=len(refs) + 1)
        joint = np.zeros((len(refs) + 1, len(ids)), np.int64)
        np.add.at(joint, (det[both], own[both]), 1)
        for ri in range(len(refs)):
            for ti in range(len(ids)):
                cnt = joint[ri + 1, ti]
                if total[ti] and cnt >= MIN_OWN_SHARE * total[ti]:
                    options[ti].append((float(cnt) / float(total[ti] + size[ri + 1] - cnt), ri))
    else:
        total = np.bincount(own[own >= 0].ravel(), minlength=len(ids))
        for ri, r in enumerate(refs):
            b = r.box
            sub = own[b[1] : b[3], b[0] : b[2]]
            cnt = np.bincount(sub[sub >= 0].ravel(), minlength=len(ids))
            in_box = int(cnt.sum())
            for ti in range(len(ids)):
                if total[ti] and cnt[ti] >= MIN_OWN_SHARE * total[ti]:
                    iou = float(cnt[ti]) / float(total[ti] + in_box - cnt[ti])
                    options[ti].append((iou, ri))
    best: tuple[int, float, tuple[int, ...]] = (0, 0.0, ())

    def search(ti: int, used: tuple[int, ...], n: int, score: float) -> None:
        nonlocal best
        if ti == len(ids):
            if (n, score) > best[:2]:
                best = (n, score, used)
            return
        for iou, ri in options[ti]:
            if ri not in used:
                search(ti + 1, (*used, ri), n + 1, score + iou)
        search(ti + 1, (*used, -1 - ti), n, score)

    search(0, (), 0, 0.0)
    out: dict[str, object] = {}
    used = set()
    for ti, ri in enumerate(best[2]):
        if ri >= 0:
            out[ids[ti]] = refs[ri]
            used.add(ri)
    for ti, t in enumerate(trusses):
        if not total[ti] and t.id not in out:
            ref = _match([r for i, r in enumerate(refs) if i not in used], t)
            if ref is not None:
                out[t.id] = ref
                used.add(refs.index(ref))
    return out


class TrueGroups:
    """``--true-groups``: the colour perceiver's fruit grouped by their true truss.

    A bench-only stand-in, to tell grouping errors from cut-point errors: inside the
    context, ``fruit_groups`` (as ``find_trusses`` calls it) gives each fruit peak the
    truss whose fruit pixels (segmentation render of the frame, every truss ripe or not)
    are the most in a 5 x 5 window at the peak (fruit without one stay alone), and the
    truss_groups steps that split and join clusters (``split_by_lines``, the rachis
    split, ``join_collinear``) do nothing else. Everything else (fruit peaks, pixels to
    trusses, all questions) runs as it is. ``frames`` maps ``id(obs)`` to the frame's
    per-pixel truss index (-1 off fruit).
    """

    def __init__(self) -> None:
        self.frames: dict[int, tuple[Observation, np.ndarray]] = {}
        self._now: tuple[Observation, np.ndarray] | None = None

    def __enter__(self) -> TrueGroups:
        self._saved = (
            color_module.fruit_groups,
            truss_groups.split_by_lines,
            truss_groups._split_fruit_by_rachis,
            truss_groups.join_collinear,
        )
        inner = color_module.fruit_groups

        def fruit_groups(cfg, obs, *a, **k):
            self._now = self.frames[id(obs)]
            return inner(cfg, obs, *a, **k)

        color_module.fruit_groups = fruit_groups
        truss_groups.split_by_lines = self._owners
        truss_groups._split_fruit_by_rachis = lambda cfg, fruits, of, *a, **k: of
        truss_groups.join_collinear = lambda cfg, centres, of: of
        return self

    def __exit__(self, *exc) -> None:
        (
            color_module.fruit_groups,
            truss_groups.split_by_lines,
            truss_groups._split_fruit_by_rachis,
            truss_groups.join_collinear,
        ) = self._saved

    def _owners(self, cfg, centres, truss_of_fruit) -> list[int]:
        assert self._now is not None
        obs, own = self._now
        out = []
        for i, c in enumerate(centres):
            u, v, _ = obs.world_to_pixel(c)
            u, v = int(round(u)), int(round(v))
            w = own[max(0, v - 2) : v + 3, max(0, u - 2) : u + 3].ravel()
            w = w[w >= 0]
            # Blobs without fruit take keys -1, -2, ... in fruit_groups: keep clear of them.
            out.append(int(np.bincount(w).argmax()) if w.size else -100000 - i)
        return out


def truss_index(model: mujoco.MjModel, trusses, seg: np.ndarray) -> np.ndarray:
    """Per pixel of a segmentation render, the index of the truss whose fruit it shows, or -1."""
    lut = np.full(model.ngeom + 1, -1, np.int32)
    for k, t in enumerate(trusses):
        for name in t.fruit_geoms:
            lut[int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)) + 1] = k
    return lut[np.clip(seg, -1, model.ngeom - 1) + 1]


def _to_segment(p, a, b) -> float:
    """Distance of a point from the segment a-b (any dimension, same units)."""
    p, a, b = (np.asarray(x, float) for x in (p, a, b))
    d = b - a
    t = float(np.clip((p - a) @ d / max(float(d @ d), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * d)))


def _spread(v: list[float]) -> dict[str, float] | None:
    """Median, mean, 90th percentile and max of a list, None if empty."""
    if not v:
        return None
    return {
        "median": float(np.median(v)),
        "mean": float(np.mean(v)),
        "p90": float(np.percentile(v, 90)),
        "max": float(np.max(v)),
        "n": len(v),
    }


def run(
    seeds: int,
    perceiver_name: str = "color",
    first_seed: int = 0,
    plants: int = 1,
    cold: bool = False,
    match: str = "pixels",
    true_groups: TrueGroups | None = None,
) -> dict:
    rows: dict[str, dict] = {}
    for diff in DIFFICULTIES:
        r = {
            "tp": 0,
            "fp": 0,
            "fn": 0,
            "tn": 0,
            "found": 0,
            "trusses": 0,
            "e2d": [],
            "e3d": [],
            "leaf_on": 0,
            "leaf_n": 0,
            "midrib_mm": [],
            "midrib_px": [],
            "errors": [],
            "lat": {},
            "cut_sources": {},
            "ratios": [],
            "cpu": {},
            "pcpu": {},
            "per_truss": [],
            "extra": 0,
        }
        for seed in range(first_seed, first_seed + seeds):
            try:
                scene = generate(seed, diff, n_plants=plants, plant_spacing=0.2)
            except SceneError as e:
                r["errors"].append(f"seed {seed}: no scene ({e})")
                continue
            model, man = scene.model, scene.manifest
            data = scene.make_data()
            cam = HeadCamera(model, True, np.random.default_rng([seed, 1]))
            perceiver = (
                ColorPerceiver() if perceiver_name == "color" else OraclePerceiver(man, model, data)
            )
            obs = _observe(cam, data, None)
            true_pose = cam.renderer.cam_to_world(data)
            seg, _ = cam.renderer.segmentation(data)
            if true_groups is not None:
                true_groups.frames = {id(obs): (obs, truss_index(model, man.trusses, seg))}

            def timed(q, fn, *a, lat=r["lat"], cpu=r["cpu"], pcpu=r["pcpu"]):
                # A perceiver keeps per-frame work between questions on one frame (as the
                # tree asks them: find_trusses, then occlusion, leaf point, cut point);
                # cold drops it so each answer is timed as if it were the first.
                if cold:
                    getattr(fn.__self__, "forget", lambda: None)()
                t0, c0, p0 = time.perf_counter(), time.thread_time(), time.process_time()
                out = fn(*a)
                lat.setdefault(q, []).append((time.perf_counter() - t0) * 1e3)
                cpu.setdefault(q, []).append((time.thread_time() - c0) * 1e3)
                pcpu.setdefault(q, []).append((time.process_time() - p0) * 1e3)
                return out

            found = timed("find_trusses", perceiver.find_trusses, obs)
            scored = []
            for t in man.trusses:
                u, v, z = obs.world_to_pixel(np.mean(t.fruit_centres, 0))
                if t.ripeness == "ripe" and 0 <= u < 640 and 0 <= v < 480 and z > 0:
                    scored.append(t)
            owner = fruit_owner(model, scored)

            def matcher(ans, frame_seg, scored=scored, owner=owner):
                if match == "centre":
                    return {t.id: _match(ans.trusses, t) for t in scored}
                labels = ans.images.get("truss_labels_half")
                return match_by_pixels(list(ans.trusses), scored, frame_seg, owner, labels)

            matches = matcher(found, seg)
            r["extra"] += len(found.trusses) - len({id(x) for x in matches.values() if x})
            if diff == "hard":
                opt = mujoco.MjvOption()
                opt.geomgroup[LEAF_GROUP] = 0
                cut_obs_h = _observe(cam, data, opt)
                seg_h, _ = cam.renderer.segmentation(data, opt)
                if true_groups is not None:
                    true_groups.frames[id(cut_obs_h)] = (
                        cut_obs_h,
                        truss_index(model, man.trusses, seg_h),
                    )
                matches_h = matcher(perceiver.find_trusses(cut_obs_h), seg_h)
            for t in scored:
                r["trusses"] += 1
                ref = matches.get(t.id)
                if ref is None:
                    r["errors"].append(f"seed {seed} {t.id}: not found")
                    continue
                r["found"] += 1
                truth_occ = t.cut_occlusion >= OCCLUDED_RATIO
                try:
                    occ = timed("occlusion", perceiver.occlusion, obs, ref)
                except PerceptionError as e:
                    r["errors"].append(f"seed {seed} {t.id}: {e}")
                    continue
                r["ratios"].append(occ.ratio)
                key = (
                    ("tp" if occ.occluded else "fn")
                    if truth_occ
                    else ("fp" if occ.occluded else "tn")
                )
                r[key] += 1
                if truth_occ:
                    r["leaf_n"] += 1
                    try:
                        lp = timed("leaf_grasp_point", perceiver.leaf_grasp_point, obs, ref)
                        u, v = (int(round(x)) for x in lp.pixel)
                        gid = (
                            int(seg[v, u])
                            if 0 <= v < seg.shape[0] and 0 <= u < seg.shape[1]
                            else -1
                        )
                        body = model.body(int(model.geom_bodyid[gid])).name if gid >= 0 else ""
                        r["leaf_on"] += int(body in t.occluding_leaves)
                        if body in t.occluding_leaves:
                            leaf = man.leaf(body)
                            r["midrib_mm"].append(
                                _to_segment(np.asarray(lp.point), leaf.base, leaf.tip) * 1e3
                            )
                            tobs = Observation(obs.rgb, obs.depth, obs.intrinsics, true_pose)
                            a, b = (
                                np.array(tobs.world_to_pixel(x)[:2]) for x in (leaf.base, leaf.tip)
                            )
                            r["midrib_px"].append(_to_segment(np.asarray(lp.pixel), a, b))
                    except PerceptionError as e:
                        r["errors"].append(f"seed {seed} {t.id}: {e}")
                cut_obs, cut_ref = obs, ref
                if diff == "hard":
                    cut_obs, cut_ref = cut_obs_h, matches_h.get(t.id) or ref
                    # The perceiver keeps one frame's work: the questions on the first
                    # frame replaced it; find the trusses on this one again (untimed, as
                    # the tree asks after the lift), so the cut point has its frame's
                    # detections (fruit lines) as in an episode.
                    perceiver.find_trusses(cut_obs)
                try:
                    cp = timed("cut_point", perceiver.cut_point, cut_obs, cut_ref)
                except PerceptionError as e:
                    r["errors"].append(f"seed {seed} {t.id}: {e}")
                    continue
                r["cut_sources"][cp.source] = r["cut_sources"].get(cp.source, 0) + 1
                truth = np.asarray(t.cut_point)
                r["e3d"].append(float(np.linalg.norm(np.asarray(cp.point) - truth)) * 1e3)
                tobs = Observation(obs.rgb, obs.depth, obs.intrinsics, true_pose)
                tu, tv, _ = tobs.world_to_pixel(truth)
                r["e2d"].append(float(np.hypot(cp.pixel[0] - tu, cp.pixel[1] - tv)))
                r["per_truss"].append(
                    {
                        "seed": seed,
                        "truss": t.id,
                        "e2d_px": r["e2d"][-1],
                        "e3d_mm": r["e3d"][-1],
                        "source": cp.source,
                        "pixel": [float(x) for x in cp.pixel],
                        "truth_pixel": [float(tu), float(tv)],
                    }
                )
        rows[diff] = r
    return rows


def summarise(rows: dict) -> dict:
    out = {}
    for diff, r in rows.items():
        tp, fp, fn = r["tp"], r["fp"], r["fn"]
        prec = tp / (tp + fp) if tp + fp else float("nan")
        rec = tp / (tp + fn) if tp + fn else float("nan")
        acc = (tp + r["tn"]) / max(1, tp + fp + fn + r["tn"])
        out[diff] = {
            "trusses": r["trusses"],
            "found": r["found"],
            "accuracy": acc,
            "tp": tp,
            "fp": fp,
            "fn": fn,
            "tn": r["tn"],
            "precision": prec,
            "recall": rec,
            "cut_rmse_px": float(np.sqrt(np.mean(np.square(r["e2d"])))) if r["e2d"] else None,
            "cut_mean_mm": float(np.mean(r["e3d"])) if r["e3d"] else None,
            "cut_p90_mm": float(np.percentile(r["e3d"], 90)) if r["e3d"] else None,
            "leaf_on_share": r["leaf_on"] / r["leaf_n"] if r["leaf_n"] else None,
            "leaf_n": r["leaf_n"],
            "midrib_mm": _spread(r["midrib_mm"]),
            "midrib_px": _spread(r["midrib_px"]),
            "cut_sources": r["cut_sources"],
            "ratio_min": min(r["ratios"], default=None),
            "ratio_max": max(r["ratios"], default=None),
            "latency_ms": {
                q: {
                    "median": float(np.median(v)),
                    "p95": float(np.percentile(v, 95)),
                    "max": float(np.max(v)),
                }
                for q, v in r["lat"].items()
            },
            "errors": r["errors"][:10],
            "per_truss": r["per_truss"],
            "extra_detections": r["extra"],
        }
    tp = sum(r["tp"] for r in rows.values())
    fp = sum(r["fp"] for r in rows.values())
    fn = sum(r["fn"] for r in rows.values())
    f1 = 2 * tp / (2 * tp + fp + fn) if tp else 0.0
    e2d = [e for r in rows.values() for e in r["e2d"]]
    e3d = [e for r in rows.values() for e in r["e3d"]]
    lat = [x for r in rows.values() for v in r["lat"].values() for x in v]
    cpu = [x for r in rows.values() for v in r["cpu"].values() for x in v]
    per_q: dict[str, list[float]] = {}
    per_q_cpu: dict[str, list[float]] = {}
    per_q_pcpu: dict[str, list[float]] = {}
    for r in rows.values():
        for q, v in r["lat"].items():
            per_q.setdefault(q, []).extend(v)
        for q, v in r["cpu"].items():
            per_q_cpu.setdefault(q, []).extend(v)
        for q, v in r["pcpu"].items():
            per_q_pcpu.setdefault(q, []).extend(v)
    ln = sum(r["leaf_n"] for r in rows.values())
    out["all"] = {
        "occlusion_precision": tp / (tp + fp) if tp + fp else None,
        "occlusion_recall": tp / (tp + fn) if tp + fn else None,
        "occlusion_f1": f1,
        "cut_rmse_px": float(np.sqrt(np.mean(np.square(e2d)))) if e2d else None,
        "cut_mean_mm": float(np.mean(e3d)) if e3d else None,
        "leaf_on_share": sum(r["leaf_on"] for r in rows.values()) / ln if ln else None,
        "latency_mean_ms": float(np.mean(lat)) if lat else None,
        "latency_median_ms": float(np.median(lat)) if lat else None,
        "latency_p95_ms": float(np.percentile(lat, 95)) if lat else None,
        "cpu_mean_ms": float(np.mean(cpu)) if cpu else None,
        "cpu_median_ms": float(np.median(cpu)) if cpu else None,
        "cpu_p95_ms": float(np.percentile(cpu, 95)) if cpu else None,
        "latency_by_question_median_ms": {q: float(np.median(v)) for q, v in per_q.items()},
        "latency_by_question_mean_p95_ms": {
            q: (float(np.mean(v)), float(np.percentile(v, 95))) for q, v in per_q.items()
        },
        "cpu_by_question_mean_p95_ms": {
            q: (float(np.mean(v)), float(np.percentile(v, 95))) for q, v in per_q_cpu.items()
        },
        "process_cpu_by_question_mean_p95_ms": {
            q: (float(np.mean(v)), float(np.percentile(v, 95))) for q, v in per_q_pcpu.items()
        },
        "answers_timed": {q: len(v) for q, v in per_q.items()},
        "load_average": os.getloadavg()[0],
    }
    return out


def _f(x, fmt="{:.3f}"):
    return "-" if x is None or (isinstance(x, float) and np.isnan(x)) else fmt.format(x)


def table(s: dict) -> str:
    lines = [
        "| class | trusses | found | prec | recall | accuracy | cut 2D RMSE px | cut 3D mean mm"
        " | leaf on occluder | latency median/p95 ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for diff in DIFFICULTIES:
        r = s[diff]
        lat = [x for v in r["latency_ms"].values() for x in (v["median"],)]
        p95 = [v["p95"] for v in r["latency_ms"].values()]
        lines.append(
            f"| {diff} | {r['trusses']} | {r['found']} | {_f(r['precision'])} | {_f(r['recall'])}"
            f" | {_f(r['accuracy'])} | {_f(r['cut_rmse_px'], '{:.2f}')}"
            f" | {_f(r['cut_mean_mm'], '{:.2f}')} | {_f(r['leaf_on_share'])} ({r['leaf_n']})"
            f" | {_f(max(lat) if lat else None, '{:.2f}')}"
            f"/{_f(max(p95) if p95 else None, '{:.2f}')} |"
        )
    a = s["all"]
    lines.append(
        f"\nall: occlusion P {_f(a['occlusion_precision'])} R {_f(a['occlusion_recall'])} "
        f"F1 {_f(a['occlusion_f1'])}; cut 2D RMSE {_f(a['cut_rmse_px'], '{:.2f}')} px, "
        f"3D mean {_f(a['cut_mean_mm'], '{:.2f}')} mm; leaf points on occluder "
        f"{_f(a['leaf_on_share'])}; latency per answer mean "
        f"{_f(a['latency_mean_ms'], '{:.2f}')} ms, median "
        f"{_f(a['latency_median_ms'], '{:.2f}')} ms, p95 {_f(a['latency_p95_ms'], '{:.2f}')} ms"
        f" (thread CPU time mean {_f(a['cpu_mean_ms'], '{:.2f}')} ms, median "
        f"{_f(a['cpu_median_ms'], '{:.2f}')} ms, p95 {_f(a['cpu_p95_ms'], '{:.2f}')} ms); "
        f"load average {a['load_average']:.1f} at the end (other processes share the CPUs)"
    )
    lines.append(
        "\nper question, ms mean / p95 (n): wall | main-thread CPU | process CPU (with "
        "OpenCV's worker threads)"
    )
    for q, (m, p) in a["latency_by_question_mean_p95_ms"].items():
        cm, cp = a["cpu_by_question_mean_p95_ms"][q]
        pm, pp = a["process_cpu_by_question_mean_p95_ms"][q]
        lines.append(
            f"  {q:17s} {m:5.2f} / {p:5.2f} ({a['answers_timed'][q]}) | {cm:5.2f} / {cp:5.2f}"
            f" | {pm:5.2f} / {pp:5.2f}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50, help="seeds per difficulty (>= 1)")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--perceiver", choices=["color", "oracle"], default="color")
    ap.add_argument("--plants", type=int, default=1, help="plants per scene, 0.2 m apart")
    ap.add_argument(
        "--cold", action="store_true", help="time every answer without the per-frame cache"
    )
    ap.add_argument(
        "--cv-threads", type=int, help="cv2.setNumThreads (default: OpenCV's own choice)"
    )
    ap.add_argument(
        "--match",
        choices=["pixels", "centre"],
        default="pixels",
        help="detection to truth: by the truss's fruit pixels in the box, one to one"
        " (default), or the old nearest fruit centre (two truths can share one)",
    )
    ap.add_argument(
        "--true-groups",
        action="store_true",
        help="colour perceiver: fruit grouped by their true truss (segmentation render),"
        " to tell grouping errors from cut-point errors (a stand-in: not a perceiver)",
    )
    ap.add_argument("--json", help="write the summary here")
    ap.add_argument(
        "--worst", type=int, default=0, help="list the N worst cut points per class (3D error)"
    )
    args = ap.parse_args(argv)
    if args.seeds < 1:
        ap.error("--seeds must be >= 1")
    if args.cv_threads is not None:
        cv2.setNumThreads(args.cv_threads)
    t0 = time.time()
    load0 = os.getloadavg()[0]
    if args.true_groups and args.perceiver != "color":
        ap.error("--true-groups is for the colour perceiver")
    if args.true_groups:
        with TrueGroups() as tg:
            rows = run(
                args.seeds, args.perceiver, args.first_seed, args.plants, args.cold, args.match, tg
            )
    else:
        rows = run(args.seeds, args.perceiver, args.first_seed, args.plants, args.cold, args.match)
    s = summarise(rows)
    s["all"]["load_average_start"] = load0
    s["all"]["cv_threads"] = cv2.getNumThreads()
    print(
        f"perceiver {args.perceiver}, {args.seeds} seeds per class, {args.plants} plant(s) per"
        f" scene, noise on, 640x480, answers timed {'cold' if args.cold else 'with the cache'},"
        f" OpenCV threads {cv2.getNumThreads()}, load average {load0:.1f} at the start"
        + (", fruit grouped by their TRUE truss (--true-groups)" if args.true_groups else "")
    )
    print(table(s))
    for diff in DIFFICULTIES:
        r = s[diff]
        print(
            f"  {diff}: measured ratio {_f(r['ratio_min'])} .. {_f(r['ratio_max'])}, "
            f"cut sources {r['cut_sources']}, detections matched to no truss (fragments,"
            f" duplicates) {r['extra_detections']}"
        )
        for key, unit in (("midrib_mm", "mm"), ("midrib_px", "px")):
            m = r[key]
            if m:
                print(
                    f"  {diff}: leaf point to the leaf's midrib (3D, {unit}) median "
                    f"{m['median']:.1f}, mean {m['mean']:.1f}, p90 {m['p90']:.1f}, max "
                    f"{m['max']:.1f} ({m['n']} points on an occluding leaf)"
                    if unit == "mm"
                    else f"  {diff}: ... in the image (px, true pose) median {m['median']:.1f}, "
                    f"mean {m['mean']:.1f}, p90 {m['p90']:.1f}"
                )
    for diff in DIFFICULTIES:
        worst = sorted(s[diff]["per_truss"], key=lambda x: -x["e3d_mm"])[: args.worst]
        for w in worst:
            print(
                f"  {diff} worst: seed {w['seed']} {w['truss']} {w['e3d_mm']:.1f} mm"
                f" {w['e2d_px']:.1f} px ({w['source']})"
            )
    for diff in DIFFICULTIES:
        for e in s[diff]["errors"]:
            print(f"  {diff}: {e}")
    print(f"({time.time() - t0:.0f} s)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(s, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
