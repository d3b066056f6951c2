"""Shape completion: sphere fits on synthetic points and on rendered, noisy scenes."""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.perception import ColorPerceiver, PerceptionError
from harvest_bt.perception.shape_completion import (
    CompletionConfig,
    complete_truss,
    disc_mask,
    eq7_cut_point,
    refine_sphere,
    sphere_from_points,
    truss_axis,
    visible_only_cut_point,
)
from harvest_bt.scene import CameraRenderer, generate, render_observation


def _cap(rng, centre, radius, n, half_angle, sigma):
    """Points on a spherical cap facing -x (towards a camera at -x)."""
    theta = np.arccos(rng.uniform(np.cos(half_angle), 1.0, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    d = np.column_stack([-np.cos(theta), np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi)])
    return centre + radius * d + rng.normal(0, sigma, (n, 3))


def test_sphere_from_four_points_is_exact():
    rng = np.random.default_rng(0)
    c, r = np.array([0.4, -0.1, 1.1]), 0.027
    pts = _cap(rng, c, r, 4, np.pi / 2, 0.0)
    fc, fr = sphere_from_points(pts)
    assert np.allclose(fc, c, atol=1e-9) and fr == pytest.approx(r, abs=1e-9)


def test_sphere_from_coplanar_points_is_none():
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    assert sphere_from_points(pts) is None


def test_refine_recovers_centre_from_a_noisy_cap():
    rng = np.random.default_rng(1)
    c, r = np.array([0.4, -0.1, 1.1]), 0.027
    pts = _cap(rng, c, r, 800, np.deg2rad(70), 0.0015)
    fc, fr = refine_sphere(pts, c + 0.005, r * 1.2)
    assert np.linalg.norm(fc - c) < 1e-3
    assert abs(fr - r) < 1e-3


def test_truss_axis_points_up_and_single_fruit_gives_z():
    centres = np.array([[0.4, 0, 1.0], [0.42, 0, 1.05], [0.44, 0, 1.10]])
    a = truss_axis(centres[::-1])
    assert a[2] > 0 and abs(np.linalg.norm(a) - 1) < 1e-12
    assert np.allclose(truss_axis(centres[:1]), [0, 0, 1])


def test_eq7_top_is_highest_completed_point_plus_offset():
    centres = np.array([[0.0, 0, 1.0], [0.0, 0, 1.1]])
    radii = np.array([0.02, 0.03])
    top, cut = eq7_cut_point(centres, radii, np.array([0, 0, 1.0]), 0.04, 0.0)
    assert np.allclose(top, [0, 0, 1.13])
    assert np.allclose(cut, [0, 0, 1.17])


def test_config_rejects_bad_radius_range():
    with pytest.raises(ValueError, match="radius_range_m"):
        CompletionConfig(radius_range_m=(0.04, 0.02))


def _truss_box(obs, truss):
    """Union of the colour perceiver's boxes near the truss (a leaf splits a truss)."""
    mean = np.array(truss.fruit_centres).mean(axis=0)
    refs = sorted(
        ColorPerceiver().find_trusses(obs).trusses,
        key=lambda r: np.linalg.norm(np.array(r.position) - mean),
    )
    p0 = np.array(refs[0].position)
    boxes = [r.box for r in refs if np.linalg.norm(np.array(r.position) - p0) < 0.12]
    return (
        min(b[0] for b in boxes),
        min(b[1] for b in boxes),
        max(b[2] for b in boxes),
        max(b[3] for b in boxes),
    )


def _fits_with_truth(seed):
    scene = generate(seed, "hard")
    data = scene.make_data()
    obs = render_observation(scene.model, data, noise=True, rng=np.random.default_rng(seed))
    seg, _ = CameraRenderer(scene.model, "head/rgbd", 640, 480).segmentation(data)
    truss = scene.manifest.trusses[0]
    shape = complete_truss(obs, _truss_box(obs, truss))
    centres = np.array(truss.fruit_centres)
    rows = []
    for fit in shape.fruits:
        k = int(np.argmin(np.linalg.norm(centres - fit.centre, axis=1)))
        gid = scene.model.geom(truss.fruit_geoms[k]).id
        disc = disc_mask(obs, centres[k], truss.fruit_radii[k])
        true_vis = float((seg == gid).sum() / disc.sum())
        err = float(np.linalg.norm(centres[k] - np.array(fit.centre)))
        rows.append((seed, k, true_vis, fit.visible_fraction, err))
    return rows, obs, truss, shape


def test_centre_within_3mm_from_a_40_percent_view():
    """Hard scenes, noise on: the fruit seen closest to 40 % is fitted within 3 mm."""
    rows = [r for seed in range(6) for r in _fits_with_truth(seed)[0]]
    seed, k, true_vis, est_vis, err = min(rows, key=lambda r: abs(r[2] - 0.40))
    assert abs(true_vis - 0.40) < 0.05, rows
    assert err < 0.003, f"seed {seed} fruit{k}: {1000 * err:.2f} mm at {true_vis:.2f} visible"
    # The reported visible fraction agrees with the ground truth within 0.1.
    assert abs(est_vis - true_vis) < 0.1
    # Partial views between 30 and 70 % visible: median centre error under 3 mm.
    band = [r[4] for r in rows if 0.3 <= r[2] <= 0.7]
    assert len(band) >= 5 and float(np.median(band)) < 0.003


def test_completion_is_deterministic_and_reports_evidence():
    _, obs, truss, shape = _fits_with_truth(1)
    again = complete_truss(obs, _truss_box(obs, truss))
    assert again.fruits == shape.fruits and again.cut_point == shape.cut_point
    assert shape.evidence["fruits"] == len(shape.fruits)
    assert shape.to_json()["fruits"][0]["radius"] == pytest.approx(shape.fruits[0].radius)
    # Completion places the cut point nearer the truth than the visible-only rule here.
    truth = np.array(truss.cut_point)
    _, raw = visible_only_cut_point(obs, _truss_box(obs, truss))
    assert np.linalg.norm(np.array(shape.cut_point) - truth) < np.linalg.norm(raw - truth)


def test_no_fruit_in_box_raises_with_the_reason():
    scene = generate(0, "hard")
    obs = render_observation(scene.model, scene.make_data(), noise=False)
    with pytest.raises(PerceptionError, match="red pixels in box"):
        complete_truss(obs, (0, 0, 10, 10))
