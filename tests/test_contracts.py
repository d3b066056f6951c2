"""Cross-part contracts: what one part of harvest-bt assumes about another."""

import numpy as np

from harvest_bt.scene import default_scene
from primitives import RobotProfile


def test_bin_in_scene_is_where_the_profile_places_it() -> None:
    scene = default_scene()
    profile_bin = np.asarray(RobotProfile.default().places["bin"])
    np.testing.assert_allclose(scene.manifest.bin_centre, profile_bin, atol=1e-6)


def test_profile_bin_is_inside_the_left_arm_workspace() -> None:
    profile = RobotProfile.default()
    left = profile.arm("left")
    point = np.asarray(profile.places["bin"])
    assert np.all(point >= np.asarray(left.workspace_min))
    assert np.all(point <= np.asarray(left.workspace_max))
