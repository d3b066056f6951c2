"""Test-wide settings: offscreen rendering, and no py_trees state leaking between tests."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import py_trees  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _fresh_blackboard():
    """py_trees keeps one global blackboard: start and end every test with it empty."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
    py_trees.blackboard.Blackboard.disable_activity_stream()
