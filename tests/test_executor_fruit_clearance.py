"""The IK keeps the hand's arm off the fruit of hanging trusses (a truss welded to its
stem crushes under a leaning arm): which pairs it watches, that a cut truss's fruit leave
the list, and that the hand sent into a truss stops at its fruit instead of pressing it.
"""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.episode import CRUSH_FORCE_N
from harvest_bt.scene import generate
from primitives.executor import Executor
from primitives.executor.ik import FRUIT_CLEAR_ARMS, FRUIT_CLEARANCE_M, fruit_geoms

#: The contact parts: the claws close next to the top fruit and are not watched.
CONTACT_PARTS = {"claw_a_link", "claw_b_link"}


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
    assert all("fruit" in model.geom(g).name for g in fruit)
    assert FRUIT_CLEAR_ARMS == ("right",)
    pairs = set(ex.ik.pair_groups["arm_fruit"])
    for arm in ("left", "right"):
        for g in ex.ik.arms[arm].geoms:
            watched = arm in FRUIT_CLEAR_ARMS and _part(model, g) not in CONTACT_PARTS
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
