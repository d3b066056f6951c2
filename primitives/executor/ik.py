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

The collision limit bounds the approach *displacement* of each geom pair over one
period by ``gain * (d - d_min) / dt`` (mink's convention): with its default gain (0.85)
at 100 Hz that is 85 times the margin, no limit at all, and the arms touched. The gain
used is :data:`COLLISION_STEP_FRACTION` times ``dt``: a pair closes at most that
fraction of its remaining margin per period (measured in ``tests/test_executor.py``
to hold :data:`MIN_DISTANCE_M` over random concurrent primitive pairs).

:meth:`DualArmIK.solve` evaluates the same QP as :func:`mink.solve_ik` would
(:meth:`DualArmIK.solve_reference`) but over the driven joints only, which is
about ten times faster in a scene with many passive dofs.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import daqp
import mink
import mink.limits
import mujoco
import numpy as np

from primitives.exceptions import HarvestBTError
from primitives.executor.contacts import FRUIT, classify_geoms
from primitives.profile import ARM_JOINTS, ARMS

try:  # mink's compiled Lie-group ops (present in mink's wheels)
    from mink.lie import _lie_ops_c as _lie
except ImportError:  # pragma: no cover - pure-Python mink build
    _lie = None


#: Minimum distance the IK keeps between the arms and from rigid parts [m].
MIN_DISTANCE_M: float = 0.02
#: Added to every pair's minimum distance in the IK: the position servos lag the
#: commanded joints by up to ~2 mm at the tool, so the real distance holds (measured).
TRACKING_MARGIN_M: float = 0.003
#: Distance below which a geom pair enters the collision limit [m] (at most) ...
DETECTION_DISTANCE_M: float = 0.06
#: ... and per pair, its minimum distance plus this: more than two tools at the speed
#: cap close in one 10 ms period [m].
DETECTION_MARGIN_M: float = 0.025
#: Fraction of the margin ``d - d_min`` a watched pair may close per control period.
#: mink's collision limit bounds the *displacement* of a period by
#: ``gain * (d - d_min) / dt``, so its gain is this fraction times ``dt``: at 100 Hz
#: its default 0.85 would allow 85 times the margin per period (no limit at all).
COLLISION_STEP_FRACTION: float = 0.5
#: An arm-arm pair closer than its minimum distance as measured (an arm pushed off its
#: command: a held leaf that the other arm presses drags the idle hand) is driven apart:
#: its row asks the driven arm to open it by the same fraction of the shortfall per
#: period, at most this speed [m/s] (a QP that cannot then falls back to mink's bound,
#: no approach) (:meth:`PairCollisionLimit.rows`).
RECOVERY_SPEED_M_S: float = 0.05
#: mink's configuration-limit gain (its default).
CONFIGURATION_LIMIT_GAIN: float = 0.95
#: The IK keeps each arm joint this far inside its range [rad]: the position servos lag
#: and contacts push, so a target on the limit itself ended ~0.01 rad past it (measured),
#: which the tree's joint-limit guard then rightly reports as a hit.
JOINT_LIMIT_MARGIN_RAD: float = 0.05
#: Weight of a joint-space step (joint path or stop) in the IK QP [1/rad].
JOINT_STEP_COST: float = 10.0
#: Global Levenberg-Marquardt damping of the IK QP.
IK_DAMPING: float = 1e-6
#: Cost of the tool position error [1/m] and orientation error [1/rad].
POSITION_COST: float = 1.0
ORIENTATION_COST: float = 0.5
#: Cost of the posture regulariser (towards the home keyframe).
POSTURE_COST: float = 1e-3
#: Levenberg-Marquardt damping of the frame tasks (calms stretched arms).
FRAME_LM_DAMPING: float = 1e-3
#: Re-solves of the IK QP with a tool-step row per arm over its bound, at most
#: (:meth:`DualArmIK._cap_tool_steps`); a step still over it is then scaled down.
TOOL_STEP_PASSES: int = 3
#: Names of the rigid non-robot parts the arms keep away from.
RIGID_PARTS: tuple[str, ...] = ("trellis", "bin")
SOLVER = "daqp"
_EYE6 = np.eye(6)
_JOINT_STEP_W2 = JOINT_STEP_COST * JOINT_STEP_COST
_EYE6_W2 = _EYE6 * _JOINT_STEP_W2
#: Added to the largest detection distance for the contact margin of the candidate
#: search [m]: a pair just inside its detection distance still gives a contact whatever
#: the collision routines' tolerances (their distance may differ from
#: ``mj_geomDistance``'s by ~1e-6 m).
_CANDIDATE_SLACK_M = 1e-3
#: The bounds of no rows (read-only: shared by every call that finds none).
_NO_BOUNDS = np.zeros(0)
_NO_BOUNDS.flags.writeable = False


def _narrowed(model: mujoco.MjModel, arms: Mapping[str, ArmIndex]) -> mujoco.MjModel:
    """A copy of ``model`` whose arm joint ranges are :data:`JOINT_LIMIT_MARGIN_RAD` narrower.

    For mink's :class:`~mink.ConfigurationLimit` (the reference solver), so that it keeps
    the same margin as the reduced QP; tool and passive joints keep their ranges.
    """
    narrowed = copy.deepcopy(model)
    for idx in arms.values():
        narrowed.jnt_range[idx.joints, 0] += JOINT_LIMIT_MARGIN_RAD
        narrowed.jnt_range[idx.joints, 1] -= JOINT_LIMIT_MARGIN_RAD
    return narrowed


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


#: Minimum distance of the left cutter (blades, claws) from its own forearm [m] (the
#: IK adds :data:`TRACKING_MARGIN_M`). Unwatched, the cutter folded onto its forearm on
#: most cut reaches from home (easy colour seeds: contact at ~2.5 s): the contact
#: stalled wrist_1 at its force limit while the other joints went on, and the tool
#: site swung at up to 1.15 m/s with a 0.6-0.7 m/s command. 8 mm (the right hand's)
#: held the easy demo truss's cut back (17 s -> 23 s cycle, an earlier session).
CUTTER_SELF_DISTANCE_M: float = 0.002
#: Minimum distance of an arm's links and tool bodies from the fruit of a hanging truss
#: [m] (the IK adds :data:`TRACKING_MARGIN_M`): a truss hangs welded to its stem, so an
#: arm that leans on its fruit crushes them (hundreds of newtons measured, integration
#: notes 18). Every geom of the watched arms counts, the hand's fingers (their leaf
#: grasps and their way home pressed fruit at 60-150 N: colour copick seeds 0-49,
#: uncrushed harvests moderate 16 -> 22 of 50, hard 21 -> 25, the same harvests) and the
#: cutter's claws (on the top fruit as the cut's approach ended, 50-110 N: 45/33/34 ->
#: 49/36/37, the same harvests; integration notes 20) too.
FRUIT_CLEARANCE_M: float = 0.002
#: The arms kept off the fruit: the hand, whose work is the leaves (its leaf grasps
#: ploughed through trusses to the leaf behind them: 100-660 N). The cutter's arm only
#: off the truss it cuts (:data:`TARGET_FRUIT_ARMS`): kept off every truss, its forearm
#: must pass a sibling's fruit on a two-truss plant and the default scene's cuts stop
#: short (integration notes 20).
FRUIT_CLEAR_ARMS: tuple[str, ...] = ("right",)
#: Arms whose wrist and tool (the bodies under :data:`WRIST_ROOT`: the wrist links, the
#: housing, blades and claws) are kept off the trusses of the other plants too
#: (``wrist_fruit`` pairs), though not their upper arm and forearm. While the arm cuts,
#: the trusses of the plant it cuts on are spared (:meth:`DualArmIK.watch_target_fruit`:
#: its wrist must pass a sibling truss's fruit on its way to a lower one's peduncle).
#: In rows of 3 plants the cutter's wrist links and housing pressed the next plant's
#: truss at 150-850 N while it cut and went home; so kept: rows (mixed seeds 0-23) 28 ->
#: 30 of 72 trusses harvested with no fruit crushed, the summed truss fruit force 11020
#: -> 6144 N, one-plant episodes identical (integration notes 22 and 23).
FRUIT_CLEAR_WRIST_ARMS: tuple[str, ...] = ("left",)
#: The arm link (without arm prefix) whose subtree is an arm's "wrist and tool".
WRIST_ROOT: tuple[str, ...] = ("wrist_1_link",)
#: The arms kept off the fruit of the truss they work on only (``arm_target_fruit``
#: pairs, see :meth:`DualArmIK.watch_target_fruit`): the cutter's, from a cut until that
#: truss is cut or the arm is home again. Its links, housing and claws then stay off
#: that truss, not off its neighbours, which a cut's forearm may brush.
TARGET_FRUIT_ARMS: tuple[str, ...] = ("left",)
#: Links (without arm prefix) of an arm that a body its tool carries (a cut truss) is
#: kept off (``held_self`` pairs, :meth:`DualArmIK.watch_held`): the carried truss
#: swung into the cutter's own upper arm on the way to the bin (64-133 N, colour
#: moderate 24 and 34).
HELD_CLEAR_LINKS: tuple[str, ...] = ("upper_arm_link", "forearm_link")
#: Minimum distances per kind of watched pair [m]: between the arms; between an arm
#: and the robot's own base, torso and head; between an arm's links and the rigid
#: plant/greenhouse parts; between a tool (which must work close to the stem) and them.
PAIR_MIN_DISTANCES: dict[str, float] = {
    "arm_fruit": FRUIT_CLEARANCE_M,
    "arm_target_fruit": FRUIT_CLEARANCE_M,
    "wrist_fruit": FRUIT_CLEARANCE_M,
    "held_self": FRUIT_CLEARANCE_M,
    "held_fruit": FRUIT_CLEARANCE_M,
    "arm_arm": MIN_DISTANCE_M,
    "arm_body": 0.005,
    "arm_rigid": MIN_DISTANCE_M,
    "tool_rigid": 0.005,
    "tool_self": 0.005,
    "cutter_self": CUTTER_SELF_DISTANCE_M,
}
#: Links (without arm prefix) of the right arm that its hand is watched against (the
#: wrist links next to the tool are not: they cannot reach it).
_SELF_LINKS: tuple[str, ...] = ("shoulder_link", "upper_arm_link", "forearm_link")
#: The link (without arm prefix) the left cutter is watched against (``cutter_self``):
#: its cutting poses fold it within a few mm of its forearm.
_CUTTER_SELF_LINKS: tuple[str, ...] = ("forearm_link",)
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


def fruit_geoms(model: mujoco.MjModel) -> tuple[int, ...]:
    """Collision geoms the arms keep off: each truss's fruit and its rachis.

    The fruit (``.../fruit{k}``), and the rachis (``.../rachis``) too: an arm pushing
    it turned the welded truss into the arm's other parts (a finger on the rachis at
    10-40 N, then on a fruit at 86 N, moderate 4; colour copick seeds 0-49: no fruit
    crushed 49/36/37 -> 49/40/40, harvested 49/43/41 -> 49/44/42; integration notes
    20). The peduncle stays free: the blades and claws work there.
    """
    cats = classify_geoms(model)
    return tuple(
        g
        for g in range(model.ngeom)
        if _is_collision_geom(model, g)
        and (cats[g] == FRUIT or _name(model, mujoco.mjtObj.mjOBJ_GEOM, g).endswith("/rachis"))
    )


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
    link against the torso they are fixed to. ``tool_self`` keeps the right hand off its own
    arm's shoulder, upper arm and forearm (it could otherwise rub its own forearm);
    ``cutter_self`` keeps the left cutter off its own forearm.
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
    own_links = {
        a: tuple(
            g
            for g in links[a]
            if _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
            in {f"{a}/{n}" for n in _SELF_LINKS}
        )
        for a in ARMS
    }
    cutter_links = tuple(
        g
        for g in links["left"]
        if _name(model, mujoco.mjtObj.mjOBJ_BODY, int(model.geom_bodyid[g]))
        in {f"left/{n}" for n in _CUTTER_SELF_LINKS}
    )
    watched_body = {
        a: tuple(
            g
            for g in arms[a].geoms
            if not _is_under(model, int(model.geom_bodyid[g]), _MOUNT_BODIES, a)
            or _is_under(model, int(model.geom_bodyid[g]), ("upper_arm_link",), a)
        )
        for a in ARMS
    }
    fruit = fruit_geoms(model)
    wrist = {
        a: tuple(
            g for g in arms[a].geoms if _is_under(model, int(model.geom_bodyid[g]), WRIST_ROOT, a)
        )
        for a in ARMS
    }
    groups = {
        "arm_target_fruit": itertools.chain(
            *(itertools.product(arms[a].geoms, fruit) for a in TARGET_FRUIT_ARMS)
        ),
        "arm_fruit": itertools.chain(
            *(itertools.product(arms[a].geoms, fruit) for a in FRUIT_CLEAR_ARMS)
        ),
        "wrist_fruit": itertools.chain(
            *(itertools.product(wrist[a], fruit) for a in FRUIT_CLEAR_WRIST_ARMS)
        ),
        "arm_arm": itertools.product(arms["left"].geoms, arms["right"].geoms),
        "arm_body": itertools.chain(*(itertools.product(watched_body[a], body) for a in ARMS)),
        "arm_rigid": itertools.chain(*(itertools.product(links[a], rigid) for a in ARMS)),
        "tool_rigid": itertools.chain(*(itertools.product(tool[a], rigid) for a in ARMS)),
        "tool_self": itertools.product(tool["right"], own_links["right"]),
        "cutter_self": itertools.product(tool["left"], cutter_links),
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


def candidate_model(
    model: mujoco.MjModel, pairs: Sequence[tuple[int, int]], margin: float
) -> mujoco.MjModel:
    """A copy of ``model`` whose collision pipeline proposes the watched pairs only.

    The copy's ``contype``/``conaffinity`` bits encode the pair list: geoms with the
    same set of partners form a class, and each pair of classes that is watched gets a
    bit of its own (set in one class's ``contype`` and the other's ``conaffinity``), so
    :func:`mujoco.mj_collision` on it tests exactly the watched pairs (every other geom
    gets no bits). The parent filter and the exclude list are off, every contact margin
    is ``margin``, and boxes watched against boxes become capsules that contain them: a
    pair closer than ``margin`` yields at least one contact. With more
    than 32 class pairs every watched geom collides with every other (a superset: the
    caller filters). Kinematics are the model's own; only collision fields differ.
    Candidates are only proposed: the caller measures each with ``mj_geomDistance``.

    Args:
        model: The scene's model.
        pairs: Watched geom id pairs.
        margin: Contact margin of every pair [m] (at least the largest detection
            distance).
    """
    q = copy.deepcopy(model)
    partners: dict[int, set[int]] = {}
    for a, b in pairs:
        partners.setdefault(int(a), set()).add(int(b))
        partners.setdefault(int(b), set()).add(int(a))
    classes: dict[frozenset[int], int] = {}
    geom_class = {g: classes.setdefault(frozenset(p), len(classes)) for g, p in partners.items()}
    class_pairs = sorted({tuple(sorted((geom_class[a], geom_class[b]))) for a, b in pairs})
    contype = np.zeros(model.ngeom, dtype=np.int64)
    conaffinity = np.zeros(model.ngeom, dtype=np.int64)
    if len(class_pairs) <= 32:
        bit_ct: dict[int, int] = {}
        bit_ca: dict[int, int] = {}
        for k, (ca_, cb_) in enumerate(class_pairs):
            bit_ct[ca_] = bit_ct.get(ca_, 0) | (1 << k)
            bit_ca[cb_] = bit_ca.get(cb_, 0) | (1 << k)
        for g, c in geom_class.items():
            contype[g] = bit_ct.get(c, 0)
            conaffinity[g] = bit_ca.get(c, 0)
    else:  # no scene of the project has that many (tested with a made-up pair list)
        for g in geom_class:
            contype[g] = conaffinity[g] = 1
    # Stored as C ints (bit 31 wraps to the sign bit, the same bits).
    q.geom_contype[:] = contype.astype(np.uint32).view(np.int32)
    q.geom_conaffinity[:] = conaffinity.astype(np.uint32).view(np.int32)
    q.body_contype[:] = 0
    q.body_conaffinity[:] = 0
    for g in geom_class:
        b = int(model.geom_bodyid[g])
        q.body_contype[b] |= q.geom_contype[g]
        q.body_conaffinity[b] |= q.geom_conaffinity[g]
    # MuJoCo's box-box routine misses some separated pairs well inside the margin
    # (measured: a claw 23 mm from the torso gave no contact at any margin), so of each
    # watched box-box pair the smaller box becomes the capsule about its z axis that
    # contains it (same centre and frame): a looser test, never a missed pair (checked
    # in tests/test_executor.py, as are the other shape pairs).
    boxes = {g for g in geom_class if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX}
    capsules: set[int] = set()
    for a, b in pairs:
        if a in boxes and b in boxes and not {a, b} & capsules:
            capsules.add(min((a, b), key=lambda g: float(model.geom_rbound[g])))
    for g in capsules:
        hx, hy, hz = (float(v) for v in model.geom_size[g])
        r = float(np.hypot(hx, hy))
        q.geom_type[g] = mujoco.mjtGeom.mjGEOM_CAPSULE
        q.geom_size[g] = [r, hz, 0.0]
        q.geom_aabb[g] = [*model.geom_aabb[g, :3], r, r, hz + r]
        q.geom_rbound[g] = hz + r
    q.geom_margin[:] = margin
    q.geom_gap[:] = 0.0
    q.opt.o_margin = margin
    q.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_OVERRIDE
    q.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    q.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    q.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    if q.nexclude:
        q.exclude_signature[:] = 0  # world with itself: never a candidate
    return q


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
        direct: Per pair, whether it is measured on every evaluation rather than
            proposed by the candidate model (default: none).
        watch_measured: Per pair, whether its measured distance counts when
            :meth:`rows` is given the simulated state (default: every pair).
        jacobian_bodies: Per geom, the body whose Jacobian its nearest point moves
            with, where that is not its own (a carried truss's fruit: the tool's).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        pairs: Sequence[tuple[int, int]],
        min_distances: Sequence[float],
        pair_arms: Sequence[frozenset[str]],
        gain: float,
        detection_distance: float,
        direct: Sequence[bool] | None = None,
        watch_measured: Sequence[bool] | None = None,
        jacobian_bodies: Mapping[int, int] | None = None,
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
        # A pair enters the QP within its minimum distance plus the detection margin.
        self._detect = np.minimum(self._dmin + DETECTION_MARGIN_M, detection_distance)
        self._ft2 = np.empty(6)
        self._pair_arms = list(pair_arms)
        self._active = np.ones(len(self._pairs), dtype=bool)
        #: Per pair, whether it is measured on every evaluation instead of proposed by
        #: the candidate model (a few pairs whose geoms would split the candidate
        #: model's classes past its 32 bits).
        self._direct = np.zeros(len(self._pairs), dtype=bool)
        if direct is not None:
            self._direct[:] = np.asarray(direct, dtype=bool)
        #: Per pair, whether its measured distance counts (see :meth:`rows`).
        self._watch_measured = np.ones(len(self._pairs), dtype=bool)
        if watch_measured is not None:
            self._watch_measured[:] = np.asarray(watch_measured, dtype=bool)
        self._measured_scratch: mujoco.MjData | None = None
        #: The model whose collision pipeline proposes candidate pairs (see
        #: :func:`candidate_model`): every pair closer than its detection distance
        #: (plus :data:`_CANDIDATE_SLACK_M`) gives at least one contact there.
        self.candidate_model = candidate_model(
            model,
            [tuple(p) for p, d in zip(self._pairs.tolist(), self._direct, strict=True) if not d],
            float(np.max(self._detect, initial=0.0)) + _CANDIDATE_SLACK_M,
        )
        self._ngeom = int(model.ngeom)
        self._driven_cache: dict[frozenset[str], _DrivenPairs] = {}
        self._sel = self._driven_pairs(frozenset(ARMS))
        self._bodies = model.geom_bodyid.tolist()
        # A carried geom's rows move with the tool body that holds it.
        for g, body in (jacobian_bodies or {}).items():
            self._bodies[g] = int(body)
        self._jac1 = np.empty((3, model.nv))
        self._jac2 = np.empty((3, model.nv))
        self._fromto_1 = self._fromto[:3]  # nearest point on the first geom [m]
        self._fromto_2 = self._fromto[3:]  # ... and on the second

    def _driven_pairs(self, arms: frozenset[str]) -> _DrivenPairs:
        """The pairs involving ``arms``, indexed by their geoms."""
        sel = self._driven_cache.get(arms)
        if sel is None:
            mask = np.array([bool(pa & arms) for pa in self._pair_arms], dtype=bool)
            idx = np.flatnonzero(mask)
            ng = self._ngeom
            index: dict[int, int] = {}
            for k, (a, b) in enumerate(self._pairs[idx].tolist()):
                index[a * ng + b] = index[b * ng + a] = k
            sel = _DrivenPairs(
                mask=mask,
                pairs=[(int(a), int(b)) for a, b in self._pairs[idx]],
                index=index,
                detect_list=[float(x) for x in self._detect[idx]],
                dmin_list=[float(x) for x in self._dmin[idx]],
                direct=[int(k) for k in np.flatnonzero(self._direct[idx])],
                measured_list=self._watch_measured[idx].tolist(),
                any_measured=bool(np.any(self._watch_measured[idx])),
            )
            self._driven_cache[arms] = sel
        return sel

    def candidates(self, data: mujoco.MjData) -> list[int]:
        """Indices (into the driven pairs, ascending) of the pairs that may be in range.

        One :func:`mujoco.mj_collision` of :attr:`candidate_model` on ``data`` (its
        kinematics computed): its broad, mid and narrow phases in C replace a box test
        per pair. Overwrites ``data``'s contacts. The pairs measured directly (the
        ``direct`` ones) are always among them.
        """
        mujoco.mj_collision(self.candidate_model, data)
        ncon = data.ncon
        direct = self._sel.direct
        if not ncon:
            return list(direct)
        index = self._sel.index
        ng = self._ngeom
        found = set(direct)
        for g1, g2 in data.contact.geom[:ncon].tolist():
            k = index.get(g1 * ng + g2)
            if k is not None:
                found.add(k)
        return sorted(found)

    def _with_measured_candidates(self, near: list[int], measured: mujoco.MjData) -> list[int]:
        """``near`` and the watched-measured pairs that may be in range in ``measured``.

        An arm pushed far off its command (a fruit back-driving the cutter arm's wrist
        70 mm, hard 41) can bring a pair into range that is out of it as commanded.
        The candidate model's collision runs on scratch data at the measured
        configuration (``measured``'s own contacts stay as they are).
        """
        scratch = self._measured_scratch
        if scratch is None:
            scratch = self._measured_scratch = mujoco.MjData(self.candidate_model)
        scratch.qpos[:] = measured.qpos
        mujoco.mj_kinematics(self.candidate_model, scratch)
        found = self.candidates(scratch)
        watched = self._sel.measured_list
        extra = [k for k in found if watched[k]]
        if not extra:
            return near
        return sorted(set(near).union(extra))

    def set_driven(self, arms: frozenset[str]) -> None:
        """Evaluate only the pairs that involve one of ``arms``."""
        self._sel = self._driven_pairs(arms)
        self._active = self._sel.mask

    def compute_qp_inequalities(
        self, configuration: mink.Configuration, dt: float
    ) -> mink.limits.Constraint:
        """Rows ``-n^T J dq <= gain (d - d_min) / dt`` of the pairs within range."""
        g, h = self.rows(configuration.data, dt, None)
        if not len(h):
            return mink.limits.Constraint()
        return mink.limits.Constraint(G=g, h=h)

    def rows(
        self,
        data: mujoco.MjData,
        dt: float,
        cols: np.ndarray | None,
        measured: mujoco.MjData | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Constraint rows ``(G, h)`` over the dof columns ``cols`` (None: every dof).

        The candidates come from one ``mj_collision`` (:meth:`candidates`); each is
        then measured with ``mj_geomDistance``, as mink does. With ``measured`` (the
        simulated state, which lags the commanded one), a pair's margin is the smaller
        of its commanded and measured distances, for the pairs whose measured distance
        is watched (arm-arm): an arm pushed off its command cannot eat it either, and
        such a pair measured closer than its minimum gets a negative bound: the driven
        arm opens it (:data:`RECOVERY_SPEED_M_S`). Both distances keep the minimum plus
        the tracking margin (the measured state is a period old, and a pushed arm goes
        on moving; against the bare minimum the 50-seed moderate run harvested one
        truss fewer). Pairs in range as measured only are candidates too
        (:meth:`_with_measured_candidates`).
        """
        model = self.model
        ncol = model.nv if cols is None else len(cols)
        sel = self._sel
        if not len(sel.pairs):
            return np.zeros((0, ncol)), np.zeros(0)
        near = self.candidates(data)
        watched = sel.measured_list if measured is not None else None
        if watched is not None and sel.any_measured:
            near = self._with_measured_candidates(near, measured)
        if not near:
            return np.zeros((0, ncol)), _NO_BOUNDS
        rows, ub = [], []
        fromto, ft2, normal = self._fromto, self._ft2, self._normal
        p1, p2 = self._fromto_1, self._fromto_2
        jac1, jac2 = self._jac1, self._jac2
        bodies = self._bodies
        for i in near:
            g1, g2 = sel.pairs[i]
            detect = sel.detect_list[i]
            dist = mujoco.mj_geomDistance(model, data, g1, g2, detect, fromto)
            measured_dist = None
            if watched is not None and watched[i]:
                measured_dist = mujoco.mj_geomDistance(model, measured, g1, g2, detect, ft2)
            if dist >= detect - 1e-12:
                if measured_dist is None or measured_dist >= detect - 1e-12:
                    continue
                # (in range as measured only: the commanded pair's nearest points)
                dist = mujoco.mj_geomDistance(model, data, g1, g2, 1.0, fromto)
            # The contact normal's Jacobian (as mink's compute_contact_normal_jacobian),
            # negated for a pair apart (the normal negated first: the same numbers).
            np.subtract(p2, p1, out=normal)
            mujoco.mju_normalize3(normal)
            if dist >= 0:
                np.negative(normal, out=normal)
            mujoco.mj_jac(model, data, jac2, None, p2, bodies[g2])
            mujoco.mj_jac(model, data, jac1, None, p1, bodies[g1])
            jac2 -= jac1
            row = normal.dot(jac2)  # (the product ``@`` gives, without the ufunc's dispatch)
            dmin = sel.dmin_list[i]
            bound = self.gain * (dist - dmin) / dt if dist > dmin else 0.0
            if measured_dist is not None:
                # As measured too, and opened when under the minimum.
                short = dmin - measured_dist
                if short > 0.0:
                    bound = -min(self.gain * short / dt, RECOVERY_SPEED_M_S * dt)
                else:
                    bound = min(bound, -self.gain * short / dt)
            ub.append(bound)
            rows.append(row if cols is None else row.take(cols))
        if not rows:
            return np.zeros((0, ncol)), np.zeros(0)
        return np.array(rows), np.array(ub)


@dataclass(frozen=True)
class _DrivenQP:
    """Constants of the reduced IK QP for one set of driven arms.

    Attributes:
        cols: Dof columns of the driven arm joints (arms in ``ARMS`` order).
        qadr: Their qpos addresses.
        offsets: Per driven arm, the first of its 6 columns in ``cols``.
        q_lo: Joint lower limits [rad].
        q_hi: Joint upper limits [rad].
        vmax_dt: Largest joint step per control period [rad].
        posture: Posture target of the columns [rad].
        eye: Identity matrix of the columns' size.
        neg_vmax_dt: ``-vmax_dt``.
        upper: Scratch bounds of the QP, simple bounds first, then one per pair.
        lower: Likewise; the pairs' rows have no lower bound.
        sense: Constraint types of the QP (all inequalities; daqp does not write it).
        no_rows: A constraint matrix with no rows.
        hess: Scratch Hessian of the QP (rewritten whole on every solve).
        c: Scratch linear term of the QP.
        blocks: Per driven arm, its 6 x 6 block of ``hess`` and 6 entries of ``c``
            (views).
        upper_cols: The simple-bound part of ``upper`` (a view).
        lower_cols: The simple-bound part of ``lower`` (a view).
        dt: The control period [s], one per column (array operands where a scalar
            would do: the same numbers, a cheaper ufunc call).
        posture_w2: The posture cost squared, one per column.
        cfg_gain: The configuration-limit gain, one per column.
    """

    cols: np.ndarray
    qadr: np.ndarray
    offsets: dict[str, int]
    q_lo: np.ndarray
    q_hi: np.ndarray
    vmax_dt: np.ndarray
    posture: np.ndarray
    eye: np.ndarray
    neg_vmax_dt: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    sense: np.ndarray
    no_rows: np.ndarray
    hess: np.ndarray
    c: np.ndarray
    blocks: dict[str, tuple[np.ndarray, np.ndarray]]
    upper_cols: np.ndarray
    lower_cols: np.ndarray
    dt: np.ndarray
    posture_w2: np.ndarray
    cfg_gain: np.ndarray


@dataclass(frozen=True)
class _DrivenPairs:
    """The watched pairs of one set of driven arms, prepared for :meth:`rows`.

    Attributes:
        mask: Which of all pairs involve a driven arm.
        pairs: The pairs' geom ids.
        index: ``g1 * ngeom + g2`` (either order) to the pair's index in ``pairs``.
        detect_list: Detection distance of each pair [m].
        dmin_list: Minimum distance of each pair (with the tracking margin) [m].
        direct: Indices (into ``pairs``, ascending) of the pairs measured on every
            evaluation (not proposed by the candidate model).
        measured_list: Per pair, whether its measured distance counts (see
            :meth:`PairCollisionLimit.rows`).
        any_measured: Whether any pair's measured distance counts.
    """

    mask: np.ndarray
    pairs: list[tuple[int, int]]
    index: dict[int, int]
    detect_list: list[float]
    dmin_list: list[float]
    direct: list[int]
    measured_list: list[bool]
    any_measured: bool


@dataclass(frozen=True)
class _FrameViews:
    """Views one arm's frame residual reads and writes (the IK's scratch data, buffers).

    Attributes:
        site: Tool site id.
        xmat: The site's world rotation (row-major 9) in the IK's data.
        xpos: The site's world position [m] in the IK's data.
        frame_quat: Quaternion part of the site-pose buffer (wxyz).
        frame_pos: Position part of the site-pose buffer [m].
        target_quat: Quaternion part of the target-pose buffer (wxyz).
        target_pos: Position part of the target-pose buffer [m].
        jac_pos: Translational rows of the Jacobian buffer.
        jac_rot: Rotational rows of the Jacobian buffer.
        jac_cols: The arm's 6 columns of the Jacobian buffer.
    """

    site: int
    xmat: np.ndarray
    xpos: np.ndarray
    frame_quat: np.ndarray
    frame_pos: np.ndarray
    target_quat: np.ndarray
    target_pos: np.ndarray
    jac_pos: np.ndarray
    jac_rot: np.ndarray
    jac_cols: np.ndarray


class DualArmIK:
    """One differential-IK solve per control period for the arms being driven.

    Args:
        model: The MuJoCo model.
        control_dt: Control period in [s].
        joint_speed_limits: Per joint name, the largest joint speed [rad/s]; every
            arm joint must have one.
        min_distance: Minimum distance kept between arms and from rigid parts [m].
        collision_gain: Gain of mink's collision-avoidance limit in (0, 1]; default
            :data:`COLLISION_STEP_FRACTION` times ``control_dt``.
        detection_distance: Distance at which a geom pair enters the limit [m].
        posture: Posture target (full qpos), e.g. the home keyframe.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        control_dt: float,
        joint_speed_limits: Mapping[str, float],
        min_distance: float = MIN_DISTANCE_M,
        collision_gain: float | None = None,
        detection_distance: float = DETECTION_DISTANCE_M,
        posture: np.ndarray | None = None,
    ) -> None:
        if not control_dt > 0:
            raise IKError(f"control_dt must be > 0 [s], got {control_dt}")
        if collision_gain is None:
            collision_gain = COLLISION_STEP_FRACTION * float(control_dt)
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
        #: Per arm, its frame task's negated cost, as a vector and as a column.
        self._neg_cost = {arm: (-t.cost, -t.cost[:, None]) for arm, t in self.frame_tasks.items()}
        self.posture_task = mink.PostureTask(model, cost=POSTURE_COST)
        self.posture_task.set_target(model.qpos0 if posture is None else posture)
        self.pair_groups = collision_pairs(model, self.arms)
        #: Candidate ``arm_target_fruit`` pairs (watched only while their fruit's truss
        #: is an arm's target: :meth:`watch_target_fruit`).
        self.target_fruit_pairs: list[tuple[int, int]] = self.pair_groups.pop(
            "arm_target_fruit", []
        )
        self.pair_groups["arm_target_fruit"] = []
        #: Candidate ``wrist_fruit`` pairs (watched unless their fruit's truss is
        #: spared while a cut runs: :meth:`watch_target_fruit`).
        self.wrist_fruit_pairs: list[tuple[int, int]] = list(
            self.pair_groups.get("wrist_fruit", [])
        )
        self.pair_groups["held_self"] = []
        self.pair_groups["held_fruit"] = []
        #: The fruit (and rachis) geoms still hanging on their plants (unwatched ones
        #: leave): what a carried truss is kept off (``held_fruit``).
        self._fruit = frozenset(fruit_geoms(model))
        self._hanging_fruit: set[int] = set(self._fruit)
        #: Per carried geom, the arm that carries it and the tool body its collision
        #: rows move with (:meth:`watch_held`).
        self._carried: dict[int, tuple[str, int]] = {}
        self.min_distances = dict(PAIR_MIN_DISTANCES)
        self.min_distances["arm_arm"] = self.min_distances["arm_rigid"] = float(min_distance)
        self.pairs = [
            (a, b, self.min_distances[k]) for k, ps in self.pair_groups.items() for a, b in ps
        ]
        if not self.pairs:
            raise IKError("no geom pairs for the collision limit: no arm or rigid-part geoms")
        self._collision_args = (collision_gain, detection_distance)
        self._build_collision_limit()
        self.collision_gain = float(collision_gain)
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(_narrowed(model, self.arms), gain=CONFIGURATION_LIMIT_GAIN),
            mink.VelocityLimit(model, {n: joint_speed_limits[n] for n in arm_joint_names}),
            self.collision_limit,
        ]
        self.min_distance = float(min_distance)
        self._freeze: dict[frozenset[str], mink.DofFreezingTask] = {}
        # Per-dof data of the reduced QP (arm dofs; hinges, so qpos and dof match).
        nv = model.nv
        self._qadr_of_dof = np.zeros(nv, dtype=int)
        self._q_lo = np.full(nv, -np.inf)
        self._q_hi = np.full(nv, np.inf)
        self._vmax = np.full(nv, np.inf)
        for arm in ARMS:
            idx = self.arms[arm]
            self._qadr_of_dof[idx.dofadr] = idx.qadr
            self._q_lo[idx.dofadr] = idx.lower + JOINT_LIMIT_MARGIN_RAD
            self._q_hi[idx.dofadr] = idx.upper - JOINT_LIMIT_MARGIN_RAD
            self._vmax[idx.dofadr] = [joint_speed_limits[f"{arm}/{j}"] for j in ARM_JOINTS]
        self._posture_q = np.array(model.qpos0 if posture is None else posture, dtype=float)
        self._posture_w = POSTURE_COST
        self._cfg_gain = CONFIGURATION_LIMIT_GAIN
        # Each arm's dofs are contiguous (checked): its Jacobian columns are a slice.
        self._dofs: dict[str, slice] = {}
        for arm in ARMS:
            d = self.arms[arm].dofadr
            if not np.array_equal(d, np.arange(d[0], d[0] + len(d))):
                raise IKError(f"the {arm} arm's dofs {d.tolist()} are not contiguous")
            self._dofs[arm] = slice(int(d[0]), int(d[0]) + len(d))
        self._frame = np.empty(7)
        self._target = np.empty(7)
        data = self.configuration.data
        # Per arm, its own site Jacobian buffer: the tool-step bound
        # (:meth:`_cap_tool_steps`) reads the translational rows the frame task wrote.
        self._arm_jac = {arm: np.empty((6, nv)) for arm in ARMS}
        self._frame_views = {
            arm: _FrameViews(
                site=self.arms[arm].site,
                xmat=data.site_xmat[self.arms[arm].site],
                xpos=data.site_xpos[self.arms[arm].site],
                frame_quat=self._frame[:4],
                frame_pos=self._frame[4:],
                target_quat=self._target[:4],
                target_pos=self._target[4:],
                jac_pos=self._arm_jac[arm][:3],
                jac_rot=self._arm_jac[arm][3:],
                jac_cols=self._arm_jac[arm][:, self._dofs[arm]],
            )
            for arm in ARMS
        }
        # The arms whose frame task ran in the last solve (their Jacobians are current).
        self._jac_current: Mapping[str, object] = {}
        self._jac_site_scratch = np.empty((3, nv))
        # Per arm, its columns of the translational rows: of its frame task's Jacobian,
        # and of the scratch one (views).
        self._arm_jp = {arm: self._arm_jac[arm][:3, self._dofs[arm]] for arm in ARMS}
        self._scratch_jp = {arm: self._jac_site_scratch[:, self._dofs[arm]] for arm in ARMS}
        self._driven: dict[frozenset[str], _DrivenQP] = {}
        # The collision rows of the last solve (for a re-solve with tool-step rows).
        self._last_rows: tuple[np.ndarray, np.ndarray] = (np.zeros((0, 0)), _NO_BOUNDS)
        # The driven set and its QP per (target arms, joint-step arms), as given.
        self._driven_keys: dict[tuple[tuple[str, ...], tuple[str, ...]], tuple] = {}

    def _build_collision_limit(self) -> None:
        model = self.model
        collision_gain, detection_distance = self._collision_args
        geom_arm = {g: arm for arm in ARMS for g in self.arms[arm].geoms}
        geom_arm.update({g: arm for g, (arm, _) in self._carried.items()})
        # The cutter_self pairs would split the candidate model's geom classes past
        # its 32 bits (measured: 20 -> 33 class pairs): measured on every evaluation.
        direct = set(self.pair_groups.get("cutter_self", ()))
        # The arm-arm pairs' measured distances count too (solve's and driven_velocity's
        # ``measured``): one arm can be pushed off its command (an idle hand dragged by
        # the leaf it holds, moderate 25) while the QP holds the other off the command
        # alone. Within one arm or against a rigid part the arm's own servo lag is the
        # tracking margin's (counting those too lost two more moderate seeds of 50).
        arm_arm = set(self.pair_groups.get("arm_arm", ()))
        self.collision_limit = PairCollisionLimit(
            model,
            [(a, b) for a, b, _ in self.pairs],
            [d + TRACKING_MARGIN_M for _, _, d in self.pairs],
            [frozenset(geom_arm[g] for g in (a, b) if g in geom_arm) for a, b, _ in self.pairs],
            collision_gain,
            detection_distance,
            direct=[(a, b) in direct for a, b, _ in self.pairs],
            watch_measured=[(a, b) in arm_arm for a, b, _ in self.pairs],
            jacobian_bodies={g: body for g, (_, body) in self._carried.items()},
        )

    def watch_target_fruit(self, geoms: Sequence[int], spared: Sequence[int] = ()) -> bool:
        """Watch the :data:`TARGET_FRUIT_ARMS` against these fruit geoms only.

        ``geoms`` are the fruit of the truss the cutter works on (empty: none);
        ``spared`` the fruit its wrist and tool may pass while it does (the trusses of
        the plant it cuts on: ``wrist_fruit`` pairs with them are not watched; ``geoms``
        are spared too, the whole arm keeps off them). The collision limit is rebuilt
        when the sets change (a few ms: once per cut). Returns whether they changed
        (the executor then re-indexes its pairs).
        """
        want = {int(g) for g in geoms}
        spare = want | {int(g) for g in spared}
        groups = {
            "arm_target_fruit": [
                p for p in self.target_fruit_pairs if p[0] in want or p[1] in want
            ],
            "wrist_fruit": [
                p for p in self.wrist_fruit_pairs if p[0] not in spare and p[1] not in spare
            ],
        }
        if all(groups[k] == self.pair_groups.get(k, []) for k in groups):
            return False
        # A target pair can be a wrist pair before (the cutter's wrist on that fruit):
        # every old pair leaves before the new ones come.
        old = {p for kind in groups for p in self.pair_groups.get(kind, [])}
        self.pairs = [(a, b, d) for a, b, d in self.pairs if (a, b) not in old]
        for kind, pairs in groups.items():
            self.pairs += [(a, b, self.min_distances[kind]) for a, b in pairs]
            self.pair_groups[kind] = pairs
        self._rebuild_collision_limit()
        return True

    def watch_held(self, arm: str, geoms: Sequence[int], tool_body: int) -> bool:
        """Keep the fruit ``arm``'s tool now carries (``geoms``) off what they could hit.

        The carried geoms' collision rows move with ``tool_body`` (the body the hold
        welds them to: their Jacobian is the tool's at their points), so the carrying
        arm keeps them off its own :data:`HELD_CLEAR_LINKS` (``held_self``) and off
        the fruit still hanging on the plants (``held_fruit``), and the two arms
        share the other arm's pairs with them (``arm_fruit``). Until the body is let
        go (:meth:`unwatch_geoms`). Returns whether the pairs changed.
        """
        held = {int(g) for g in geoms} & self._fruit
        if not held:
            return False
        links = [
            g
            for g in self.arms[arm].geoms
            if _name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[g]))
            in {f"{arm}/{n}" for n in HELD_CLEAR_LINKS}
        ]
        others = sorted(self._hanging_fruit - held)
        groups = {
            "held_self": list(itertools.product(sorted(held), links)),
            "held_fruit": list(itertools.product(sorted(held), others)),
        }
        known = {(a, b) for a, b, _ in self.pairs}
        for kind, ps in groups.items():
            pairs = sorted({(min(a, b), max(a, b)) for a, b in ps} - known)
            self.pair_groups[kind] = sorted(set(self.pair_groups[kind]).union(pairs))
            self.pairs += [(a, b, self.min_distances[kind]) for a, b in pairs]
            known.update(pairs)
        self._carried.update({g: (arm, int(tool_body)) for g in held})
        self._hanging_fruit -= held
        self._rebuild_collision_limit()
        return True

    def carried_geoms(self, arm: str) -> list[int]:
        """The geoms ``arm``'s tool carries whose pairs are watched (:meth:`watch_held`)."""
        return [g for g, (a, _) in self._carried.items() if a == arm]

    def _rebuild_collision_limit(self) -> None:
        """A new collision limit over :attr:`pairs`, in :attr:`limits` too.

        The reduced QPs are built again (their buffers are sized by the pair count).
        """
        self._driven.clear()
        self._driven_keys.clear()
        prev = self.collision_limit
        self._build_collision_limit()
        self.limits = [self.collision_limit if lim is prev else lim for lim in self.limits]

    def unwatch_geoms(self, geoms: Sequence[int], arms: Sequence[str] | None = None) -> bool:
        """Stop watching the pairs of ``geoms`` (a cut truss's fruit) with ``arms``' geoms.

        A detached truss moves with the claws or lies in the bin: its fruit are no
        obstacle the arm that carries them can keep clear of (the claws carry them
        along), while the other arm still can (the hand's way home passed through a
        carried truss at 90-225 N). ``arms`` None: with every geom. Returns whether a
        pair was dropped (the executor then re-indexes its pairs).
        """
        drop = {int(g) for g in geoms}
        if arms is None:
            other: set[int] | None = None
        else:
            other = {int(g) for a in arms for g in self.arms[a].geoms}

        def dropped(a: int, b: int) -> bool:
            if a in drop:
                return other is None or b in other
            if b in drop:
                return other is None or a in other
            return False

        if arms is None:
            self._hanging_fruit -= drop
            for g in drop:
                self._carried.pop(g, None)
        self.target_fruit_pairs = [(a, b) for a, b in self.target_fruit_pairs if not dropped(a, b)]
        self.wrist_fruit_pairs = [(a, b) for a, b in self.wrist_fruit_pairs if not dropped(a, b)]
        kept = [(a, b, d) for a, b, d in self.pairs if not dropped(a, b)]
        if len(kept) == len(self.pairs):
            return False
        self.pairs = kept
        self.pair_groups = {
            k: [(a, b) for a, b in ps if not dropped(a, b)] for k, ps in self.pair_groups.items()
        }
        self._rebuild_collision_limit()
        return True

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

    def _driven_qp(self, driven: frozenset[str]) -> _DrivenQP:
        """Per-set-of-driven-arms constants of the reduced QP (cached)."""
        qp = self._driven.get(driven)
        if qp is None:
            arms = [a for a in ARMS if a in driven]
            cols = np.concatenate([self.arms[a].dofadr for a in arms])
            n = len(cols) + len(self.pairs)
            lower = np.full(n, -1e30)  # rows have no lower bound
            upper = np.empty(n)
            hess = np.empty((len(cols), len(cols)))
            c = np.empty(len(cols))
            offsets = {a: 6 * k for k, a in enumerate(arms)}
            qp = _DrivenQP(
                cols=cols,
                qadr=self._qadr_of_dof[cols].copy(),
                offsets=offsets,
                q_lo=self._q_lo[cols].copy(),
                q_hi=self._q_hi[cols].copy(),
                vmax_dt=self._vmax[cols] * self.dt,
                posture=self._posture_q[self._qadr_of_dof[cols]].copy(),
                eye=np.eye(len(cols)),
                neg_vmax_dt=-(self._vmax[cols] * self.dt),
                upper=upper,
                lower=lower,
                sense=np.zeros(n, dtype=np.int32),
                no_rows=np.zeros((0, len(cols))),
                hess=hess,
                c=c,
                blocks={a: (hess[o : o + 6, o : o + 6], c[o : o + 6]) for a, o in offsets.items()},
                upper_cols=upper[: len(cols)],
                lower_cols=lower[: len(cols)],
                dt=np.full(len(cols), self.dt),
                posture_w2=np.full(len(cols), self._posture_w * self._posture_w),
                cfg_gain=np.full(len(cols), self._cfg_gain),
            )
            self._driven[driven] = qp
        return qp

    def _arm_frame_residual(
        self, arm: str, pos: np.ndarray, quat: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """The FrameTask residual of one arm over its own 6 dof columns.

        The same quantities :meth:`mink.FrameTask.compute_qp_residual` forms (right
        minus error in the tool frame, body Jacobian through ``jlog``, cost weights and
        the Levenberg-Marquardt term), evaluated with mink's native Lie-group ops on the
        arm's columns only (the tool site does not depend on any other dof that is
        driven: the other arm's columns of its Jacobian are zero).
        """
        task = self.frame_tasks[arm]
        if _lie is None:  # pragma: no cover - pure-Python mink: its own (slower) path
            task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3(quat), pos))
            wj, we, mu = task.compute_qp_residual(self.configuration)
            return wj[:, self._dofs[arm]], we, mu
        v = self._frame_views[arm]
        frame, target = self._frame, self._target
        xmat = v.xmat
        mujoco.mju_mat2Quat(v.frame_quat, xmat)
        v.frame_pos[:] = v.xpos
        v.target_quat[:] = quat
        v.target_pos[:] = pos
        mujoco.mj_jacSite(self.model, self.configuration.data, v.jac_pos, v.jac_rot, v.site)
        jac_local = _lie.se3_rotation_adjoint_from_xmat(xmat) @ v.jac_cols
        error = _lie.se3_rminus(target, frame)
        jacobian = _lie.se3_jlog(_lie.se3_inverse_multiply(target, frame)) @ jac_local
        # cost * (-gain * error) and cost * -jacobian, with the signs folded into the
        # negated cost (exact: a negation commutes with every rounding; gain 1).
        neg_cost, neg_cost_col = self._neg_cost[arm]
        if task.gain == 1.0:
            weighted_error = neg_cost * error
        else:  # pragma: no cover - the executor's frame tasks keep mink's gain 1
            weighted_error = task.cost * (-task.gain * error)
        mu = task.lm_damping * float(weighted_error.dot(weighted_error))
        return neg_cost_col * jacobian, weighted_error, mu

    def solve(
        self,
        q: np.ndarray,
        targets: Mapping[str, tuple[np.ndarray, np.ndarray]],
        joint_steps: Mapping[str, np.ndarray] | None = None,
        measured: mujoco.MjData | None = None,
    ) -> np.ndarray:
        """Joint velocity [rad/s or m/s per dof, shape (nv,)] towards the targets.

        The QP is mink's (:meth:`solve_reference` builds it with
        :func:`mink.solve_ik`): the frame tasks of the driven arms, the posture task,
        the configuration, velocity and collision limits, every other dof frozen. Here
        the frozen dofs are eliminated instead of constrained (the same optimum), so
        daqp solves a QP over the 6 or 12 driven arm joints only, with the joint limits
        as simple bounds; :func:`tests.test_executor_ik` checks both agree. The
        Hessian and linear term are summed per arm block (each task's Jacobian is zero
        outside its arm's columns).

        Args:
            q: Configuration to linearise about (full qpos; the arm joints hold the
                commanded positions).
            targets: Per driven arm, the tool target ``(position [m], quat wxyz)``.
            joint_steps: Per arm moved in joint space (a joint path, a stop), the
                wanted joint displacement over this period [rad]: tracked with
                :data:`JOINT_STEP_COST` under the same limits, so a joint-space move
                also keeps the minimum distances. Arms in neither are frozen.
            measured: The simulated state, when the pairs' measured distances should
                also count (see :meth:`PairCollisionLimit.rows`).
        """
        qp, x = self._solve_columns(q, targets, joint_steps, measured)
        v = np.zeros(self.model.nv)
        if x is not None:
            v.put(qp.cols, x / self.dt)
        return v

    def driven_velocity(
        self,
        q: np.ndarray,
        targets: Mapping[str, tuple[np.ndarray, np.ndarray]],
        joint_steps: Mapping[str, np.ndarray] | None = None,
        step_bounds: tuple[np.ndarray, np.ndarray] | None = None,
        tool_step_max: Mapping[str, float] | None = None,
        measured: mujoco.MjData | None = None,
    ) -> np.ndarray | None:
        """:meth:`solve`'s velocity of the driven arm joints only [rad/s].

        The joints of the arms in ``targets`` or ``joint_steps``, in ``ARMS`` order, 6
        each (what ``solve(...).take(dofadr)`` gives); None where :meth:`solve` gives
        zeros (no solution). ``step_bounds`` (lower, upper) [rad], in the same order
        and each containing 0, further bound each joint's step in the QP (the
        executor's tracking and acceleration bounds: inside the QP, the step it gives
        still keeps the minimum distances, a step clipped after it may not).
        ``tool_step_max`` (per arm, [m]) bounds the step of each arm's tool site over the
        period (:meth:`_cap_tool_steps`). ``measured`` (the simulated state): the
        pairs' measured distances count too (:meth:`PairCollisionLimit.rows`).
        """
        qp, x = self._solve_columns(q, targets, joint_steps, measured, step_bounds)
        if x is not None and tool_step_max:
            x = self._cap_tool_steps(qp, x, tool_step_max)
        return None if x is None else x / qp.dt

    def _cap_tool_steps(
        self, qp: _DrivenQP, x: np.ndarray, tool_step_max: Mapping[str, float]
    ) -> np.ndarray:
        """The QP's step ``x`` with each arm's tool-site step at most ``tool_step_max``.

        A frame task with gain 1 asks for the whole tracking error in one period: an
        arm that a limit held off its reference (a collision row, a tracking bound)
        then catches up faster than the reference moves, and past the tool speed cap
        (measured: a 0.87 m/s plan commanded at 1.03 m/s). Where an arm's tool step
        ``J_p dq`` is longer than its bound, the QP is solved again with one more row,
        ``u^T J_p dq <= bound`` along that step's direction ``u`` (up to
        :data:`TOOL_STEP_PASSES` times: the optimum under every other limit, as short
        as the bound asks); a step still over it after that is scaled down (every
        bound contains 0 and a row with a non-negative right-hand side keeps holding
        for a shorter step; a recovery row, negative, then opens its pair less but
        still does not close it). ``J_p`` is the site's Jacobian at the linearisation
        point (the IK's data, set by :meth:`_solve_columns`).
        """
        data = self.configuration.data
        jacs: dict[str, np.ndarray] = {}
        extra_rows: list[np.ndarray] = []
        extra_ub: list[float] = []
        current = self._jac_current
        for solves in range(TOOL_STEP_PASSES + 1):
            over: list[tuple[str, float, float]] = []
            for arm, off in qp.offsets.items():
                limit = tool_step_max.get(arm)
                if limit is None:
                    continue
                jp = jacs.get(arm)
                if jp is None:
                    if arm in current:  # the frame task's Jacobian, at this same point
                        jp = jacs[arm] = self._arm_jp[arm].copy()
                    else:
                        full = self._jac_site_scratch
                        mujoco.mj_jacSite(self.model, data, full, None, self.arms[arm].site)
                        jp = jacs[arm] = self._scratch_jp[arm].copy()
                step = jp.dot(x[off : off + 6])  # (as ``@``: the same BLAS product)
                length = math.sqrt(float(step.dot(step)))
                if length > limit * (1.0 + 1e-9):
                    over.append((arm, length, limit))
                    row = np.zeros(len(qp.cols))
                    row[off : off + 6] = (step / length) @ jp
                    extra_rows.append(row)
                    extra_ub.append(float(limit))
            if not over:
                return x
            if solves == TOOL_STEP_PASSES:
                break
            solved = self._resolve_with_rows(qp, np.array(extra_rows), np.array(extra_ub))
            if solved is None:
                break
            x = solved
        scale = min(limit / length for _, length, limit in over)
        return x * scale

    def _resolve_with_rows(
        self, qp: _DrivenQP, rows: np.ndarray, ub: np.ndarray
    ) -> np.ndarray | None:
        """The last QP of :meth:`_solve_columns` again with ``rows @ dq <= ub`` added."""
        n = len(qp.cols)
        g, h = self._last_rows
        k = n + len(h)
        g_all = np.vstack([g, rows]) if len(h) else rows
        upper = np.concatenate([qp.upper[:k], ub])
        lower = np.concatenate([qp.lower[:k], np.full(len(ub), -1e30)])
        sense = np.zeros(len(upper), dtype=np.int32)
        x, _, flag, _ = daqp.solve(qp.hess, qp.c, g_all, upper, lower, sense)
        return None if flag < 1 else x

    def _solve_columns(
        self,
        q: np.ndarray,
        targets: Mapping[str, tuple[np.ndarray, np.ndarray]],
        joint_steps: Mapping[str, np.ndarray] | None,
        measured: mujoco.MjData | None,
        step_bounds: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[_DrivenQP, np.ndarray | None]:
        """The reduced QP's driven arms and its solution ``dq`` [rad] (None: none found)."""
        model = self.model
        data = self.configuration.data
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        joint_steps = joint_steps or {}
        key = (tuple(targets), tuple(joint_steps))
        found = self._driven_keys.get(key)
        if found is None:
            driven = frozenset(targets) | frozenset(joint_steps)
            found = self._driven_keys[key] = (driven, self._driven_qp(driven))
        driven, qp = found
        residuals = []
        mu = 0.0
        for arm, (pos, quat) in targets.items():
            j, e, m = self._arm_frame_residual(arm, pos, quat)
            residuals.append((arm, j, e))
            mu += m
        self._jac_current = targets if _lie is not None else {}
        # Posture task (identity Jacobian on the driven dofs; hinges, so q - q*), the
        # damping, then each arm's block of its frame task or joint step (written into
        # the driven set's buffers and their per-arm views: no array is allocated).
        qc = q.take(qp.qadr)
        p2 = self._posture_w * self._posture_w
        hess, c, blocks = qp.hess, qp.c, qp.blocks
        np.multiply(qp.eye, p2 + IK_DAMPING + mu, out=hess)
        np.subtract(qc, qp.posture, out=c)
        c *= qp.posture_w2  # (p2)
        for arm, j, e in residuals:
            h_arm, c_arm = blocks[arm]
            h_arm += j.T @ j
            c_arm -= e.dot(j)  # (as ``@``)
        w2 = _JOINT_STEP_W2
        for arm, step in joint_steps.items():
            h_arm, c_arm = blocks[arm]
            h_arm += _EYE6_W2
            c_arm -= w2 * np.asarray(step, dtype=float)
        # Configuration limit (mink's gain) and velocity limit as simple bounds on dq,
        # then the collision rows' bounds (buffers of the driven set; daqp copies them).
        n = len(qp.cols)
        upper = qp.upper_cols
        lower = qp.lower_cols
        np.subtract(qp.q_hi, qc, out=upper)
        upper *= qp.cfg_gain  # (gain)
        np.minimum(upper, qp.vmax_dt, out=upper)
        np.subtract(qp.q_lo, qc, out=lower)
        lower *= qp.cfg_gain
        np.maximum(lower, qp.neg_vmax_dt, out=lower)
        if step_bounds is not None:
            np.maximum(lower, step_bounds[0], out=lower)
            np.minimum(upper, step_bounds[1], out=upper)
        np.maximum(upper, lower, out=upper)  # a joint beyond its margin: back in, never infeasible
        self.collision_limit.set_driven(driven)
        g, h = self.collision_limit.rows(data, self.dt, qp.cols, measured)
        self._last_rows = (g, h)
        k = n + len(h)
        if len(h):
            qp.upper[n:k] = h
        else:
            g = qp.no_rows
        x, _, flag, _ = daqp.solve(hess, c, g, qp.upper[:k], qp.lower[:k], qp.sense[:k])
        if flag < 1 and len(h) and float(np.min(h)) < 0.0:
            # (a pair's recovery row that the other bounds cannot meet: no approach)
            np.maximum(qp.upper[n:k], 0.0, out=qp.upper[n:k])
            self._last_rows = (g, qp.upper[n:k].copy())
            x, _, flag, _ = daqp.solve(hess, c, g, qp.upper[:k], qp.lower[:k], qp.sense[:k])
        return qp, (None if flag < 1 else x)

    def solve_reference(
        self,
        q: np.ndarray,
        targets: Mapping[str, tuple[np.ndarray, np.ndarray]],
    ) -> np.ndarray:
        """The same step as :meth:`solve`, built and solved by :func:`mink.solve_ik`.

        Slower (the QP spans every dof of the scene, the frozen ones held by a
        :class:`mink.DofFreezingTask`); kept as the reference the fast path is tested
        against.
        """
        cfg = self.configuration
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
                damping=IK_DAMPING,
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
