"""Approach strategies reach the nodes, the primitives and the CLI."""

from __future__ import annotations

import numpy as np
import pytest

from harvest_bt.approach import ApproachError
from harvest_bt.approach.primitive_fields import approach_fields
from harvest_bt.behaviours.cut_and_grip import CutAndGrip
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.grasp_leaf import GraspLeaf
from harvest_bt.cli.main import build_parser
from harvest_bt.scene import generate, render_observation
from primitives import parse_primitive
from primitives.executor.executor import Executor
from primitives.profile import RobotProfile


@pytest.mark.parametrize("node", [CutAndGrip, GraspLeaf])
def test_nodes_accept_each_strategy_and_name_the_valid_ones(node):
    for s in ("normal", "candidates", "templates"):
        assert node(approach=s).approach == s
    with pytest.raises(SetupError, match=r"valid: \['normal', 'candidates', 'templates'\]"):
        node(approach="diagonal")


@pytest.mark.parametrize("strategy", ["normal", "candidates", "templates"])
def test_demo_cli_accepts_the_strategy(strategy):
    args = build_parser().parse_args(["demo", "--approach", strategy])
    assert args.approach == strategy


def test_demo_cli_rejects_an_unknown_strategy(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["demo", "--approach", "diagonal"])
    assert "invalid choice" in capsys.readouterr().err


def test_fields_on_the_real_executor_make_a_valid_primitive():
    scene = generate(0, "hard")
    data = scene.make_data()
    ex = Executor(scene.model, data, profile=RobotProfile.default(), control_dt=0.01)
    obs = render_observation(scene.model, data, noise=True, rng=np.random.default_rng(0))
    cut = [round(c, 5) for c in scene.manifest.trusses[0].cut_point]
    q_before = data.qpos.copy()
    assert approach_fields("normal", obs, cut, "left", ex)[0] == {}
    for strategy in ("candidates", "templates"):
        fields, choice = approach_fields(strategy, obs, cut, "left", ex)
        assert np.linalg.norm(fields["approach"]) == pytest.approx(1.0, abs=1e-5)
        assert choice.direction != (1.0, 0.0, 0.0)  # the leaf blocks the normal here
        p = parse_primitive({"arm": "left", "action": "cut_and_grip", "target": cut, **fields})
        assert p.approach is not None
    assert np.array_equal(data.qpos, q_before)  # choosing never moves the robot
    with pytest.raises(ApproachError, match="needs"):
        approach_fields("candidates", obs, cut, "left", object())
