"""Q3's stem behind a truss whose seen fruit lie far from it (hard seed 48's first frame)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from harvest_bt.perception import ColorPerceiver  # noqa: E402
from harvest_bt.perception.color_config import ColorConfig  # noqa: E402
from harvest_bt.perception.stems import Stem  # noqa: E402


@pytest.fixture(scope="module")
def frame():
    from harvest_bt.episode import MujocoWorld

    world = MujocoWorld(48, "hard")
    return world.observe(), np.asarray(world.trusses[0].cut_point)


def _answer(obs, config=None, stems=None):
    p = ColorPerceiver(config)
    (truss,) = p.find_trusses(obs).trusses
    if stems is not None:
        p._stems = lambda f: stems  # the stems "seen" in this frame
    return p, truss, p.cut_point(obs, truss)


def test_the_one_stem_behind_far_seen_fruit_is_the_trusss_own(frame):
    obs, truth = frame
    p, truss, a = _answer(obs)
    (stem,) = p._stems(p._frame(obs))
    # the fruit seen lie farther from their stem than stem_fruit_reach_m ...
    fruit_to_stem = np.linalg.norm(np.asarray(stem.xy) - np.asarray(truss.position[:2]))
    assert fruit_to_stem > ColorConfig().stem_fruit_reach_m
    # ... the one stem behind them still anchors the peduncle: mm, not a line fit 0.25 m off
    assert a.evidence["stem_from"] == "depth_near_fruit"
    assert 1e3 * np.linalg.norm(np.asarray(a.point) - truth) < 8.0
    # without the far reach the answer is the unanchored fit, far off
    _, _, off = _answer(obs, ColorConfig(stem_fruit_far_m=0.0))
    assert off.evidence["stem_from"] == "none"
    assert 1e3 * np.linalg.norm(np.asarray(off.point) - truth) > 100.0


def test_two_stems_that_far_are_not_guessed_between(frame):
    obs, _ = frame
    p = ColorPerceiver()
    (stem,) = p._stems(p._frame(obs))
    x, y = stem.xy
    twin = Stem(xy=(x, y - 0.06), z_range=stem.z_range, pixels=stem.pixels, spread_m=stem.spread_m)
    # both farther than stem_fruit_reach_m from the fruit seen, both within stem_fruit_far_m
    _, _, a = _answer(obs, stems=[stem, twin])
    assert a.evidence["stem_from"] == "none"
