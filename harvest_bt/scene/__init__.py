"""Scenes: the dual-arm robot, procedural greenhouse plants, the head RGB-D camera.

Offscreen rendering uses EGL unless ``MUJOCO_GL`` is already set; it must be set before
``mujoco`` is first imported, hence here.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from harvest_bt.scene.generator import CLASS_BOUNDS, Scene, generate, in_class  # noqa: E402
from harvest_bt.scene.library import default_scene, load_scene, manifest_from_dict  # noqa: E402
from harvest_bt.scene.manifest import (  # noqa: E402
    DIFFICULTIES,
    Difficulty,
    LeafTruth,
    Manifest,
    SceneError,
    TrussTruth,
)
from harvest_bt.scene.noise import NoiseError, NoiseModel  # noqa: E402
from harvest_bt.scene.occlusion import CUT_REGION_RADIUS, OcclusionMeasure  # noqa: E402
from harvest_bt.scene.render import CameraRenderer, RenderError  # noqa: E402
from harvest_bt.scene.robot import (  # noqa: E402
    ARM_JOINTS,
    ARMS,
    HOME_JOINTS,
    TOOL_RANGES,
    VELOCITY_LIMITS,
    build_robot_spec,
    velocity_limits,
)
from harvest_bt.scene.sensors import HeadCamera, render_observation  # noqa: E402

__all__ = [
    "ARMS",
    "ARM_JOINTS",
    "CLASS_BOUNDS",
    "CUT_REGION_RADIUS",
    "DIFFICULTIES",
    "HOME_JOINTS",
    "TOOL_RANGES",
    "VELOCITY_LIMITS",
    "CameraRenderer",
    "HeadCamera",
    "NoiseError",
    "NoiseModel",
    "Difficulty",
    "LeafTruth",
    "Manifest",
    "OcclusionMeasure",
    "RenderError",
    "Scene",
    "SceneError",
    "TrussTruth",
    "build_robot_spec",
    "default_scene",
    "generate",
    "in_class",
    "load_scene",
    "manifest_from_dict",
    "render_observation",
    "velocity_limits",
]
