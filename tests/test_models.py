"""Menagerie-style model tests: every scene compiles, runs under control noise, has its names."""

from __future__ import annotations

import re
from pathlib import Path

import mujoco
import numpy as np
import pytest

from harvest_bt.scene import ARM_JOINTS, ARMS, VELOCITY_LIMITS, generate, velocity_limits
from harvest_bt.scene.robot import robot_xml
from primitives.resources import scenes_dir

SCENE_FILES = sorted(scenes_dir().glob("*/scene.xml"))
CONTRACTS = Path(__file__).resolve().parents[1] / "docs" / "contracts.md"


def _run_noisy(model: mujoco.MjModel, seconds: float = 1.0, seed: int = 0) -> mujoco.MjData:
    data = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    rng = np.random.default_rng(seed)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    base = data.ctrl.copy()
    for _ in range(int(seconds / model.opt.timestep)):
        data.ctrl[:] = np.clip(base + 0.02 * (hi - lo) * rng.standard_normal(model.nu), lo, hi)
        mujoco.mj_step(model, data)
    return data


def test_there_are_scene_files() -> None:
    names = {p.parent.name for p in SCENE_FILES}
    assert {"robot", "default"} <= names


@pytest.mark.parametrize("path", SCENE_FILES, ids=lambda p: p.parent.name)
def test_scene_file_compiles_and_runs_without_warnings(path: Path) -> None:
    model = mujoco.MjModel.from_xml_path(str(path))
    data = _run_noisy(model)
    assert data.warning.number.sum() == 0, [w.number for w in data.warning]
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()


@pytest.mark.parametrize("difficulty", ["easy", "moderate", "hard"])
def test_generated_scene_runs_without_warnings_and_trusses_stay(difficulty: str) -> None:
    scene = generate(5, difficulty)
    data = _run_noisy(scene.model, seed=5)
    assert data.warning.number.sum() == 0
    assert np.isfinite(data.qpos).all()
    truss = scene.manifest.trusses[0]
    body = scene.model.body(truss.id).id
    # Held by its weld: the truss barely moves (no jitter, no explosion).
    assert np.linalg.norm(data.xpos[body] - scene.model.body_pos[body]) < 0.005


def test_robot_xml_is_fresh() -> None:
    committed = (scenes_dir() / "robot" / "robot.xml").read_text()
    assert committed == robot_xml(), "run: python -m harvest_bt.scene.robot --write"


def test_default_scene_file_is_fresh() -> None:
    from harvest_bt.scene import default_scene

    committed = (scenes_dir() / "default" / "scene.xml").read_text()
    assert committed == default_scene(0).xml, "run: python -m harvest_bt.scene.library --write"


def test_every_contract_name_exists() -> None:
    model = generate(0, "easy").model
    text = CONTRACTS.read_text()
    names = set(re.findall(r"`((?:base|torso|head|left|right)/[a-z_0-9]+)`", text))
    expanded = set()
    for n in names:
        expanded |= {n} if "{arm}" not in n else {n.replace("{arm}", a) for a in ARMS}
    for arm in ARMS:
        expanded |= {f"{arm}/{j}" for j in ARM_JOINTS} | {f"{arm}/tcp"}
    kinds = [
        mujoco.mjtObj.mjOBJ_JOINT,
        mujoco.mjtObj.mjOBJ_ACTUATOR,
        mujoco.mjtObj.mjOBJ_SITE,
        mujoco.mjtObj.mjOBJ_CAMERA,
        mujoco.mjtObj.mjOBJ_BODY,
    ]
    for name in sorted(expanded):
        assert any(mujoco.mj_name2id(model, k, name) >= 0 for k in kinds), name
    for name in ("base", "plant0/stem", "plant0/truss0", "trellis", "bin", "floor", "rail"):
        assert any(
            mujoco.mj_name2id(model, k, name) >= 0
            for k in (mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM)
        ), name
    for name in ("plant0/truss0/peduncle", "plant0/truss0/fruit0", "plant0/leaf0/leaflet0"):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name) >= 0, name
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "plant0/leaf0/hinge") >= 0
    assert model.nkey == 1 and model.key(0).name == "home"


def test_camera_is_640x480_with_69_degree_hfov() -> None:
    model = generate(0, "easy").model
    cam = model.camera("head/rgbd")
    assert tuple(model.cam_resolution[cam.id]) == (640, 480)
    hfov = 2 * np.degrees(np.arctan(np.tan(np.radians(cam.fovy[0]) / 2) * 640 / 480))
    assert abs(hfov - 69.0) < 0.5


def test_velocity_limits_in_model_match_table() -> None:
    model = generate(0, "easy").model
    limits = velocity_limits(model)
    assert limits == VELOCITY_LIMITS
    assert all(v <= 3.14 for k, v in limits.items() if k.startswith(("left/", "right/")))


@pytest.mark.parametrize("arm", ARMS)
def test_arms_gravity_compensated_and_track(arm: str) -> None:
    model = generate(0, "easy").model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(500):
        mujoco.mj_step(model, data)
    for j in ARM_JOINTS:
        name = f"{arm}/{j}"
        assert abs(data.joint(name).qpos[0] - data.ctrl[model.actuator(name).id]) < 2e-3
    # Gravity compensation cancels gravity on every robot joint in any pose, also with
    # the bodies that turn only about vertical axes (torso, head, mounts, shoulder
    # links) uncompensated: gravity gives those joints no torque.
    robot_dofs = [
        model.jnt_dofadr[j]
        for j in range(model.njnt)
        if model.joint(j).name.startswith(("left/", "right/", "base/", "torso/"))
    ]
    rng = np.random.default_rng(3)
    for _ in range(5):
        data.qpos[:] = model.qpos0
        for j in range(model.njnt):
            if model.joint(j).name.startswith(("left/", "right/", "torso/")):
                lo, hi = model.jnt_range[j]
                data.qpos[model.jnt_qposadr[j]] = rng.uniform(lo, hi)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        residual = data.qfrc_bias[robot_dofs] - data.qfrc_gravcomp[robot_dofs]
        assert np.abs(residual).max() < 1e-9


def test_tools_actuate_over_their_range() -> None:
    model = generate(0, "easy").model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.ctrl[model.actuator("right/grip").id] = 0.08
    data.ctrl[model.actuator("left/blade").id] = 1.0
    data.ctrl[model.actuator("left/claw").id] = 0.0
    for _ in range(500):
        mujoco.mj_step(model, data)
    width = data.joint("right/finger_a").qpos[0] + data.joint("right/finger_b").qpos[0]
    assert abs(width - 0.08) < 1e-3
    assert data.joint("left/blade_a").qpos[0] > 0.019
    assert data.joint("left/claw_a").qpos[0] < 1e-3


def test_left_and_right_arms_are_built_from_one_source() -> None:
    model = generate(0, "easy").model
    for j in ARM_JOINTS:
        left, right = model.joint(f"left/{j}"), model.joint(f"right/{j}")
        np.testing.assert_allclose(left.range, right.range)
        armature = model.dof_armature
        np.testing.assert_allclose(armature[left.dofadr], armature[right.dofadr])
