"""The colour perceiver's fast paths give what the plain numpy/OpenCV calls give.

Each helper that replaced a slower call (for the 5 ms answer budget) is checked against
that call on random or drawn inputs; the midrib line against a drawn compound leaf.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from harvest_bt.perception import ColorConfig, ColorPerceiver, leaf_grasp_score
from harvest_bt.perception.geometry import elongation, percentile
from harvest_bt.perception.midrib import midrib_line
from harvest_bt.perception.segmentation import (
    BandTable,
    HueBand,
    components,
    nonzero,
    subsample,
)
from harvest_bt.perception.truss_groups import _moment_axes, _np_median


def _random_hsv(rng: np.random.Generator, h: int = 90, w: int = 70) -> np.ndarray:
    return np.stack(
        [rng.integers(0, 181, (h, w)), rng.integers(0, 256, (h, w)), rng.integers(0, 256, (h, w))],
        -1,
    ).astype(np.uint8)


def test_band_table_gives_each_bands_inrange_mask() -> None:
    c = ColorConfig()
    bands = (
        c.red,
        c.leaf,
        c.peduncle,
        c.stem,
        *c.not_leaf,
        HueBand(0, 180, 0, 0),
        HueBand(175, 3, 254, 0, 255, 10),
        HueBand(90, 90, 10, 20, 30, 40),
    )
    table = BandTable(bands)
    rng = np.random.default_rng(0)
    for _ in range(3):
        hsv = _random_hsv(rng)
        masks = table.masks(hsv)
        for b in bands:
            assert (masks[b] == b.mask(hsv)).all(), b
        # A band outside the table falls back to its own mask.
        other = HueBand(50, 60, 5, 5)
        assert (masks[other] == other.mask(hsv)).all()


def test_band_table_refuses_more_than_eight_bands() -> None:
    with pytest.raises(ValueError, match="at most 8"):
        BandTable(tuple(HueBand(i, i + 1) for i in range(9)))


def test_nonzero_and_subsample_match_numpy() -> None:
    rng = np.random.default_rng(1)
    for shape in [(480, 640), (7, 5), (1, 9), (9, 1)]:
        m = rng.random(shape) > 0.7
        for a, b in zip(np.nonzero(m), nonzero(m), strict=True):
            assert (a == b).all() and a.dtype == b.dtype
        img = rng.integers(0, 255, (*shape, 3), dtype=np.uint8)
        dep = rng.random(shape).astype(np.float32)
        for step in (1, 2, 3):
            assert (subsample(img, step) == img[::step, ::step]).all()
            assert (subsample(dep, step) == dep[::step, ::step]).all()
    with pytest.raises(ValueError, match="2D"):
        nonzero(np.zeros(4, bool))


def test_percentile_and_median_match_numpy() -> None:
    rng = np.random.default_rng(2)
    for i in range(2000):
        n = int(rng.integers(1, 600))
        a = rng.integers(0, 500, n).astype(float) if i % 2 else rng.random(n) * 3
        q = float(rng.choice([0.0, 5.0, 10.0, 50.0, 90.0, 100.0, rng.random() * 100]))
        assert percentile(a, q) == float(np.percentile(a, q))
        f32 = a.astype(np.float32)
        assert _np_median(f32) == float(np.median(f32))
    with pytest.raises(ValueError, match="empty"):
        percentile(np.zeros(0), 5.0)
    with pytest.raises(ValueError, match=r"\[0, 100\]"):
        percentile(np.ones(3), 101.0)


def test_closed_form_shape_tests_match_the_svd() -> None:
    rng = np.random.default_rng(3)
    for _ in range(1000):
        n = int(rng.integers(3, 200))
        q = rng.normal(size=(n, 2)) * [rng.random() * 10, rng.random() * 3]
        th = rng.random() * np.pi
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        q = np.round(q @ rot * 3)
        q -= q.mean(0)
        s = np.linalg.svd(q, compute_uv=False)
        for r in (0.25, 0.5):
            assert elongation(q, r) == bool(s[1] < r * s[0])
    for _ in range(200):
        m = np.zeros((40, 60), bool)
        x0, y0 = rng.integers(0, 30, 2)
        m[y0 : y0 + rng.integers(1, 10), x0 : x0 + rng.integers(1, 30)] = True
        m |= rng.random((40, 60)) > 0.97
        vv, uu = np.nonzero(m)
        pts = np.stack([uu, vv], 1).astype(float)
        s = np.linalg.svd(pts - pts.mean(0), compute_uv=False)
        a = _moment_axes(m)
        assert abs(a[0] - s[0]) < 1e-6 * max(1.0, s[0]) and abs(a[1] - s[1]) < 1e-4 * max(1, s[0])


def test_components_with_16_bit_labels_match_opencv() -> None:
    rng = np.random.default_rng(4)
    for _ in range(100):
        m = rng.random((int(rng.integers(1, 90)), int(rng.integers(1, 90)))) > rng.random()
        labels, blobs = components(m, 2)
        n, ref, stats, _ = cv2.connectedComponentsWithStats(m.astype(np.uint8), connectivity=8)
        assert (labels > 0).sum() <= m.sum()
        assert [b.area for b in blobs] == sorted(
            (int(a) for a in stats[1:, 4] if a >= 2), reverse=True
        )
        for b in blobs:
            assert int((labels == b.label).sum()) == b.area
            assert (ref[labels == b.label] == ref[labels == b.label][0]).all()


def _compound_leaf(angle: float, h: int = 220, w: int = 260) -> tuple[np.ndarray, tuple]:
    """A drawn leaf: a midrib through (130, 110) at ``angle`` with leaflet pairs."""
    m = np.zeros((h, w), np.uint8)
    c = np.array([130.0, 110.0])
    d = np.array([np.cos(angle), np.sin(angle)])
    n = np.array([-d[1], d[0]])
    a, b = c - 90 * d, c + 90 * d
    cv2.line(m, tuple(int(x) for x in a), tuple(int(x) for x in b), 1, 4)
    for s in (-60, -20, 20, 60):
        for side in (-1, 1):
            centre = c + s * d + side * 22 * n + 10 * d
            yaw = np.degrees(angle + side * 0.95)
            cv2.ellipse(m, tuple(int(x) for x in centre), (30, 12), yaw, 0, 360, 1, -1)
    return m.astype(bool), (c, d)


@pytest.mark.parametrize("angle", [0.3, 1.0, -0.6, 2.2])
def test_midrib_line_follows_a_drawn_compound_leaf(angle: float) -> None:
    mask, (c, d) = _compound_leaf(angle)
    rib = midrib_line(mask)
    assert rib is not None
    # On the drawn midrib within 2 px along its length, direction within 2 degrees.
    for s in (-60, 0, 60):
        p = c + s * d
        assert float(rib.distance(np.array([p[0]]), np.array([p[1]]))[0]) < 2.0
    assert abs(float(np.dot(rib.direction, d))) > np.cos(np.radians(2.0))


def test_midrib_line_on_a_tiny_mask_is_none_and_bins_are_checked() -> None:
    m = np.zeros((10, 10), bool)
    m[5, 5] = True
    assert midrib_line(m) is None
    with pytest.raises(ValueError, match="bin_px"):
        midrib_line(m, bin_px=0.0)


def test_grasp_score_argmax_stays_on_the_candidates() -> None:
    mask, (c, d) = _compound_leaf(0.4)
    rib = midrib_line(mask)
    vv, uu = np.nonzero(mask)
    on = np.zeros_like(mask)
    near = rib.distance(uu, vv) <= 2.0
    on[vv[near], uu[near]] = True
    centre = (float(c[0] + 80 * d[0] + 40), float(c[1] + 80 * d[1]))
    free = leaf_grasp_score(mask, centre, 10.0, None)
    held = leaf_grasp_score(mask, centre, 10.0, None, candidates=on)
    assert on[held.pixel[1], held.pixel[0]]
    assert not on[free.pixel[1], free.pixel[0]]  # a leaflet beside the midrib otherwise
    # No candidate on the leaf: the whole leaf again.
    none = leaf_grasp_score(mask, centre, 10.0, None, candidates=np.zeros_like(mask))
    assert none.pixel == free.pixel


def test_color_config_checks_the_midrib_settings() -> None:
    with pytest.raises(ValueError, match="grasp_midrib_px"):
        ColorConfig(grasp_midrib_px=-1.0)
    with pytest.raises(ValueError, match="midrib_bin_px"):
        ColorConfig(midrib_bin_px=0.0)
    assert ColorPerceiver(ColorConfig(grasp_midrib_px=0.0)).config.grasp_midrib_px == 0.0
