"""Generator: determinism, measured difficulty classes, manifest, errors."""

from __future__ import annotations

import colorsys
import importlib.util
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from harvest_bt.scene import (
    CLASS_BOUNDS,
    HeadCamera,
    SceneError,
    default_scene,
    generate,
    in_class,
    load_scene,
)

SEEDS = range(30)
GOLDEN = Path(__file__).parent / "golden" / "scene_fingerprints.py"


def _golden_module():  # noqa: ANN202
    spec = importlib.util.spec_from_file_location("scene_fingerprints", GOLDEN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_same_seed_same_scene_byte_for_byte() -> None:
    a, b = generate(11, "moderate"), generate(11, "moderate")
    assert a.xml == b.xml
    assert a.manifest == b.manifest
    assert generate(12, "moderate").xml != a.xml


@pytest.mark.parametrize("difficulty", ["easy", "moderate", "hard"])
def test_thirty_seeds_fall_in_their_class(difficulty: str) -> None:
    cut, fruit = [], []
    for seed in SEEDS:
        truss = generate(seed, difficulty).manifest.trusses[0]
        assert truss.difficulty == difficulty
        assert in_class(difficulty, truss.cut_occlusion, truss.fruit_occlusion), (seed, truss)
        cut.append(truss.cut_occlusion)
        fruit.append(truss.fruit_occlusion)
    (c0, c1), (f0, f1) = CLASS_BOUNDS[difficulty]
    assert c0 <= min(cut) and max(cut) <= c1
    assert f0 <= min(fruit) and max(fruit) <= f1


def test_hard_trusses_name_their_occluding_leaves() -> None:
    for seed in range(5):
        scene = generate(seed, "hard")
        truss = scene.manifest.trusses[0]
        assert truss.occluding_leaves
        for leaf_id in truss.occluding_leaves:
            leaf = scene.manifest.leaf(leaf_id)
            assert scene.model.joint(leaf.hinge).id >= 0


def test_manifest_geometry_matches_the_model() -> None:
    scene = generate(3, "hard", n_plants=2, trusses_per_plant=2)
    data = scene.make_data()
    for truss in scene.manifest.trusses:
        assert 4 <= len(truss.fruit_centres) <= 8
        assert all(0.020 <= r <= 0.035 for r in truss.fruit_radii)
        for name, centre, radius in zip(
            truss.fruit_geoms, truss.fruit_centres, truss.fruit_radii, strict=True
        ):
            np.testing.assert_allclose(data.geom(name).xpos, centre, atol=1e-9)
            assert scene.model.geom(name).size[0] == pytest.approx(radius)
        axis = np.asarray(truss.cut_axis)
        assert np.linalg.norm(axis) == pytest.approx(1.0)
        zs = [c[2] for c in truss.fruit_centres]
        assert 0.85 <= min(zs) and max(zs) <= 1.45
        assert scene.model.equality(truss.weld).id >= 0


def test_fruit_colour_follows_ripeness() -> None:
    ripe = generate(0, "easy").model
    unripe = generate(0, "easy", ripe_fraction=0.0).model
    h, s, _ = colorsys.rgb_to_hsv(*ripe.geom("plant0/truss0/fruit0").rgba[:3])
    assert (h < 0.03 or h > 0.97) and s > 0.8
    h2, _, _ = colorsys.rgb_to_hsv(*unripe.geom("plant0/truss0/fruit0").rgba[:3])
    assert 0.05 < h2 < 0.3  # orange or green


def test_lifted_leaf_springs_back_and_rests_where_generated() -> None:
    scene = generate(2, "hard")
    model, data = scene.model, scene.make_data()
    hinge = scene.manifest.leaves[0].hinge
    adr = model.joint(hinge).qposadr[0]
    for _ in range(1000):
        mujoco.mj_step(model, data)
    assert abs(data.qpos[adr]) < 0.01  # rest pose under gravity = generated pose
    data.qpos[adr] = 0.8  # test set-up only: lift the leaf by hand
    for _ in range(1500):
        mujoco.mj_step(model, data)
    assert abs(data.qpos[adr]) < 0.03


def test_weld_off_detaches_the_truss() -> None:
    scene = generate(1, "easy")
    model, data = scene.model, scene.make_data()
    truss = scene.manifest.trusses[0]
    z0 = data.body(truss.id).xpos[2]
    data.eq_active[model.equality(truss.weld).id] = 0
    for _ in range(150):
        mujoco.mj_step(model, data)
    assert data.body(truss.id).xpos[2] < z0 - 0.05


def test_mixed_difficulty_and_default_scene() -> None:
    scene = default_scene()
    classes = {t.difficulty for t in scene.manifest.trusses}
    assert classes == {"easy", "moderate", "hard"}
    assert load_scene("default").xml == scene.xml


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"difficulty": "impossible"}, "Valid: ['easy', 'moderate', 'hard']"),
        ({"n_plants": 0}, "n_plants must be in 1 .. 9"),
        ({"trusses_per_plant": 4}, "trusses_per_plant must be in 1 .. 3"),
        ({"difficulty": ["easy"], "n_plants": 2}, "must hold 2 entries"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict, message: str) -> None:
    with pytest.raises(SceneError, match=message.replace("[", r"\[").replace("]", r"\]")):
        generate(0, **kwargs)


def test_unknown_scene_and_truss_are_named() -> None:
    with pytest.raises(SceneError, match="neither a named scene"):
        load_scene("nowhere.xml")
    with pytest.raises(SceneError, match="Available"):
        generate(0, "easy").manifest.truss("plant9/truss9")


def test_leaves_are_green_and_stems_darker_under_the_lighting() -> None:
    scene = generate(4, "hard")
    data = scene.make_data()
    cam = HeadCamera(scene.model, noise=False)
    rgb = cam.observe(data).rgb
    seg, _ = cam.renderer.segmentation(data)
    model = scene.model
    leaf = np.isin(seg, [g for g in range(model.ngeom) if model.geom(g).name.count("/leaflet")])
    import cv2

    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[leaf]
    assert leaf.sum() > 200
    assert np.median(hsv[:, 0]) >= 17 and np.median(hsv[:, 0]) <= 42
    assert np.percentile(hsv[:, 1], 10) > 40 and np.percentile(hsv[:, 2], 10) > 40
    stem = seg == model.geom("plant0/stem").id
    assert np.median(cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)[stem][:, 2]) < np.median(hsv[:, 2])


def test_eval_and_demo_scenes_are_unchanged() -> None:
    """The scenes the behaviour tree is tuned on stay byte for byte what they were.

    Golden: tests/golden/scene_fingerprints.json (20 seeds x easy/moderate/hard x 1 and
    3 plants, the mixed row, the default row); checked is what the generator decides
    (manifest + plant bodies and welds). ``python tests/golden/scene_fingerprints.py``
    also compares the whole MJCF, which the robot's files change too.
    """
    golden_module = _golden_module()
    golden = json.loads(golden_module.GOLDEN.read_text())
    prints = golden_module.compute()
    assert set(prints) == set(golden)
    changed = [k for k, v in prints.items() if v["plants"] != golden[k]["plants"]]
    assert not changed, (
        f"{len(changed)} eval/demo scenes changed: {changed[:10]}. If that is meant (a plant "
        "or robot parameter changed on purpose), rerun python tests/golden/scene_fingerprints.py"
        " --write and say so: the behaviour tree is tuned on these scenes"
    )


@pytest.mark.parametrize(
    ("seed", "difficulty"),
    [
        (4, "easy"),  # plant0/truss1 behind plant0/truss0's fruit at every height
        (5, "hard"),
        (0, ["easy", "moderate", "hard"] * 2),  # a hard truss's leaf over the easy one
        (2, None),
    ],
)
def test_two_trusses_per_plant_generate_through_the_fallback(
    seed: int, difficulty: str | list[str] | None
) -> None:
    """3 plants x 2 trusses where the primary procedure fails (quick: 8 attempts each).

    With the default 60 attempts, seeds 0-29 of every class: benchmarks/bench_scene.py
    --sweep.
    """
    kwargs = {"n_plants": 3, "trusses_per_plant": 2, "max_attempts": 8}
    scene = generate(seed, difficulty, **kwargs)
    manifest = scene.manifest
    assert manifest.attempts > 8  # the primary procedure alone fails here
    assert len(manifest.trusses) == 6
    for truss in manifest.trusses:
        assert in_class(truss.difficulty, truss.cut_occlusion, truss.fruit_occlusion), truss
        zs = [c[2] for c in truss.fruit_centres]
        assert 0.85 <= min(zs) and max(zs) <= 1.45
    if seed == 4:
        again = generate(seed, difficulty, **kwargs)
        assert again.xml == scene.xml and again.manifest == manifest


def test_no_layout_error_names_both_phases() -> None:
    with pytest.raises(SceneError, match="in 1 attempts, nor in 1 more with whole plants"):
        generate(4, "hard", n_plants=3, trusses_per_plant=2, max_attempts=1)
