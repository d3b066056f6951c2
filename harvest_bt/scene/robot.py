"""The dual-arm harvesting robot, built from one arm source with MjSpec attach.

``scenes/robot/base.xml`` holds the rail carriage, the torso with its waist joint and
the head camera. :func:`build_robot_spec` attaches ``scenes/robot/arm.xml`` twice, at
the sites ``right_mount`` and ``left_mount`` with the prefixes ``right/`` and
``left/``, then the hand (``hand.xml``) to the right flange and the cutter-gripper
(``cutter_gripper.xml``) to the left flange with the same prefixes. The joint speed
limits are written into the model as ``<custom><numeric>`` elements named
``velocity_limit/<joint>`` and kept here in :data:`VELOCITY_LIMITS`.

``scenes/robot/robot.xml`` is the generated, flattened result (so that fixed scene
files can ``<include>`` it); ``python -m harvest_bt.scene.robot --write`` rewrites it
and ``tests/test_models.py`` fails when the committed copy is stale.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np

from primitives.profile import ARM_JOINTS, ARMS
from primitives.resources import scenes_dir

Arm = Literal["left", "right"]

#: Joint speed limits in [rad/s] (hinges) or [m/s] (slides), by full joint name.
VELOCITY_LIMITS: dict[str, float] = {
    "base/rail": 0.5,
    "torso/waist": 1.0,
    **{f"{arm}/{j}": 3.14 for arm in ARMS for j in ARM_JOINTS},
}

#: Tool actuator ranges: name -> (low, high); grip and claw in [m], blade unitless.
TOOL_RANGES: dict[str, tuple[float, float]] = {
    "right/grip": (0.0, 0.08),
    "left/blade": (0.0, 1.0),
    "left/claw": (0.0, 0.06),
}

#: Home pose (keyframe ``home``): arms folded low and out of the head camera's view,
#: tools pointing down. Joint values in [rad] / [m].
HOME_JOINTS: dict[str, float] = {
    "base/rail": 0.0,
    "torso/waist": 0.0,
    "right/shoulder_pan": 0.35,
    "right/shoulder_lift": 2.0,
    "right/elbow": -2.5,
    "right/wrist_1": 2.07,
    "right/wrist_2": 0.0,
    "right/wrist_3": 0.0,
    "left/shoulder_pan": -0.35,
    "left/shoulder_lift": 2.0,
    "left/elbow": -2.5,
    "left/wrist_1": 2.07,
    "left/wrist_2": 0.0,
    "left/wrist_3": 0.0,
}

#: Home tool commands: hand half open, blades open, claws open.
HOME_TOOLS: dict[str, float] = {"right/grip": 0.04, "left/blade": 0.0, "left/claw": 0.06}

#: Tool joints driven by the home tool commands: joint -> (actuator, fraction of ctrl).
_TOOL_JOINTS: dict[str, tuple[str, float]] = {
    "right/finger_a": ("right/grip", 0.5),
    "right/finger_b": ("right/grip", 0.5),
    "left/blade_a": ("left/blade", 0.02),
    "left/blade_b": ("left/blade", 0.02),
    "left/claw_a": ("left/claw", 0.5),
    "left/claw_b": ("left/claw", 0.5),
}

_TOOLS: dict[Arm, str] = {"right": "hand.xml", "left": "cutter_gripper.xml"}


def robot_dir() -> Path:
    """Folder holding the robot's MJCF sources."""
    return scenes_dir() / "robot"


def build_robot_spec() -> mujoco.MjSpec:
    """Compose the robot: base, two arms from one source, the two tools.

    Returns:
        An uncompiled :class:`mujoco.MjSpec` of the robot alone, without keyframe
        (add one with :func:`add_home_key` once the scene is complete).
    """
    folder = robot_dir()
    spec = mujoco.MjSpec.from_file(str(folder / "base.xml"))
    spec.modelname = "harvest_robot"
    for arm in ARMS:
        arm_spec = mujoco.MjSpec.from_file(str(folder / "arm.xml"))
        spec.attach(arm_spec, site=spec.site(f"{arm}_mount"), prefix=f"{arm}/")
        tool_spec = mujoco.MjSpec.from_file(str(folder / _TOOLS[arm]))
        # Each spec has a root default class "main"; the arm's and the tool's would both
        # become f"{arm}/main" under one prefix, so the tool's root class is renamed.
        tool_spec.default.name = f"{Path(_TOOLS[arm]).stem}_main"
        spec.attach(tool_spec, site=spec.site(f"{arm}/flange"), prefix=f"{arm}/")
    for joint, limit in VELOCITY_LIMITS.items():
        spec.add_numeric(name=f"velocity_limit/{joint}", data=[limit])
    return spec


def home_qpos(model: mujoco.MjModel) -> np.ndarray:
    """The home configuration of a compiled scene: robot at home, the rest at qpos0."""
    qpos = model.qpos0.copy()
    for name, value in HOME_JOINTS.items():
        qpos[model.joint(name).qposadr[0]] = value
    for joint, (actuator, fraction) in _TOOL_JOINTS.items():
        qpos[model.joint(joint).qposadr[0]] = fraction * HOME_TOOLS[actuator]
    return qpos


def home_ctrl(model: mujoco.MjModel) -> np.ndarray:
    """Actuator commands that hold the home configuration."""
    ctrl = np.zeros(model.nu)
    for name, value in {**HOME_JOINTS, **HOME_TOOLS}.items():
        ctrl[model.actuator(name).id] = value
    return ctrl


def add_home_key(spec: mujoco.MjSpec, model: mujoco.MjModel) -> None:
    """Add the keyframe ``home`` to ``spec``, sized for ``model`` (compiled from it).

    The keyframe takes effect at the next compile of ``spec``; ``model`` itself is
    not changed.
    """
    spec.add_key(name="home", qpos=home_qpos(model).tolist(), ctrl=home_ctrl(model).tolist())


def velocity_limits(model: mujoco.MjModel) -> dict[str, float]:
    """Joint speed limits read back from the model's ``velocity_limit/*`` numerics."""
    out: dict[str, float] = {}
    for i in range(model.nnumeric):
        name = model.numeric(i).name
        if name.startswith("velocity_limit/"):
            out[name.removeprefix("velocity_limit/")] = float(model.numeric(i).data[0])
    return out


def robot_xml() -> str:
    """The flattened MJCF of the robot with its ``home`` keyframe."""
    spec = build_robot_spec()
    add_home_key(spec, spec.compile())
    spec.compile()
    return spec.to_xml()


def main(argv: list[str] | None = None) -> int:
    """Print the robot's MJCF or write it to ``scenes/robot/robot.xml``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="write scenes/robot/robot.xml")
    args = parser.parse_args(argv)
    xml = robot_xml()
    if args.write:
        (robot_dir() / "robot.xml").write_text(xml)
    else:
        print(xml)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
