"""Approach selection: free space, candidates ranked by manipulability, templates."""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.approach import (
    STRATEGIES,
    ApproachError,
    Corridor,
    DepthOccupancy,
    OneShotIK,
    candidate_directions,
    choose_approach,
    manipulability,
    template_bank,
)
from harvest_bt.perception import Intrinsics, Observation
from harvest_bt.scene import generate, render_observation


def _wall_obs(depth_m=0.5):
    """A camera at the origin looking along world +x at a flat wall."""
    k = Intrinsics(200.0, 200.0, 79.5, 59.5, 160, 120)
    cam = np.eye(4)
    cam[:3, :3] = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)  # cv -> world
    depth = np.full((120, 160), depth_m, dtype=np.float32)
    return Observation(np.zeros((120, 160, 3), np.uint8), depth, k, cam)


def test_corridor_through_a_seen_wall_is_blocked_and_beside_it_free():
    occ = DepthOccupancy(_wall_obs(0.5), voxel=0.01, stride=1)
    c = Corridor(length=0.25, radius=0.02, skip=0.03)
    # Target behind the wall, approach along +x: the corridor crosses the wall.
    assert occ.corridor_hits(np.array([0.6, 0, 0]), np.array([1.0, 0, 0]), c) > 0
    # Target in front of the wall: the corridor lies in seen free space.
    assert occ.corridor_hits(np.array([0.4, 0, 0]), np.array([1.0, 0, 0]), c) == 0


def test_corridor_rejects_bad_shape():
    with pytest.raises(ApproachError, match="skip < length"):
        Corridor(length=0.1, skip=0.2)


def test_candidates_are_15_degree_steps_facing_the_plant():
    dirs = candidate_directions(np.array([0.0, 0, 1]), 15.0, 0.2)
    angles = [a for a, _ in dirs]
    assert angles == [float(a) for a in range(-75, 76, 15)]
    assert all(d[0] >= 0.2 and abs(np.linalg.norm(d) - 1) < 1e-12 for _, d in dirs)


def test_template_bank_has_8_directions_on_the_facing_hemisphere():
    bank = template_bank(45.0)
    assert len(bank) == 8
    for _, side, d in bank:
        assert d[0] > 0 and abs(side[0]) < 1e-12
        assert np.degrees(np.arccos(d[0])) == pytest.approx(45.0)


def test_normal_needs_no_model_and_unknown_strategy_names_the_valid_ones():
    c = choose_approach("normal", None, (0.4, 0.0, 1.2))
    assert c.direction == (1.0, 0.0, 0.0) and c.orientation is None
    with pytest.raises(ApproachError, match=r"valid: \['normal', 'candidates', 'templates'\]"):
        choose_approach("sideways", None, (0.4, 0.0, 1.2))
    with pytest.raises(ApproachError, match="needs"):
        choose_approach("candidates", None, (0.4, 0.0, 1.2))
    assert STRATEGIES == ("normal", "candidates", "templates")


@pytest.fixture(scope="module")
def hard():
    scene = generate(0, "hard")
    data = scene.make_data()
    obs = render_observation(scene.model, data, noise=True, rng=np.random.default_rng(0))
    return scene, data, obs, np.array(scene.manifest.trusses[0].cut_point)


def test_a_leaf_blocks_the_normal_approach_and_a_free_candidate_is_found(hard):
    scene, data, obs, cut = hard
    occ = DepthOccupancy(obs)
    assert occ.corridor_hits(cut, np.array([1.0, 0, 0]), Corridor()) > 0
    choice = choose_approach("candidates", obs, cut, arm="left", model=scene.model, data=data)
    ev = choice.evidence["candidates"]
    assert ev["free"] >= 1 and ev["feasible"] >= 1
    assert "fallback" not in choice.evidence
    best = ev["candidates"][ev["best"]]
    assert best["free"] and best["reached"]
    assert np.allclose(best["direction"], choice.direction, atol=1e-4)
    # The chosen candidate beats every rejected one that the IK solved.
    others = [
        c["manipulability"]
        for i, c in enumerate(ev["candidates"])
        if i != ev["best"] and c["manipulability"] is not None
    ]
    assert others and best["manipulability"] > max(others)
    # The normal (0 deg) candidate was rejected for its blocked corridor.
    normal = next(c for c in ev["candidates"] if c["angle_deg"] == 0.0)
    assert not normal["free"]


def test_templates_choose_opposite_the_leaf_or_fall_back(hard):
    scene, data, obs, cut = hard
    choice = choose_approach("templates", obs, cut, arm="left", model=scene.model, data=data)
    t = choice.evidence["templates"]
    assert t["leaf_px"] >= 150 and t["occlusion_side"] is not None
    side = np.array(t["occlusion_side"])
    first = {n: s for n, s, _ in template_bank()}[t["tried"][0]]
    assert first @ side == pytest.approx(max(s @ side for _, s, _ in template_bank()))
    if "chosen" in t:
        assert choice.strategy == "templates"
        dirs = {n: d for n, _, d in template_bank()}
        assert np.allclose(choice.direction, dirs[t["chosen"]])
    else:
        assert choice.evidence["fallback"] in ("candidates", "normal")
    assert choice.orientation is not None and abs(np.linalg.norm(choice.orientation) - 1) < 1e-9


def test_manipulability_is_abs_det_of_the_square_jacobian(hard):
    import mujoco

    scene, data, _, cut = hard
    m = manipulability(scene.model, data, "left")
    jp, jr = np.zeros((3, scene.model.nv)), np.zeros((3, scene.model.nv))
    mujoco.mj_jacSite(scene.model, data, jp, jr, scene.model.site("left/tcp").id)
    joints = ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
    cols = [scene.model.joint(f"left/{j}").dofadr[0] for j in joints]
    assert m == pytest.approx(abs(np.linalg.det(np.vstack([jp, jr])[:, cols])), rel=1e-6)
    r = OneShotIK(scene.model, "left").solve(data.qpos, cut, np.array([0.26, 0.97, 0.0]))
    assert r.position_error < 0.005 or not r.reached
