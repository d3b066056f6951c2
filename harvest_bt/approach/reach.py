"""One-shot IK for a tool pose (a short mink loop on a copy) and arm manipulability.

The executor's IK advances one control period at a time; to judge a candidate pose
before anything moves, this module runs a short mink loop on its own
:class:`mink.Configuration` (a copy of the current joint positions), with only the
chosen arm's six joints free, and reports whether the pose was reached and the arm's
manipulability there, ``sqrt(det(J J^T))`` of the tool site's 6xN Jacobian
(``mj_jacSite``) over the arm's joints (Yoshikawa's measure).
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np
from numpy.typing import NDArray

from harvest_bt.approach.errors import ApproachError
from primitives.executor.arm import quat_from_approach
from primitives.profile import ARM_JOINTS

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IKSettings:
    """Settings of the one-shot IK.

    Attributes:
        iterations: Most mink steps.
        dt: Integration step of each mink step [s].
        joint_speed: Joint speed bound of each step [rad/s] (keeps steps small, so the
            loop does not jump into a joint limit).
        position_tol: Reached when the tool is this close to the target [m].
        orientation_tol_deg: ... and its approach axis this close to the asked one [deg].
        posture_cost: Cost of the posture task (towards the start configuration).
    """

    iterations: int = 120
    dt: float = 0.05
    joint_speed: float = 2.0
    position_tol: float = 0.005
    orientation_tol_deg: float = 5.0
    posture_cost: float = 1e-3


@dataclass(frozen=True)
class ReachCheck:
    """Result of one IK solve.

    Attributes:
        reached: Position and approach axis within tolerance.
        position_error: Remaining tool position error [m].
        axis_error_deg: Angle between the tool's +z and the asked approach [deg].
        manipulability: ``sqrt(det(J J^T))`` at the solution (arm joints, 6xN J).
        q: Arm joint positions at the solution [rad].
    """

    reached: bool
    position_error: float
    axis_error_deg: float
    manipulability: float
    q: tuple[float, ...]


def manipulability(model: mujoco.MjModel, data: mujoco.MjData, arm: str) -> float:
    """``sqrt(det(J J^T))`` of the tool site ``{arm}/tcp`` over the arm's joints.

    ``data`` must have up-to-date kinematics (``mj_kinematics`` or ``mj_forward``).
    """
    site = _site(model, arm)
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site)
    cols = [int(model.jnt_dofadr[model.joint(f"{arm}/{j}").id]) for j in ARM_JOINTS]
    jac = np.vstack([jacp, jacr])[:, cols]
    return float(np.sqrt(max(0.0, np.linalg.det(jac @ jac.T))))


def _site(model: mujoco.MjModel, arm: str) -> int:
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{arm}/tcp")
    if site < 0:
        raise ApproachError(f"site '{arm}/tcp' does not exist; arms: ['left', 'right']")
    return site


class OneShotIK:
    """Solves tool poses for one arm of a model without touching the simulation.

    Args:
        model: The robot (scene) model.
        arm: ``left`` or ``right``.
        settings: IK settings; defaults when None.
    """

    def __init__(self, model: mujoco.MjModel, arm: str, settings: IKSettings | None = None) -> None:
        if arm not in ("left", "right"):
            raise ApproachError(f"arm {arm!r}; valid: ['left', 'right']")
        self.model = model
        self.arm = arm
        self.settings = settings or IKSettings()
        self.site = _site(model, arm)
        self.qadr = [int(model.jnt_qposadr[model.joint(f"{arm}/{j}").id]) for j in ARM_JOINTS]
        free = {int(model.jnt_dofadr[model.joint(f"{arm}/{j}").id]) for j in ARM_JOINTS}
        self.configuration = mink.Configuration(model)
        self.task = mink.FrameTask(
            frame_name=f"{arm}/tcp", frame_type="site", position_cost=1.0, orientation_cost=0.5
        )
        self.posture = mink.PostureTask(model, cost=self.settings.posture_cost)
        self.freeze = mink.DofFreezingTask(
            model, dof_indices=[d for d in range(model.nv) if d not in free]
        )
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(
                model, {f"{arm}/{j}": self.settings.joint_speed for j in ARM_JOINTS}
            ),
        ]
        self._data = mujoco.MjData(model)

    def solve(self, q0: Array, target: Array, approach: Array) -> ReachCheck:
        """Reach ``target`` with the tool's +z along ``approach``, from joint state ``q0``.

        Args:
            q0: Full qpos to start from (a copy is used).
            target: Tool position [m], world.
            approach: Approach direction (tool +z), world.
        """
        s = self.settings
        cfg = self.configuration
        cfg.update(np.asarray(q0, dtype=float).copy())
        self.posture.set_target(cfg.q.copy())
        a = np.asarray(approach, dtype=float) / np.linalg.norm(approach)
        quat = quat_from_approach(a, self.arm)
        self.task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3(quat), np.asarray(target, dtype=float))
        )
        tasks = [self.task, self.posture]
        for _ in range(s.iterations):
            try:
                vel = mink.solve_ik(
                    cfg,
                    tasks,
                    s.dt,
                    "daqp",
                    damping=1e-3,
                    limits=self.limits,
                    constraints=[self.freeze],
                )
            except mink.NoSolutionFound:
                break
            cfg.integrate_inplace(vel, s.dt)
            if np.linalg.norm(vel) * s.dt < 1e-5:
                break
        data = self._data
        data.qpos[:] = cfg.q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)
        pos_err = float(np.linalg.norm(data.site_xpos[self.site] - target))
        z_axis = data.site_xmat[self.site].reshape(3, 3)[:, 2]
        ang = float(np.degrees(np.arccos(np.clip(z_axis @ a, -1.0, 1.0))))
        return ReachCheck(
            reached=pos_err <= s.position_tol and ang <= s.orientation_tol_deg,
            position_error=pos_err,
            axis_error_deg=ang,
            manipulability=manipulability(self.model, data, self.arm),
            q=tuple(float(cfg.q[i]) for i in self.qadr),
        )
