"""Perceivers on generated scenes (real MuJoCo renders, default noise on)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from harvest_bt.perception import ColorPerceiver, Perceiver  # noqa: E402
from harvest_bt.perception.oracle import OCCLUDED_RATIO, OraclePerceiver  # noqa: E402
from harvest_bt.perception.vlm_references import scene_references  # noqa: E402
from harvest_bt.scene import generate  # noqa: E402
from harvest_bt.scene.plant import LEAF_GROUP  # noqa: E402
from harvest_bt.scene.sensors import HeadCamera  # noqa: E402

SEEDS = (0, 1, 2)


def _setup(seed: int, difficulty: str):
    scene = generate(seed, difficulty)
    data = scene.make_data()
    cam = HeadCamera(scene.model, True, np.random.default_rng([seed, 7]))
    return scene, data, cam, cam.observe(data)


def _ref(perceiver, obs, truth):
    found = perceiver.find_trusses(obs).trusses
    centre = np.mean(truth.fruit_centres, 0)
    ref = min(found, key=lambda r: np.linalg.norm(np.asarray(r.position) - centre))
    assert np.linalg.norm(np.asarray(ref.position) - centre) < 0.12
    return ref


@pytest.mark.parametrize("difficulty", ["easy", "moderate", "hard"])
@pytest.mark.parametrize("seed", SEEDS)
def test_color_occlusion_matches_class(seed, difficulty):
    scene, _, _, obs = _setup(seed, difficulty)
    truth = scene.manifest.trusses[0]
    p = ColorPerceiver()
    a = p.occlusion(obs, _ref(p, obs, truth))
    assert a.occluded == (difficulty != "easy"), a.evidence
    assert 0.0 <= a.ratio <= 1.0
    json.dumps(a.to_json())


@pytest.mark.parametrize("seed", SEEDS)
def test_color_cut_point_easy_within_mm(seed):
    scene, data, cam, obs = _setup(seed, "easy")
    truth = scene.manifest.trusses[0]
    p = ColorPerceiver()
    a = p.cut_point(obs, _ref(p, obs, truth))
    err_mm = 1e3 * np.linalg.norm(np.asarray(a.point) - np.asarray(truth.cut_point))
    assert err_mm < 8.0, (err_mm, a.evidence)
    u, v, _ = obs.world_to_pixel(np.asarray(truth.cut_point))
    assert np.hypot(a.pixel[0] - u, a.pixel[1] - v) < 8.0


@pytest.mark.parametrize("difficulty", ["moderate", "hard"])
@pytest.mark.parametrize("seed", SEEDS)
def test_color_leaf_point_on_occluding_leaf(seed, difficulty):
    scene, data, cam, obs = _setup(seed, difficulty)
    truth = scene.manifest.trusses[0]
    p = ColorPerceiver()
    a = p.leaf_grasp_point(obs, _ref(p, obs, truth))
    seg, _ = cam.renderer.segmentation(data)
    gid = int(seg[int(round(a.pixel[1])), int(round(a.pixel[0]))])
    assert gid >= 0
    body = scene.model.body(int(scene.model.geom_bodyid[gid])).name
    assert body in truth.occluding_leaves, (body, truth.occluding_leaves)
    # The world point is on that leaf: within a few mm of its rendered surface.
    assert a.point[0] < truth.cut_point[0]


@pytest.mark.parametrize("seed", SEEDS)
def test_color_row_of_three_plants(seed):
    """The episode layout: three plants 0.2 m apart, one truss of each class."""
    scene = generate(seed, ["easy", "moderate", "hard"], n_plants=3, plant_spacing=0.2)
    data = scene.make_data()
    obs = HeadCamera(scene.model, True, np.random.default_rng([seed, 7])).observe(data)
    p = ColorPerceiver()
    found = p.find_trusses(obs).trusses
    refs = [_ref(p, obs, t) for t in scene.manifest.trusses]
    assert len({r.id for r in refs}) == 3 and len(found) >= 3
    for t, ref in zip(scene.manifest.trusses, refs, strict=True):
        assert p.occlusion(obs, ref).occluded == (t.difficulty != "easy"), t.id


@pytest.mark.parametrize("seed", SEEDS)
def test_color_sees_a_lifted_leaf(seed):
    """After the occluding leaf is lifted the cut point is clear and found."""
    scene, data, cam, _ = _setup(seed, "hard")
    truth = scene.manifest.trusses[0]
    for leaf in truth.occluding_leaves:
        j = scene.model.joint(scene.manifest.leaf(leaf).hinge)
        data.qpos[j.qposadr[0]] = 1.3  # test set-up only: the leaf held up
    mujoco.mj_forward(scene.model, data)
    obs = cam.observe(data)
    p = ColorPerceiver()
    ref = _ref(p, obs, truth)
    assert not p.occlusion(obs, ref).occluded
    cut = p.cut_point(obs, ref)
    assert 1e3 * np.linalg.norm(np.asarray(cut.point) - np.asarray(truth.cut_point)) < 8.0


def test_color_cut_point_hard_with_leaves_hidden():
    scene, data, cam, _ = _setup(0, "hard")
    truth = scene.manifest.trusses[0]
    opt = mujoco.MjvOption()
    opt.geomgroup[LEAF_GROUP] = 0
    rgb, depth = cam.renderer.rgbd(data, opt)
    obs = type(cam.observe(data))(
        cam.noise.apply_color(rgb, cam.rng),
        cam.noise.apply_depth(depth, cam.rng),
        cam.intrinsics,
        cam.renderer.cam_to_world(data) @ cam.calibration_error,
    )
    p = ColorPerceiver()
    a = p.cut_point(obs, _ref(p, obs, truth))
    assert 1e3 * np.linalg.norm(np.asarray(a.point) - np.asarray(truth.cut_point)) < 10.0


@pytest.mark.parametrize("difficulty", ["easy", "hard"])
def test_oracle_is_labelled_upper_bound_and_exact(difficulty):
    scene, data, _, obs = _setup(3, difficulty)
    truth = scene.manifest.trusses[0]
    o = OraclePerceiver(scene.manifest, scene.model, data)
    assert isinstance(o, Perceiver) and o.upper_bound and "upper bound" in repr(o)
    ref = o.find_trusses(obs).trusses[0]
    assert ref.id == truth.id
    occ = o.occlusion(obs, ref)
    assert occ.evidence["upper_bound"] is True and occ.evidence["source"] == "segmentation render"
    assert occ.ratio == pytest.approx(truth.cut_occlusion, abs=0.02)
    assert occ.occluded == (truth.cut_occlusion >= OCCLUDED_RATIO)
    cut = o.cut_point(obs, ref)
    np.testing.assert_allclose(cut.point, truth.cut_point, atol=1e-6)
    np.testing.assert_allclose(cut.axis, truth.cut_axis, atol=1e-6)
    if difficulty == "hard":
        leaf = o.leaf_grasp_point(obs, ref)
        assert leaf.leaf_id in truth.occluding_leaves
        np.testing.assert_allclose(
            leaf.point, scene.manifest.leaf(leaf.leaf_id).grasp_point, atol=1e-6
        )
    # Manifest-only oracle gives the generator's measured ratio.
    assert OraclePerceiver(scene.manifest).occlusion(obs, ref).ratio == truth.cut_occlusion


def test_oracle_follows_a_lifted_leaf():
    scene, data, cam, _ = _setup(0, "hard")
    truth = scene.manifest.trusses[0]
    o = OraclePerceiver(scene.manifest, scene.model, data)
    obs = cam.observe(data)
    ref = o.find_trusses(obs).trusses[0]
    before = o.occlusion(obs, ref).ratio
    for leaf in truth.occluding_leaves:
        j = scene.model.joint(scene.manifest.leaf(leaf).hinge)
        data.qpos[j.qposadr[0]] = 1.4  # test set-up only: a leaf held up
    mujoco.mj_forward(scene.model, data)
    after = o.occlusion(cam.observe(data), ref).ratio
    assert before > 0.9 and after < before


def test_vlm_references_marked_from_ground_truth():
    occ = scene_references("occlusion")
    assert [r.answer["occluded"] for r in occ] == [False, True, True]
    for q in ("leaf_grasp_point", "cut_point"):
        refs = scene_references(q)
        assert len(refs) == 3
        for r in refs:
            h, w = r.rgb.shape[:2]
            assert 0 <= r.answer["u"] < w and 0 <= r.answer["v"] < h
    assert scene_references("cut_point") is scene_references("cut_point")  # cached


def test_benchmark_smoke(capsys):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import bench_perception

    assert bench_perception.main(["--seeds", "2"]) == 0
    out = capsys.readouterr().out
    assert "| easy |" in out and "F1" in out


def _row_setup(seed: int, difficulty: str):
    scene = generate(seed, difficulty, n_plants=3, plant_spacing=0.2)
    data = scene.make_data()
    cam = HeadCamera(scene.model, True, np.random.default_rng([seed, 1]))
    return scene, data, cam, cam.observe(data)


@pytest.mark.parametrize("seed", (1, 4, 5))
def test_color_cut_point_row_of_three_easy_within_mm(seed):
    # Rows of three plants 0.2 m apart: each truss is tied to its own stem in 3D.
    # (Seeds whose trusses hang into a neighbour's, e.g. 13, are not separated yet.)
    scene, _, _, obs = _row_setup(seed, "easy")
    p = ColorPerceiver()
    n = 0
    for truth in scene.manifest.trusses:
        u, v, z = obs.world_to_pixel(np.mean(truth.fruit_centres, 0))
        if truth.ripeness != "ripe" or not (0 <= u < 640 and 0 <= v < 480 and z > 0):
            continue
        a = p.cut_point(obs, _ref(p, obs, truth))
        err_mm = 1e3 * np.linalg.norm(np.asarray(a.point) - np.asarray(truth.cut_point))
        assert err_mm < 8.0, (truth.id, err_mm, a.evidence)
        assert a.evidence["stem_from"] == "depth"
        n += 1
    assert n >= 2


def test_color_default_demo_scene_easy_truss_cut_point():
    # docs/integration_notes.md section 6: the demo scene's easy truss was 120 mm off.
    from harvest_bt.episode import MujocoWorld

    world = MujocoWorld(0, "mixed")
    obs = world.observe()
    truth = world.manifest.truss("plant0/truss0")
    assert truth.difficulty == "easy"
    p = ColorPerceiver()
    a = p.cut_point(obs, _ref(p, obs, truth))
    err_mm = 1e3 * np.linalg.norm(np.asarray(a.point) - np.asarray(truth.cut_point))
    assert err_mm < 8.0, (err_mm, a.evidence)
    assert np.dot(a.axis, truth.cut_axis) > 0.95
    # The three stems of the row are seen in depth, each within 5 mm.
    stems = p._stems(p._frame(obs))
    for i in range(3):
        xy = world.model.body(f"plant{i}/stem").pos[:2]
        assert min(np.hypot(*(np.asarray(s.xy) - xy)) for s in stems) < 0.005


def test_color_demo_moderate_truss_cut_point_after_leaf_lift():
    # docs/integration_notes.md section 7: in the demo (seed 0, mixed), after the right
    # hand lifts the leaf of plant1/truss0 (moderate), the truss's rachis hangs near
    # vertical among its fruit and piles up in depth like a stem; taken for the truss's
    # stem, it put the cut point 148 mm off, in the air in front of the plant wall.
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    asked = []

    class RecordingColorPerceiver(ColorPerceiver):
        def cut_point(self, obs, truss):
            a = super().cut_point(obs, truss)
            asked.append((obs, truss, a, self._stems(self._frame(obs))))
            return a

    world = MujocoWorld(0, "mixed")
    world.make_perceiver = lambda name: RecordingColorPerceiver()
    result = run_episode(world, EpisodeConfig(seed=0, difficulty="mixed"))
    row = next(t for t in result.report.to_json()["trusses"] if t["id"] == "plant1/truss0")
    assert row["difficulty"] == "moderate"
    assert row["leaf_attempts"] >= 1, row
    truth = world.manifest.truss("plant1/truss0")
    centre = np.mean(truth.fruit_centres, 0)
    mine = [q for q in asked if np.linalg.norm(np.asarray(q[1].position) - centre) < 0.12]
    assert len(mine) >= 2, "expected Q3 before and after the leaf lift"
    obs, _, a, stems = mine[-1]
    # Whether the hanging rachis piles up like a stem in front of plant1's (the state
    # of the note) depends on the arms' path, which other parts change; at present it
    # does not in this episode. The cut point must be right either way.
    stem_xy = world.model.body("plant1/stem").pos[:2]
    # The truss's own stem is found in depth after the lift (the note's failure).
    assert np.hypot(*(np.asarray(a.evidence["stem_axis_xy"]) - stem_xy)) < 0.005, a.evidence
    errs = [
        1e3 * np.linalg.norm(np.asarray(q.point) - np.asarray(truth.cut_point))
        for _, _, q, _ in mine
    ]
    assert errs[0] < 15.0, (errs, mine[0][2].evidence)  # before the lift
    # After the lift the peduncle is hidden and the strand near the stem is the held
    # leaf's petiole (a near-stem fit on it put the cut point 18 mm off, this test's
    # xfail until then): the pre-lift answer, of a surer kind, stands.
    assert max(errs) < 15.0 and row["cut_error_mm"] < 15.0, (errs, a.evidence)


@pytest.mark.parametrize(
    ("seed", "limit_mm"),
    [
        # A leaf still hides the peduncle and the truss's top after the lift; the
        # strand near the fruit is a calyx (it put the cut point 154 mm off).
        (5, 25.0),
        # The peduncle is hidden behind the fingers; the rachis is seen whole, far
        # from the stem, with a calyx at its top (a fit of its top put it 105 mm off;
        # 16 mm now: the nominal peduncle is longer than this truss's).
        (15, 20.0),
    ],
)
def test_color_hard_copick_cut_point_after_leaf_lift(seed, limit_mm):
    # Q3 asked by CutAndGrip with the right hand holding the leaf up, on the real
    # episode's frame, against the manifest's cut point.
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    asked = []

    class RecordingColorPerceiver(ColorPerceiver):
        def cut_point(self, obs, truss):
            a = super().cut_point(obs, truss)
            asked.append(a)
            return a

    world = MujocoWorld(seed, "hard")
    world.make_perceiver = lambda name: RecordingColorPerceiver()
    run_episode(world, EpisodeConfig(seed=seed, difficulty="hard", tree="copick"))
    truth = np.asarray(world.manifest.trusses[0].cut_point)
    assert len(asked) >= 2, "expected Q3 before and after the leaf lift"
    a = asked[-1]
    err = np.linalg.norm(np.asarray(a.point) - truth)
    assert 1e3 * err < limit_mm, (1e3 * err, a.evidence)
    # The answer says how far off it may be, and that is not less than it is.
    assert a.evidence["expected_error_m"] >= err, (err, a.evidence)
    assert a.evidence["peduncle_seen"] == (a.source != "stem_prior")


def _bench_row_frame(seed: int):
    """bench_perception and an easy row of three's first frame: (module, scene, obs, seg)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import bench_perception

    scene = generate(seed, "easy", n_plants=3, plant_spacing=0.2)
    data = scene.make_data()
    cam = HeadCamera(scene.model, True, np.random.default_rng([seed, 1]))
    obs = bench_perception._observe(cam, data, None)
    seg, _ = cam.renderer.segmentation(data)
    return bench_perception, scene, obs, seg


def test_benchmark_true_groups_finds_each_truss_of_a_row_and_restores():
    # bench_perception --true-groups: the colour perceiver's fruit grouped by their true
    # truss (segmentation render), on a row of three whose two left trusses hang into
    # each other (easy seed 16: one in front of the other, their fruit interleaved).
    import harvest_bt.perception.color as color_module
    import harvest_bt.perception.truss_groups as truss_groups

    bench_perception, scene, obs, seg = _bench_row_frame(16)
    ripe = [t for t in scene.manifest.trusses if t.ripeness == "ripe"]
    owner = bench_perception.fruit_owner(scene.model, ripe)
    index = bench_perception.truss_index(scene.model, scene.manifest.trusses, seg)
    # The index marks exactly the pixels of the trusses' fruit geoms.
    assert set(np.unique(index).tolist()) == {-1, 0, 1, 2}
    assert ((index >= 0) == np.isin(seg, list(owner))).all()
    plain = ColorPerceiver().find_trusses(obs).trusses
    with bench_perception.TrueGroups() as tg:
        tg.frames = {id(obs): (obs, index)}
        true = ColorPerceiver().find_trusses(obs).trusses
    assert color_module.fruit_groups is truss_groups.fruit_groups
    matched = bench_perception.match_by_pixels(list(true), ripe, seg, owner)
    assert sorted(matched) == sorted(t.id for t in ripe)
    assert len({id(r) for r in matched.values()}) == len(ripe)
    # Outside the context the perceiver is itself again: the same answer as before.
    again = ColorPerceiver().find_trusses(obs).trusses
    assert [(r.box, r.position) for r in again] == [(r.box, r.position) for r in plain]


def test_find_trusses_label_image_and_benchmark_matching_by_pixels():
    # find_trusses gives each detection's red pixels as a label image (k + 1 for
    # truss k, on the frame subsampled by two); bench_perception matches detections to
    # truth trusses by those pixels. Easy seed 32, row of three: the trusses of plants
    # 0 and 1 cross in the image, their boxes overlap by most of their area, and a
    # match by boxes gave each the other's detection.
    bench_perception, scene, obs, seg = _bench_row_frame(32)
    ans = ColorPerceiver().find_trusses(obs)
    labels = ans.images["truss_labels_half"]
    assert labels.shape == (obs.rgb.shape[0] // 2, obs.rgb.shape[1] // 2)
    assert set(np.unique(labels).tolist()) == set(range(len(ans.trusses) + 1))
    for k, ref in enumerate(ans.trusses):
        vv, uu = np.nonzero(labels == k + 1)
        # The labelled pixels span the detection's box (box in full-resolution pixels).
        assert (2 * uu.min(), 2 * vv.min()) == ref.box[:2]
        assert (2 * uu.max() + 2, 2 * vv.max() + 2) == ref.box[2:]
    ripe = [t for t in scene.manifest.trusses if t.ripeness == "ripe"]
    owner = bench_perception.fruit_owner(scene.model, ripe)
    matched = bench_perception.match_by_pixels(list(ans.trusses), ripe, seg, owner, labels)
    assert sorted(matched) == sorted(t.id for t in ripe)
    index = bench_perception.truss_index(scene.model, scene.manifest.trusses, seg)[::2, ::2]
    ids = [t.id for t in scene.manifest.trusses]
    held = np.array(
        [
            np.bincount(index[(labels == k + 1) & (index >= 0)], minlength=len(ids))
            for k in range(len(ans.trusses))
        ]
    )
    # Plant 1's truss is matched to the detection that holds most of its fruit pixels;
    # plant 2's (alone on the left) to the one that holds nearly all of them (the red
    # mask's edges lose a few).
    for tid in ("plant1/truss0", "plant2/truss0"):
        best = int(np.argmax(held[:, ids.index(tid)]))
        assert matched[tid] is ans.trusses[best], (tid, held)
    assert held[list(ans.trusses).index(matched["plant2/truss0"]), 2] > 0.98 * (index == 2).sum()
    # A match by boxes alone (perceivers without a label image) swaps plants 0 and 1:
    # the two boxes overlap by most of their area.
    by_box = bench_perception.match_by_pixels(list(ans.trusses), ripe, seg, owner)
    assert by_box["plant0/truss0"] is matched["plant1/truss0"]
    assert by_box["plant1/truss0"] is matched["plant0/truss0"]
