"""Scenes for the executor tests: the project's greenhouse and robot, plants by hand."""

from __future__ import annotations

import mujoco
import numpy as np

from harvest_bt.scene import plant
from harvest_bt.scene.robot import home_ctrl, home_qpos
from primitives.executor import add_hold_welds
from primitives.resources import scenes_dir


def base_spec() -> mujoco.MjSpec:
    folder = scenes_dir()
    spec = mujoco.MjSpec.from_string(
        '<mujoco model="executor_test">'
        f'<include file="{folder / "greenhouse" / "greenhouse.xml"}"/>'
        f'<include file="{folder / "robot" / "robot.xml"}"/></mujoco>'
    )
    spec.delete(spec.key("home"))
    return spec


def compile_scene(spec: mujoco.MjSpec) -> tuple[mujoco.MjModel, mujoco.MjData]:
    add_hold_welds(spec)
    model = spec.compile()
    spec.add_key(name="home", qpos=home_qpos(model).tolist(), ctrl=home_ctrl(model).tolist())
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return model, data


def robot_only() -> tuple[mujoco.MjModel, mujoco.MjData]:
    return compile_scene(base_spec())


def truss(direction, length=0.14, attach=(0.62, -0.02, 1.10)) -> plant.TrussGeometry:
    d = np.asarray(direction, float)
    d /= np.linalg.norm(d)
    attach = np.asarray(attach, float)
    start = attach + d * length
    centres = np.array([start + [0.0, 0.0, -0.04], start + [0.02, 0.03, -0.06]])
    return plant.TrussGeometry(
        attach=attach,
        direction=d,
        peduncle_length=length,
        cut_fraction=0.55,
        fruit_centres=centres,
        fruit_radii=np.array([0.025, 0.025]),
        rachis=np.array([start, start + [0.0, 0.0, -0.08]]),
        ripeness="ripe",
    )


def plant_scene(
    truss_geom: plant.TrussGeometry, leaf_target=None, stem_xy=(0.62, -0.02)
) -> tuple[mujoco.MjModel, mujoco.MjData, plant.TrussGeometry]:
    """A plant with one truss and, with ``leaf_target``, a leaf whose midrib passes it."""
    spec = base_spec()
    stem = plant.add_stem(spec, 0, stem_xy)
    plant.add_truss(spec, 0, 0, stem, truss_geom)
    if leaf_target is not None:
        rng = np.random.default_rng(0)
        base = np.array([stem_xy[0], stem_xy[1], 1.25])
        lg = plant.leaf_through(rng, base, np.asarray(leaf_target, float), 0.55)
        plant.add_leaf(spec, stem, 0, 0, lg)
    model, data = compile_scene(spec)
    return model, data, truss_geom
