"""Differential IK for both arms with mink: one QP per control period.

The QP (solver ``daqp``) has a :class:`mink.FrameTask` per tool site (``left/tcp``,
``right/tcp``), a low-cost :class:`mink.PostureTask` towards the ``home`` keyframe,
and the limits :class:`mink.ConfigurationLimit`, :class:`mink.VelocityLimit` (the
model's joint speed limits) and :class:`mink.CollisionAvoidanceLimit` between the two
arms and between each arm and the rigid plant and greenhouse parts (stems, trellis,
bin; leaves are soft and may be touched). Every dof that is not an arm joint of an
arm being driven this period (rail, waist, fingers, claws, blade, leaf hinges, truss
joints, and an idle arm) is frozen with a :class:`mink.DofFreezingTask` equality
constraint, so the IK never moves a passive body or an arm that holds still.

The collision limit bounds the approach velocity of each geom pair by
``gain * (d - d_min) / dt``. At the 100 Hz control rate its default gain (0.85) lets
the arms close to a few mm when 20 mm is asked, because the tool moves up to 10 mm per
period and the position actuators lag the command; :data:`COLLISION_GAIN` was measured
(see ``tests/test_executor_ik.py``) to hold :data:`MIN_DISTANCE_M`.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mink
import mink.limits
import mujoco
import numpy as np
from mink.limits.collision_avoidance_limit import compute_contact_normal_jacobian

from primitives.exceptions import HarvestBTError

#: Arm joint names (without the ``left/`` / ``right/`` prefix), base to tool.
ARM_JOINTS: tuple[str, ...] = (
    "shoulder_pan",
    "shoulder_lift",
    "elbow",
    "wrist_1",
    "wrist_2",
    "wrist_3",
)
ARMS: tuple[str, ...] = ("left", "right")

#: Minimum distance the IK keeps between the arms and from rigid parts [m].
MIN_DISTANCE_M: float = 0.02
#: Distance below which a geom pair enters the collision limit [m].
DETECTION_DISTANCE_M: float = 0.05
#: Gain of the collision-avoidance limit at the 100 Hz control rate (measured).
COLLISION_GAIN: float = 0.05
#: Cost of the tool position error [1/m] and orientation error [1/rad].
POSITION_COST: float = 1.0
ORIENTATION_COST: float = 0.5
#: Cost of the posture regulariser (towards the home keyframe).
POSTURE_COST: float = 1e-3
#: Levenberg-Marquardt damping of the frame tasks (calms stretched arms).
FRAME_LM_DAMPING: float = 1e-3
#: Names of the rigid non-robot parts the arms keep away from.
RIGID_PARTS: tuple[str, ...] = ("trellis", "bin")
SOLVER = "daqp"


class IKError(HarvestBTError):
    """The IK could not be set up for this model (missing names, bad limits)."""


@dataclass(frozen=True)
class ArmIndex:
    """Indices of one arm's joints and parts in the model.

    Attributes:
        arm: ``left`` or ``right``.
        joints: Joint ids, base to tool.
        qadr: qpos addresses of the joints.
        dofadr: dof (qvel) addresses of the joints.
        actuators: Position-actuator ids, in joint order.
        site: Id of the tool site ``{arm}/tcp``.
        geoms: Collision geom ids of the arm (bodies named ``{arm}/...``).
        lower: Joint lower limits [rad].
        upper: Joint upper limits [rad].
    """

    arm: str
    joints: np.ndarray
    qadr: np.ndarray
    dofadr: np.ndarray
    actuators: np.ndarray
    site: int
    geoms: tuple[int, ...]
    lower: np.ndarray
    upper: np.ndarray


def _name(model: mujoco.MjModel, kind: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, kind, i) or ""


def _require(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        n = {
            mujoco.mjtObj.mjOBJ_JOINT: model.njnt,
            mujoco.mjtObj.mjOBJ_ACTUATOR: model.nu,
            mujoco.mjtObj.mjOBJ_SITE: model.nsite,
        }.get(kind, 0)
        available = [_name(model, kind, j) for j in range(n)]
        raise IKError(f"{kind.name[6:].lower()} '{name}' does not exist. Available: {available}")
    return i


def _is_collision_geom(model: mujoco.MjModel, g: int) -> bool:
    return bool(model.geom_contype[g] or model.geom_conaffinity[g])


def _arm_of_body(model: mujoco.MjModel, body: int) -> str | None:
    while body > 0:
        n = _name(model, mujoco.mjtObj.mjOBJ_BODY, body)
        for arm in ARMS:
            if n.startswith(arm + "/"):
                return arm
        body = int(model.body_parentid[body])
    return None


def arm_index(model: mujoco.MjModel, arm: str) -> ArmIndex:
    """Look up one arm's joints, actuators, tool site and collision geoms.

    Args:
        model: The MuJoCo model (robot names as in ``docs/contracts.md``).
        arm: ``left`` or ``right``.

    Raises:
        IKError: When a name is missing, listing the available ones.
    """
    if arm not in ARMS:
        raise IKError(f"arm '{arm}' is not one of {list(ARMS)}")
    jt = mujoco.mjtObj.mjOBJ_JOINT
    joints = np.array([_require(model, jt, f"{arm}/{j}") for j in ARM_JOINTS])
    acts = np.array(
        [_require(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{arm}/{j}") for j in ARM_JOINTS]
    )
    site = _require(model, mujoco.mjtObj.mjOBJ_SITE, f"{arm}/tcp")
    geoms = tuple(
        g
        for g in range(model.ngeom)
        if _is_collision_geom(model, g) and _arm_of_body(model, int(model.geom_bodyid[g])) == arm
    )
    rng = model.jnt_range[joints]
    return ArmIndex(
        arm=arm,
        joints=joints,
        qadr=model.jnt_qposadr[joints].copy(),
        dofadr=model.jnt_dofadr[joints].copy(),
        actuators=acts,
        site=site,
        geoms=geoms,
        lower=rng[:, 0].copy(),
        upper=rng[:, 1].copy(),
    )


def rigid_geoms(model: mujoco.MjModel) -> tuple[int, ...]:
    """Collision geoms of the rigid plant and greenhouse parts.

    Stems (geoms of bodies ``plant{i}/stem``) and the parts named in
    :data:`RIGID_PARTS` (geom or body name starting with it). Leaves, trusses and
    fruit are not rigid; the floor is not included (the arms work far above it).
    """
    out = []
    for g in range(model.ngeom):
        if not _is_collision_geom(model, g):
            continue
        gname = _name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
        bname = _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
        if bname.endswith("/stem") and bname.startswith("plant"):
            out.append(g)
        elif any(gname.startswith(p) or bname.startswith(p) for p in RIGID_PARTS):
            out.append(g)
    return tuple(out)


#: Minimum distances per kind of watched pair [m]: between the arms; between an arm
#: and the robot's own base, torso and head; between an arm's links and the rigid
#: plant/greenhouse parts; between a tool (which must work close to the stem) and them.
PAIR_MIN_DISTANCES: dict[str, float] = {
    "arm_arm": MIN_DISTANCE_M,
    "arm_body": 0.005,
    "arm_rigid": MIN_DISTANCE_M,
    "tool_rigid": 0.002,
}
#: Bodies (without arm prefix) next to the torso: never watched against it.
_MOUNT_BODIES: tuple[str, ...] = ("mount", "shoulder_link")
#: Tool root bodies (without arm prefix): they and their children are "tool" geoms.
_TOOL_ROOTS: tuple[str, ...] = ("hand", "cutter")


def _is_under(model: mujoco.MjModel, body: int, names: tuple[str, ...], arm: str) -> bool:
    while body > 0:
        if _name(model, mujoco.mjtObj.mjOBJ_BODY, body) in {f"{arm}/{n}" for n in names}:
            return True
        body = int(model.body_parentid[body])
    return False


def robot_body_geoms(model: mujoco.MjModel) -> tuple[int, ...]:
    """Collision geoms of the robot outside the arms (base, torso, head)."""
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    out = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if not _is_collision_geom(model, g) or _arm_of_body(model, b) is not None:
            continue
        while b > 0 and b != base:
            b = int(model.body_parentid[b])
        if base >= 0 and b == base:
            out.append(g)
    return tuple(out)


def collision_pairs(
    model: mujoco.MjModel, arms: Mapping[str, ArmIndex]
) -> dict[str, list[tuple[int, int]]]:
    """Geom id pairs the collision limits watch, by kind (see PAIR_MIN_DISTANCES).

    Unlike mink's own filter, which drops pairs whose bodies are parent and child of
    one another in the weld tree (it drops an arm's first link against anything
    welded to the world) and pairs that fail the contype/conaffinity test, this keeps
    every pair between geoms on different welds, except an arm's mount and shoulder
    link against the torso they are fixed to.
    """
    rigid = rigid_geoms(model)
    body = robot_body_geoms(model)
    tool = {
        a: tuple(
            g for g in arms[a].geoms if _is_under(model, int(model.geom_bodyid[g]), _TOOL_ROOTS, a)
        )
        for a in ARMS
    }
    links = {a: tuple(g for g in arms[a].geoms if g not in tool[a]) for a in ARMS}
    watched_body = {
        a: tuple(
            g
            for g in arms[a].geoms
            if not _is_under(model, int(model.geom_bodyid[g]), _MOUNT_BODIES, a)
            or _is_under(model, int(model.geom_bodyid[g]), ("upper_arm_link",), a)
        )
        for a in ARMS
    }
    groups = {
        "arm_arm": itertools.product(arms["left"].geoms, arms["right"].geoms),
        "arm_body": itertools.chain(*(itertools.product(watched_body[a], body) for a in ARMS)),
        "arm_rigid": itertools.chain(*(itertools.product(links[a], rigid) for a in ARMS)),
        "tool_rigid": itertools.chain(*(itertools.product(tool[a], rigid) for a in ARMS)),
    }
    out: dict[str, list[tuple[int, int]]] = {}
    for kind, pairs in groups.items():
        kept: set[tuple[int, int]] = set()
        for a, b in pairs:
            wa = model.body_weldid[model.geom_bodyid[a]]
            wb = model.body_weldid[model.geom_bodyid[b]]
            if wa != wb:
                kept.add((min(a, b), max(a, b)))
        out[kind] = sorted(kept)
    return out


class PairCollisionLimit(mink.CollisionAvoidanceLimit):
    """mink's collision-avoidance limit over an explicit pair list, per-pair distances.

    Differences from the parent: the pairs are given (no filter drops any), each pair
    has its own minimum distance, only pairs that involve a driven arm are evaluated
    (:meth:`set_driven`), and only the rows of pairs within the detection distance
    reach the QP (the parent passes every pair, most with an infinite bound).

    Args:
        model: MuJoCo model.
        pairs: Geom id pairs.
        min_distances: Minimum distance of each pair [m].
        pair_arms: For each pair, the arms whose geoms it involves.
        gain: Gain in (0, 1]: approach speed <= gain * (d - d_min) / dt.
        detection_distance: Pairs farther apart than this are ignored [m].
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        pairs: Sequence[tuple[int, int]],
        min_distances: Sequence[float],
        pair_arms: Sequence[frozenset[str]],
        gain: float,
        detection_distance: float,
    ) -> None:
        super().__init__(
            model,
            geom_pairs=[],
            gain=gain,
            minimum_distance_from_collisions=float(min(min_distances, default=0.0)),
            collision_detection_distance=detection_distance,
        )
        self.geom_id_pairs = [tuple(p) for p in pairs]
        self.max_num_contacts = len(self.geom_id_pairs)
        self._pairs = np.array(pairs, dtype=int).reshape(-1, 2)
        self._dmin = np.asarray(min_distances, dtype=float)
        self._rsum = model.geom_rbound[self._pairs[:, 0]] + model.geom_rbound[self._pairs[:, 1]]
        self._pair_arms = list(pair_arms)
        self._active = np.ones(len(self._pairs), dtype=bool)
        self._driven_cache: dict[frozenset[str], np.ndarray] = {}

    def set_driven(self, arms: frozenset[str]) -> None:
        """Evaluate only the pairs that involve one of ``arms``."""
        mask = self._driven_cache.get(arms)
        if mask is None:
            mask = np.array([bool(pa & arms) for pa in self._pair_arms], dtype=bool)
            self._driven_cache[arms] = mask
        self._active = mask

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.limits.Constraint:
        """Rows ``-n^T J dq <= gain (d - d_min)`` of the pairs within detection range."""
        model, data = self.model, configuration.data
        if not len(self._pairs):
            return mink.limits.Constraint()
        xpos = data.geom_xpos
        diff = xpos[self._pairs[:, 0]] - xpos[self._pairs[:, 1]]
        bound = self._rsum + self.collision_detection_distance
        near = self._active & (np.einsum("ij,ij->i", diff, diff) <= bound * bound)
        rows, ub = [], []
        for idx in np.flatnonzero(near):
            g1, g2 = self._pairs[idx]
            dist = mujoco.mj_geomDistance(
                model, data, g1, g2, self.collision_detection_distance, self._fromto
            )
            if dist >= self.collision_detection_distance - 1e-12:
                continue
            row = compute_contact_normal_jacobian(
                model, data, g1, g2, self._fromto, self._normal, self._jac1, self._jac2
            )
            dmin = self._dmin[idx]
            ub.append(self.gain * (dist - dmin) / dt if dist > dmin else 0.0)
            rows.append((-1.0 if dist >= 0 else 1.0) * row)
        if not rows:
            return mink.limits.Constraint()
        return mink.limits.Constraint(G=np.array(rows), h=np.array(ub))


class DualArmIK:
    """One differential-IK solve per control period for the arms being driven.

    Args:
        model: The MuJoCo model.
        control_dt: Control period in [s].
        joint_speed_limits: Per joint name, the largest joint speed [rad/s]; every
            arm joint must have one.
        min_distance: Minimum distance kept between arms and from rigid parts [m].
        collision_gain: Gain of the collision-avoidance limit in (0, 1].
        detection_distance: Distance at which a geom pair enters the limit [m].
        posture: Posture target (full qpos), e.g. the home keyframe.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        control_dt: float,
        joint_speed_limits: Mapping[str, float],
        min_distance: float = MIN_DISTANCE_M,
        collision_gain: float = COLLISION_GAIN,
        detection_distance: float = DETECTION_DISTANCE_M,
        posture: np.ndarray | None = None,
    ) -> None:
        if not control_dt > 0:
            raise IKError(f"control_dt must be > 0 [s], got {control_dt}")
        if not 0 < collision_gain <= 1:
            raise IKError(f"collision_gain must be in (0, 1], got {collision_gain}")
        self.model = model
        self.dt = float(control_dt)
        self.arms = {arm: arm_index(model, arm) for arm in ARMS}
        arm_joint_names = [f"{a}/{j}" for a in ARMS for j in ARM_JOINTS]
        missing = [n for n in arm_joint_names if n not in joint_speed_limits]
        if missing:
            raise IKError(f"no joint speed limit for {missing}")
        self.configuration = mink.Configuration(model)
        self.frame_tasks = {
            arm: mink.FrameTask(
                frame_name=f"{arm}/tcp",
                frame_type="site",
                position_cost=POSITION_COST,
                orientation_cost=ORIENTATION_COST,
                lm_damping=FRAME_LM_DAMPING,
            )
            for arm in ARMS
        }
        self.posture_task = mink.PostureTask(model, cost=POSTURE_COST)
        self.posture_task.set_target(model.qpos0 if posture is None else posture)
        self.pair_groups = collision_pairs(model, self.arms)
        self.min_distances = dict(PAIR_MIN_DISTANCES)
        self.min_distances["arm_arm"] = self.min_distances["arm_rigid"] = float(min_distance)
        self.pairs = [
            (a, b, self.min_distances[k]) for k, ps in self.pair_groups.items() for a, b in ps
        ]
        if not self.pairs:
            raise IKError("no geom pairs for the collision limit: no arm or rigid-part geoms")
        geom_arm = {g: arm for arm in ARMS for g in self.arms[arm].geoms}
        self.collision_limit = PairCollisionLimit(
            model,
            [(a, b) for a, b, _ in self.pairs],
            [d for _, _, d in self.pairs],
            [frozenset(geom_arm[g] for g in (a, b) if g in geom_arm) for a, b, _ in self.pairs],
            collision_gain,
            detection_distance,
        )
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, {n: joint_speed_limits[n] for n in arm_joint_names}),
            self.collision_limit,
        ]
        self.min_distance = float(min_distance)
        self._freeze: dict[frozenset[str], mink.DofFreezingTask] = {}
        self.last_solve_s = 0.0

    def _freezer(self, active: frozenset[str]) -> mink.DofFreezingTask:
        task = self._freeze.get(active)
        if task is None:
            free = set()
            for arm in active:
                free.update(int(d) for d in self.arms[arm].dofadr)
            frozen = [d for d in range(self.model.nv) if d not in free]
            task = mink.DofFreezingTask(self.model, dof_indices=frozen)
            self._freeze[active] = task
        return task

    def solve(
        self,
        q: np.ndarray,
        targets: Mapping[str, tuple[np.ndarray, np.ndarray]],
    ) -> np.ndarray:
        """Joint velocity [rad/s or m/s per dof, shape (nv,)] towards the targets.

        Args:
            q: Configuration to linearise about (full qpos; the arm joints hold the
                commanded positions).
            targets: Per driven arm, the tool target ``(position [m], quat wxyz)``.
                Arms not named are frozen.
        """
        cfg = self.configuration
        # Forward kinematics only (mink's update also builds the equality constraints,
        # which no task here uses).
        cfg.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, cfg.data)
        mujoco.mj_comPos(self.model, cfg.data)
        self.collision_limit.set_driven(frozenset(targets))
        tasks: list[mink.Task] = [self.posture_task]
        for arm, (pos, quat) in targets.items():
            task = self.frame_tasks[arm]
            task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3(np.asarray(quat)), pos))
            tasks.append(task)
        constraints = [self._freezer(frozenset(targets))]
        try:
            return mink.solve_ik(
                cfg,
                tasks,
                self.dt,
                SOLVER,
                damping=1e-6,
                limits=self.limits,
                constraints=constraints,
            )
        except mink.NoSolutionFound:
            return np.zeros(self.model.nv)

    def distances(self, data: mujoco.MjData, cutoff: float = 0.5) -> np.ndarray:
        """Signed distance of every watched pair in ``data`` [m] (capped at ``cutoff``)."""
        fromto = np.empty(6)
        return np.array(
            [mujoco.mj_geomDistance(self.model, data, a, b, cutoff, fromto) for a, b in self.pairs]
        )
