"""Head camera: projection with the reported intrinsics, noise model, observation."""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.scene import HeadCamera, NoiseError, NoiseModel, generate, render_observation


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
