"""The head RGB-D camera: one call renders colour, depth, intrinsics and pose.

:class:`HeadCamera` renders ``head/rgbd`` at 640x480 in one pass (shadows off, and no
anti-aliasing by default: a camera sensor does not average sub-pixel samples, and it
halves the render time on a CPU renderer), applies the seeded
:class:`~harvest_bt.scene.noise.NoiseModel` and returns an
:class:`~harvest_bt.perception.observation.Observation`: images plus calibration only,
never simulator state.
"""

from __future__ import annotations

import mujoco
import numpy as np

from harvest_bt.perception.observation import Intrinsics, Observation
from harvest_bt.scene.noise import NoiseModel
from harvest_bt.scene.render import CameraRenderer

HEAD_CAMERA = "head/rgbd"
WIDTH = 640
HEIGHT = 480


class HeadCamera:
    """The head RGB-D camera of a model, with its noise.

    Args:
        model: Compiled model holding the camera.
        noise: Noise model, or True for the default, False for none.
        rng: Random generator of the noise (a fixed seed 0 when None).
        camera: Camera name.
        width: Image width in [px].
        height: Image height in [px].
        samples: Multisamples (anti-aliasing) of the render, 0 .. 16; 0 by default
            (see :class:`~harvest_bt.scene.render.CameraRenderer`), None: the model's.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        noise: NoiseModel | bool = True,
        rng: np.random.Generator | None = None,
        camera: str = HEAD_CAMERA,
        width: int = WIDTH,
        height: int = HEIGHT,
        samples: int | None = 0,
    ) -> None:
        if isinstance(noise, bool):
            noise = NoiseModel() if noise else NoiseModel.off()
        self.noise = noise
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.renderer = CameraRenderer(model, camera, width, height, samples)
        fx, fy, cx, cy = self.renderer.intrinsics()
        self.intrinsics = Intrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=width, height=height)
        #: Fixed extrinsic calibration error of this camera (identity without noise).
        self.calibration_error = noise.calibration_error(self.rng)

    def observe(self, data: mujoco.MjData) -> Observation:
        """Render the current state of ``data`` (kinematics must be up to date)."""
        rgb, depth = self.renderer.rgbd(data)
        pose = self.renderer.cam_to_world(data) @ self.calibration_error
        return Observation(
            rgb=self.noise.apply_color(rgb, self.rng),
            depth=self.noise.apply_depth(depth, self.rng),
            intrinsics=self.intrinsics,
            cam_to_world=pose,
            sim_time=float(data.time),
        )


_CAMERAS: dict[tuple[int, bool], HeadCamera] = {}


def render_observation(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    noise: bool | NoiseModel = True,
    rng: np.random.Generator | None = None,
) -> Observation:
    """Render one head-camera frame.

    With ``rng`` given, a new :class:`HeadCamera` (and calibration error) is drawn from
    it; without, one camera per model and noise setting is kept, so repeated calls see
    the same calibration error and a continuing noise stream.

    Args:
        model: Compiled model.
        data: Simulation state.
        noise: True (default noise), False (none) or a :class:`NoiseModel`.
        rng: Random generator of the noise.
    """
    if rng is not None or isinstance(noise, NoiseModel):
        return HeadCamera(model, noise, rng).observe(data)
    key = (id(model), bool(noise))
    cam = _CAMERAS.get(key)
    if cam is None or cam.renderer.model is not model:
        cam = HeadCamera(model, noise)
        _CAMERAS[key] = cam
    return cam.observe(data)
