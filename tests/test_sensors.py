"""Head camera: projection with the reported intrinsics, noise model, observation."""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.scene import (
    HeadCamera,
    NoiseError,
    NoiseModel,
    RenderError,
    generate,
    render_observation,
)


@pytest.fixture(scope="module")
def scene():  # noqa: ANN201
    return generate(7, "easy")


def test_known_point_projects_to_its_rendered_pixel(scene) -> None:  # noqa: ANN001
    data = scene.make_data()
    cam = HeadCamera(scene.model, noise=False)
    obs = cam.observe(data)
    seg, _ = cam.renderer.segmentation(data)
    checked = 0
    for truss in scene.manifest.trusses:
        for name, radius in zip(truss.fruit_geoms, truss.fruit_radii, strict=True):
            gid = scene.model.geom(name).id
            u, v, z = obs.world_to_pixel(data.geom_xpos[gid])
            calyx = scene.model.geom(name.replace("fruit", "calyx")).id
            vv, uu = np.nonzero((seg == gid) | (seg == calyx))
            expected = np.pi * (obs.intrinsics.fx * radius / z) ** 2
            if abs(len(uu) - expected) > 0.05 * expected:
                continue  # partly hidden: its silhouette centroid is not its centre
            # A small sphere's silhouette centroid is its centre's image (sub-pixel).
            assert abs(u - uu.mean()) <= 1.0 and abs(v - vv.mean()) <= 1.0, (name, u, v)
            checked += 1
    assert checked >= 2


def test_depth_matches_geometry(scene) -> None:  # noqa: ANN001
    data = scene.make_data()
    obs = render_observation(scene.model, data, noise=False)
    cut = np.asarray(scene.manifest.trusses[0].cut_point)
    u, v, z = obs.world_to_pixel(cut)
    back = obs.pixel_to_world(u, v, depth=z)
    np.testing.assert_allclose(back, cut, atol=1e-9)
    assert obs.rgb.dtype == np.uint8 and obs.rgb.shape == (480, 640, 3)
    assert obs.depth.dtype == np.float32 and obs.depth.shape == (480, 640)
    assert obs.intrinsics.fx == pytest.approx(320 / np.tan(np.radians(34.5)), rel=2e-3)


def test_noise_off_is_exact_and_on_is_seeded(scene) -> None:  # noqa: ANN001
    data = scene.make_data()
    clean = HeadCamera(scene.model, noise=False).observe(data)
    a = HeadCamera(scene.model, noise=True, rng=np.random.default_rng(1)).observe(data)
    b = HeadCamera(scene.model, noise=True, rng=np.random.default_rng(1)).observe(data)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    np.testing.assert_array_equal(a.depth, b.depth)
    assert not np.array_equal(a.rgb, clean.rgb)
    # Calibration error within 2 mm / 0.1 deg.
    err = np.linalg.inv(clean.cam_to_world) @ a.cam_to_world
    assert 0 < np.linalg.norm(err[:3, 3]) <= 0.002 + 1e-12
    angle = np.degrees(np.arccos(np.clip((np.trace(err[:3, :3]) - 1) / 2, -1, 1)))
    assert 0 < angle <= 0.1 + 1e-9


def test_depth_noise_grows_with_distance() -> None:
    noise = NoiseModel(dropout=0.0)
    rng = np.random.default_rng(0)
    for z, lo, hi in ((0.5, 0.001, 0.002), (1.0, 0.005, 0.007)):
        flat = np.full((200, 200), z, dtype=np.float32)
        sigma = float(np.std(noise.apply_depth(flat, rng) - z))
        assert lo <= sigma <= hi, (z, sigma)


def test_bad_noise_parameters_are_named() -> None:
    with pytest.raises(NoiseError, match="dropout"):
        NoiseModel(dropout=1.5)
    with pytest.raises(NoiseError, match="min_range < max_range"):
        NoiseModel(min_range=2.0, max_range=1.0)


def test_colour_noise_and_lighting_jitter_statistics() -> None:
    noise = NoiseModel()
    rng = np.random.default_rng(3)
    grey = np.full((240, 320, 3), 128, dtype=np.uint8)
    frames = [noise.apply_color(grey, rng).astype(np.float64) for _ in range(40)]
    # Per-pixel noise about color_sigma levels within a frame (before the gains).
    within = np.median([np.std(f - f.mean(axis=(0, 1))) for f in frames])
    assert 2.2 <= within <= 2.8, within
    # Lighting jitter: the frame means vary by about gain_sigma * 128 levels.
    means = np.array([f.mean() for f in frames])
    assert 2.0 <= np.std(means) <= 9.0, np.std(means)
    # White balance: channels differ from each other within a frame.
    spread = np.median([np.ptp(f.mean(axis=(0, 1))) for f in frames])
    assert 0.5 <= spread <= 12.0, spread
    # Saturation at the ends of the range, no wrap-around.
    ends = np.zeros((2, 1000, 3), dtype=np.uint8)
    ends[1] = 255
    out = noise.apply_color(ends, rng)
    assert out[0].max() < 40 and out[1].min() > 200


def test_depth_dropouts_and_range_limits() -> None:
    noise = NoiseModel()
    rng = np.random.default_rng(4)
    depth = np.full((480, 640), 0.6, dtype=np.float32)
    depth[:40] = 3.5  # beyond max_range
    depth[40:60] = 0.05  # nearer than min_range
    out = noise.apply_depth(depth, rng)
    assert out.dtype == np.float32
    assert np.all(out[:60] == 0.0)
    dropped = float(np.mean(out[60:] == 0.0))
    assert 0.001 <= dropped <= 0.003, dropped
    np.testing.assert_array_equal(depth[60], np.float32(0.6))  # the input is untouched


def test_noise_does_not_depend_on_what_was_rendered_before() -> None:
    noise = NoiseModel()
    depth = np.full((120, 160), 0.7, dtype=np.float32)
    rgb = np.full((120, 160, 3), 90, dtype=np.uint8)
    a = (
        noise.apply_depth(depth, np.random.default_rng(9)),
        noise.apply_color(rgb, np.random.default_rng(9)),
    )
    noise.apply_depth(np.ones((600, 800), dtype=np.float32), np.random.default_rng(1))
    noise.apply_color(np.ones((600, 800, 3), dtype=np.uint8), np.random.default_rng(1))
    b = (
        noise.apply_depth(depth, np.random.default_rng(9)),
        noise.apply_color(rgb, np.random.default_rng(9)),
    )
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


def test_head_camera_renders_without_anti_aliasing_by_default(scene) -> None:  # noqa: ANN001
    data = scene.make_data()
    model = scene.model
    samples = model.vis.quality.offsamples
    plain = HeadCamera(model, noise=False)
    smooth = HeadCamera(model, noise=False, samples=None)
    assert plain.renderer.samples == 0 and smooth.renderer.samples == samples == 4
    assert model.vis.quality.offsamples == samples  # the caller's model is left as it was
    a, b = plain.observe(data), smooth.observe(data)
    diff = np.abs(a.rgb.astype(np.int16) - b.rgb).max(axis=2)
    # The same picture: they differ only along edges (sub-pixel averaging).
    assert 0 < np.mean(diff > 10) < 0.03 and np.mean(diff) < 1.5
    with pytest.raises(RenderError, match="samples must be in 0 .. 16"):
        HeadCamera(model, samples=32)


def test_level_bank_is_the_rounded_clipped_normal_bank_split_in_two():
    from harvest_bt.scene.noise import _bank

    sigma = 100.0  # large enough that some levels clip at +-255
    plus, minus = _bank("levels", 5000, sigma)
    normal = np.random.default_rng(1).standard_normal(10000, dtype=np.float32)
    levels = np.clip(np.round(normal * np.float32(sigma)), -255, 255).astype(np.int16)
    assert np.array_equal(plus, np.maximum(levels, 0).astype(np.uint8))
    assert np.array_equal(minus, np.maximum(-levels, 0).astype(np.uint8))
    assert plus.dtype == minus.dtype == np.uint8 and int(plus.max()) == 255
