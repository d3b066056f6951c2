"""Rendering stays right when another GL user (a mujoco.Renderer) ran in the process."""

import mujoco
import numpy as np

from harvest_bt.scene import generate, render_observation

OTHER = """<mujoco><worldbody><light pos="0 0 3"/><geom type="sphere" size=".1"/>
<camera name="c" pos="0 -1 0" xyaxes="1 0 0 0 0 1"/></worldbody></mujoco>"""


def _other_renderer_runs() -> None:
    model = mujoco.MjModel.from_xml_string(OTHER)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, 48, 64) as renderer:
        renderer.update_scene(data, "c")
        renderer.render()


def test_head_camera_image_is_the_same_after_another_renderer():
    scene = generate(4, "hard")
    data = mujoco.MjData(scene.model)
    mujoco.mj_forward(scene.model, data)
    before = render_observation(scene.model, data, noise=False)
    _other_renderer_runs()
    after = render_observation(scene.model, data, noise=False)
    np.testing.assert_array_equal(before.rgb, after.rgb)
    np.testing.assert_array_equal(before.depth, after.depth)


def test_generation_after_another_renderer_measures_the_same_scene():
    first = generate(4, "hard")
    _other_renderer_runs()
    again = generate(4, "hard")  # raised SceneError when pixels came from the other buffer
    assert again.manifest == first.manifest
