"""The IK keeps the arms off the fruit of hanging trusses (a truss welded to its stem
crushes under a leaning arm): the hand's arm off every truss, the cutter's arm off the
truss it cuts and its wrist and tool off the other plants' trusses; which pairs it
watches, that a cut truss's fruit leave the list, that the hand sent into a truss stops
at its fruit instead of pressing it, and a colour episode whose cut no longer leans on
its truss.
"""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.episode import CRUSH_FORCE_N
from harvest_bt.scene import generate
from primitives.executor import Executor
from primitives.executor.ik import (
    FRUIT_CLEAR_ARMS,
    FRUIT_CLEAR_WRIST_ARMS,
    FRUIT_CLEARANCE_M,
    TARGET_FRUIT_ARMS,
    fruit_geoms,
)


@pytest.fixture(scope="module")
def scene():
    return generate(0, "easy")


def _part(model, g: int) -> str:
    return model.body(model.geom_bodyid[g]).name.split("/", 1)[1]


def test_the_hand_arm_is_watched_against_every_fruit(scene):
    model = scene.model
    ex = Executor(model, scene.make_data())
    fruit = fruit_geoms(model)
    assert len(fruit) >= 4  # 4-8 fruit per truss
    names = [model.geom(g).name for g in fruit]
    assert all(n.split("/")[-1].startswith("fruit") or n.endswith("/rachis") for n in names)
    assert any(n.endswith("/rachis") for n in names)
    assert FRUIT_CLEAR_ARMS == ("right",)
    pairs = set(ex.ik.pair_groups["arm_fruit"])
    for arm in ("left", "right"):
        for g in ex.ik.arms[arm].geoms:
            watched = arm in FRUIT_CLEAR_ARMS
            for f in fruit:
                assert ((min(g, f), max(g, f)) in pairs) == watched, (arm, _part(model, g))
    assert ex.ik.min_distances["arm_fruit"] == FRUIT_CLEARANCE_M > 0


def test_a_cut_truss_s_fruit_are_no_longer_watched(scene):
    model = scene.model
    ex = Executor(model, scene.make_data())
    truss = model.body(scene.manifest.trusses[0].id).id
    own = set(np.flatnonzero(model.geom_bodyid == truss).tolist())
    assert own & set(fruit_geoms(model))
    before = len(ex.ik.pairs)
    ex.detach_truss(truss)
    assert len(ex.ik.pairs) < before
    assert not [p for p in ex.ik.pairs if own & {p[0], p[1]}]
    assert not [p for p in ex.ik.pair_groups["arm_fruit"] if own & set(p)]
    for arm in ("left", "right"):
        assert not [p for p in ex.arm_pairs[arm] if own & {p[0], p[1]}]
    # The limit the IK solves with is the rebuilt one.
    assert ex.ik.collision_limit in ex.ik.limits
    assert not own & set(np.ravel(ex.ik.collision_limit._pairs).tolist())


def test_the_hand_sent_through_a_truss_stops_at_its_fruit(scene):
    """The right hand sent to the middle of the truss's fruit ends short of it, and
    the force it keeps on the fruit stays under the crush force (before the fruit
    pairs the same reach leaned on the fruit with 840 N)."""
    model, data = scene.model, scene.make_data()
    ex = Executor(model, data)
    truth = scene.manifest.trusses[0]
    centre = np.mean(np.asarray(truth.fruit_centres), axis=0)
    h = ex.submit({"arm": "right", "action": "move", "target": centre.tolist()})
    for _ in range(1500):
        if ex.poll(h).done:
            break
        ex.step()
    result = ex.poll(h)
    assert result.done and not result.ok, result
    assert result.final_error_mm > 10.0
    assert ex.fruit_press.peak(model.body(truth.id).id) < CRUSH_FORCE_N


def _cutter_watched(model, ex) -> set[int]:
    """Geoms of the cutter's arm watched against its target's fruit (all of them)."""
    return {int(g) for g in ex.ik.arms["left"].geoms}


def test_the_cutter_arm_is_watched_against_its_target_truss_only():
    """From a cut on, the cutter's arm keeps off the fruit of the truss it cuts (not its
    neighbours'): the pairs come with watch_cut_target and go at home or the cut."""
    from harvest_bt.scene import default_scene

    scene = default_scene(0)
    model = scene.model
    ex = Executor(model, scene.make_data())
    assert TARGET_FRUIT_ARMS == ("left",)
    assert ex.ik.pair_groups["arm_target_fruit"] == []
    fruit = set(fruit_geoms(model))
    target, other = (model.body(t.id).id for t in scene.manifest.trusses[:2])
    own = {int(g) for g in np.flatnonzero(model.geom_bodyid == target)} & fruit
    ex.watch_cut_target(target)
    pairs = set(ex.ik.pair_groups["arm_target_fruit"])
    expected = {(min(g, f), max(g, f)) for g in _cutter_watched(model, ex) for f in own}
    assert pairs == expected and len(pairs) >= 4 * 4
    assert pairs <= {(a, b) for a, b, _ in ex.ik.pairs}
    assert all(p in {tuple(q) for q in ex.ik.collision_limit._pairs.tolist()} for p in pairs)
    assert {p[:2] for p in ex.arm_pairs["left"]} >= pairs
    neighbour = {int(g) for g in np.flatnonzero(model.geom_bodyid == other)}
    assert not [p for p in pairs if neighbour & set(p)]
    # Home again (or another target): the pairs go; its wrist and tool stay watched.
    ex.watch_cut_target(None)
    assert ex.ik.pair_groups["arm_target_fruit"] == []
    upper = {g for g in _cutter_watched(model, ex) if not _in_wrist(model, g)}
    assert not [p for p in ex.ik.pairs if own & {p[0], p[1]} and set(p) & upper]
    # The truss cut: its fruit are no candidates any more.
    ex.watch_cut_target(target)
    ex.detach_truss(target)
    assert ex.ik.pair_groups["arm_target_fruit"] == []
    ex.watch_cut_target(target)
    assert ex.ik.pair_groups["arm_target_fruit"] == []


def _in_wrist(model, g: int) -> bool:
    """Whether geom ``g`` is on an arm's wrist or tool (wrist links, housing, claws...)."""
    return not _part(model, g).startswith(("mount", "shoulder", "upper_arm", "forearm"))


def test_the_cutter_wrist_keeps_off_the_other_plants_trusses():
    """The cutter's wrist and tool (not its upper arm and forearm) are watched against
    every truss's fruit; while it cuts, the trusses of the plant it cuts on are spared
    (its wrist passes a sibling's fruit on the way to a lower truss's peduncle), the
    other plants' stay watched, and all come back when it is home."""
    from harvest_bt.scene import default_scene

    scene = default_scene(0)
    model = scene.model
    ex = Executor(model, scene.make_data())
    assert FRUIT_CLEAR_WRIST_ARMS == ("left",)
    fruit = set(fruit_geoms(model))
    left = [int(g) for g in ex.ik.arms["left"].geoms]
    wrist = {g for g in left if _in_wrist(model, g)}
    assert {_part(model, g) for g in wrist} >= {
        "wrist_1_link",
        "wrist_2_link",
        "cutter",
        "claw_a_link",
        "claw_b_link",
    }
    everything = {(min(g, f), max(g, f)) for g in wrist for f in fruit}
    assert set(ex.ik.pair_groups["wrist_fruit"]) == everything
    assert ex.ik.min_distances["wrist_fruit"] == FRUIT_CLEARANCE_M
    truss = {t.id: model.body(t.id).id for t in scene.manifest.trusses}
    target = truss["plant2/truss1"]
    plant = {b for n, b in truss.items() if n.startswith("plant2/")}
    assert len(plant) == 2  # a sibling on the target's plant

    def geoms(bodies):
        return {int(g) for g in np.flatnonzero(np.isin(model.geom_bodyid, list(bodies)))}

    spared, others = geoms(plant) & fruit, geoms(set(truss.values()) - plant) & fruit
    ex.watch_cut_target(target)
    watched = set(ex.ik.pair_groups["wrist_fruit"])
    assert not [p for p in watched if spared & set(p)]
    assert watched == {p for p in everything if others & set(p)}
    limit_pairs = {tuple(q) for q in ex.ik.collision_limit._pairs.tolist()}
    assert watched <= limit_pairs
    # the target's own fruit: kept off by the whole arm's target pairs
    own = geoms({target}) & fruit
    assert {(min(g, f), max(g, f)) for g in left for f in own} <= limit_pairs
    ex.watch_cut_target(None)
    assert set(ex.ik.pair_groups["wrist_fruit"]) == everything
    assert everything <= {(a, b) for a, b, _ in ex.ik.pairs}
    # A cut truss's fruit leave the wrist's pairs for good.
    ex.detach_truss(target, carrier="left")
    ex.watch_cut_target(truss["plant0/truss0"])
    ex.watch_cut_target(None)
    assert not [p for p in ex.ik.pair_groups["wrist_fruit"] if own & set(p)]


def test_a_colour_episode_harvests_without_leaning_on_the_truss():
    """Easy seed 6 with the colour perceiver: the cutter's arm kept off the truss it
    cuts, the truss is harvested with its fruit under the crush force (369 N with the
    cutter's arm unwatched, from its wrist and housing on the cut's approach)."""
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    world = MujocoWorld(6, "easy")
    res = run_episode(world, EpisodeConfig(seed=6, difficulty="easy", max_sim_time_s=40.0))
    (row,) = res.report.to_json()["trusses"]
    assert row["outcome"] == "harvested", row
    assert 0.0 <= row["fruit_force_n"] < CRUSH_FORCE_N and not row["fruit_crushed"], row


def test_a_carried_truss_stays_watched_against_the_hand_and_its_own_arm():
    """Cut with the cutter as its carrier, the truss's fruit leave the cutter's target
    pairs but stay watched against the hand; held, they are kept off the cutter's own
    upper arm and forearm and off the fruit still hanging, their rows moving with the
    cutter's body; let go, every pair of theirs goes."""
    from harvest_bt.scene import default_scene
    from primitives.executor.ik import HELD_CLEAR_LINKS

    scene = default_scene(0)
    model = scene.model
    ex = Executor(model, scene.make_data())
    fruit = set(fruit_geoms(model))
    target, other = (model.body(t.id).id for t in scene.manifest.trusses[:2])
    own = {int(g) for g in np.flatnonzero(model.geom_bodyid == target)} & fruit
    neighbour = {int(g) for g in np.flatnonzero(model.geom_bodyid == other)} & fruit
    left = set(ex.ik.arms["left"].geoms)
    right = set(ex.ik.arms["right"].geoms)
    hand_pairs = {p for p in ex.ik.pair_groups["arm_fruit"] if own & set(p)}
    assert hand_pairs and all(set(p) & right for p in hand_pairs)
    ex.watch_cut_target(target)
    ex.detach_truss(target, carrier="left")
    kept = {(a, b) for a, b, _ in ex.ik.pairs}
    assert hand_pairs <= kept
    assert not [p for p in kept if own & set(p) and left & set(p)]
    ex.holds.attach("left", target)
    ex.watch_held("left", target)
    links = {
        g
        for g in left
        if model.body(model.geom_bodyid[g]).name in {f"left/{n}" for n in HELD_CLEAR_LINKS}
    }
    assert links
    held_self = set(ex.ik.pair_groups["held_self"])
    assert held_self == {(min(f, g), max(f, g)) for f in own for g in links}
    held_fruit = set(ex.ik.pair_groups["held_fruit"])
    assert neighbour and {(min(f, g), max(f, g)) for f in own for g in neighbour} <= held_fruit
    assert not [p for p in held_fruit if set(p) <= own]
    limit = ex.ik.collision_limit
    assert {tuple(p) for p in limit._pairs.tolist()} >= held_self | held_fruit | hand_pairs
    cutter = ex.holds.tool_bodies["left"]
    assert all(limit._bodies[g] == cutter for g in own)
    # The carried pairs count as the cutter's (its reach's diagnosis sees them).
    assert {p[:2] for p in ex.arm_pairs["left"]} >= held_fruit
    # Let go (placed): no pair of the truss is left, its rows its own body's again.
    ex.holds.detach("left")
    ex.unwatch_body(target)
    assert not [p for p in ex.ik.pairs if own & {p[0], p[1]}]
    assert ex.ik.pair_groups["held_self"] == ex.ik.pair_groups["held_fruit"] == []
    assert all(ex.ik.collision_limit._bodies[g] == target for g in own)


def test_the_carried_truss_s_rows_move_with_the_cutter():
    """A carried fruit's collision row moves with the cutter's joints (the claws carry
    it; its own body's joints are frozen in the IK): its distance to the hand, changed
    by a small turn of each cutter joint with the truss carried along, is what the row
    predicts (finite difference, to 2 %)."""
    import mujoco

    scene = generate(0, "easy")
    model, data = scene.model, scene.make_data()
    ex = Executor(model, data)
    truss = model.body(scene.manifest.trusses[0].id).id
    ex.detach_truss(truss, carrier="left")
    ex.holds.attach("left", truss)
    ex.watch_held("left", truss)
    limit = ex.ik.collision_limit
    cutter = ex.holds.tool_bodies["left"]
    right = set(ex.ik.arms["right"].geoms)
    own = set(np.flatnonzero(model.geom_bodyid == truss).tolist())
    f, finger = next(
        (a, b) if a in own else (b, a)
        for a, b in limit._pairs.tolist()
        if {a, b} & own and {a, b} & right
    )
    (jnt,) = [j for j in range(model.njnt) if model.jnt_bodyid[j] == truss]
    adr = model.jnt_qposadr[jnt]
    mujoco.mj_kinematics(model, data)
    # The truss's pose in the cutter's frame (what the hold weld keeps).
    rel_pos = data.xmat[cutter].reshape(3, 3).T @ (data.xpos[truss] - data.xpos[cutter])
    rel_mat = data.xmat[cutter].reshape(3, 3).T @ data.xmat[truss].reshape(3, 3)
    fromto = np.empty(6)
    d0 = mujoco.mj_geomDistance(model, data, f, finger, 5.0, fromto)
    p_fruit, p_finger = fromto[:3].copy(), fromto[3:].copy()
    n = (p_finger - p_fruit) / np.linalg.norm(p_finger - p_fruit)
    jac = np.empty((3, model.nv))
    mujoco.mj_jac(model, data, jac, None, p_fruit, limit._bodies[f])
    assert limit._bodies[f] == cutter
    q0 = data.qpos.copy()
    eps = 1e-5
    for k, dof in enumerate(ex.ik.arms["left"].dofadr):
        predicted = -float(n @ jac[:, dof]) * eps
        data.qpos[:] = q0
        data.qpos[ex.ik.arms["left"].qadr[k]] += eps
        mujoco.mj_kinematics(model, data)
        rot = data.xmat[cutter].reshape(3, 3)
        data.qpos[adr : adr + 3] = data.xpos[cutter] + rot @ rel_pos
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, (rot @ rel_mat).ravel())
        data.qpos[adr + 3 : adr + 7] = quat
        mujoco.mj_kinematics(model, data)
        moved = mujoco.mj_geomDistance(model, data, f, finger, 5.0, fromto) - d0
        assert moved == pytest.approx(predicted, rel=0.02, abs=1e-9), (k, moved, predicted)
    data.qpos[:] = q0


@pytest.mark.parametrize(
    ("seed", "before"),
    [(24, "64 N, its fruit on the cutter's upper arm"), (18, "89 N, its fruit on the hand")],
)
def test_a_carried_truss_reaches_the_bin_unpressed(seed, before):
    """Colour moderate episodes whose carried truss pressed into an arm on its way to
    the bin (``before``: with the carried fruit unwatched) now harvest it uncrushed."""
    from harvest_bt.episode import EpisodeConfig, MujocoWorld, run_episode

    world = MujocoWorld(seed, "moderate")
    res = run_episode(world, EpisodeConfig(seed=seed, difficulty="moderate", max_sim_time_s=60.0))
    (row,) = res.report.to_json()["trusses"]
    assert row["outcome"] == "harvested", row
    assert 0.0 <= row["fruit_force_n"] < CRUSH_FORCE_N and not row["fruit_crushed"], (before, row)
