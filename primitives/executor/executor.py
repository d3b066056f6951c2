"""The executor: performs motion primitives on both arms, non-blocking.

``submit`` validates a primitive (schema, semantic checks) and starts it on its arm;
``step`` advances one control period (IK at the control rate, physics substeps at the
model's timestep); ``poll`` returns a :class:`Result`; ``cancel`` decelerates the arm
smoothly and holds it. One primitive per arm at a time; both arms may run at once.

The robot moves only through its actuators: the IK gives joint velocities, which are
integrated into commanded joint positions written to the position actuators'
``data.ctrl``; tools are commanded through ``right/grip``, ``left/blade`` and
``left/claw``. ``qpos`` is never written after the reset. Every timer is in
simulated time.

No arm joint's command or servo target changes by more than its speed limit times
the control period, and a command never runs more than
:data:`TRACKING_BOUND_PERIODS` of that ahead of the measured joint, so a joint held
back (the tool rubbing its own forearm, a hand caught on a leaf) does not snap after
its command when it comes free.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np

from primitives.exceptions import HarvestBTError, InvalidCommandFileError, InvalidPrimitiveError
from primitives.executor.actions import RUNNERS, Action
from primitives.executor.arm import GRIP_ACTUATOR, ArmContext, quat_from_matrix
from primitives.executor.compliance import (
    ACCELERATION_PERIODS,
    GOVERNOR_SPEED_M_S,
    HELD_DRAG_SPEED_FRACTION,
    PUSH_SPEED_FRACTION,
    SERVO_RESPONSE_OFFSET,
    SERVO_RESPONSE_VELOCITY,
    SERVO_WINDOW_LEADS,
    PushGovernor,
    governor_feedback,
    servo_window,
    tool_speed_governor,
)
from primitives.executor.contacts import (
    ARM_CATEGORY,
    FRUIT_PRESS_WINDOW_S,
    ContactMonitor,
    FruitPressMonitor,
)
from primitives.executor.holds import HoldManager
from primitives.executor.ik import ARMS, MIN_DISTANCE_M, DualArmIK
from primitives.executor.result import CONTACT_KINDS, Reason, Result, Status, make_result
from primitives.executor.trajectory import SpeedProfile
from primitives.executor.trajectory import vector_norm as _norm
from primitives.executor.world import WorldIndex
from primitives.issues import Issue
from primitives.profile import RobotProfile
from primitives.validation import check_semantics, load_command_file, parse_primitive

#: Time the arm takes to stop after a cancel, per [rad/s] of its fastest joint [s].
STOP_TIME_PER_RAD_S: float = 0.25
#: Shortest stop [s].
MIN_STOP_S: float = 0.08
#: How far a commanded arm joint may run ahead of the measured one, in control periods
#: at the joint's speed limit. An obstructed joint (the tool rubbing its own forearm,
#: a hand caught on a leaf) otherwise falls behind a command that keeps going, and
#: snaps after it when freed (measured: wrist_1 0.098 rad in one 10 ms period, three
#: times its limit, in the example file's leaf grasp). Unobstructed tracking errors
#: stay under ~0.6 periods (measured over the example file).
TRACKING_BOUND_PERIODS: float = 0.75


#: The commanded tool site of an arm moves at most this fraction of the arm's tool speed
#: cap (``max_tool_speed_m_s``) per control period: the IK bounds its step
#: (:meth:`~primitives.executor.ik.DualArmIK.driven_velocity`'s ``tool_step_max``), so
#: an arm that a limit held off its reference does not catch up past the cap, and the
#: measured tool, which runs up to ~6 % ahead of its command over a period (the
#: shoulder servos at their force limit), stays under it.
TOOL_COMMAND_SPEED_FRACTION: float = 0.9
#: Reaches are planned to peak at no more than this fraction of the cap [1].
TOOL_PLAN_SPEED_FRACTION: float = 0.9


#: A held arm's command stays within this of its measured joints [rad] (it yields to a
#: push instead of winding up its servo).
HOLD_YIELD_RAD: float = 0.05

_NAN = float("nan")


class ArmBusyError(HarvestBTError):
    """A primitive was submitted to an arm that is still running one.

    Attributes:
        arm: The busy arm.
        running: The action it is running.
    """

    def __init__(self, arm: str, running: str) -> None:
        self.arm = arm
        self.running = running
        super().__init__(
            f"the {arm} arm is busy with '{running}': poll until it is done or cancel it "
            "first (one primitive per arm at a time)"
        )


class UnknownHandleError(HarvestBTError):
    """``poll`` or ``cancel`` got a handle this executor never issued."""


class ExecutorError(HarvestBTError):
    """The executor cannot work with this model (bad timestep, missing names)."""


@dataclass(frozen=True)
class Handle:
    """Ticket of a submitted primitive.

    Attributes:
        id: Sequence number, unique per executor.
        arm: The arm it runs on.
        action: Its action.
    """

    id: int
    arm: str
    action: str


@dataclass
class _Running:
    handle: Handle
    primitive: Any
    gen: Action
    t0: float
    contacts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(CONTACT_KINDS, 0))
    path: float = 0.0
    last_tcp: np.ndarray | None = None
    #: ``contacts`` as the read-only mapping results carry (None: to be rebuilt).
    contacts_view: MappingProxyType[str, int] | None = None


class Executor:
    """Performs motion primitives on both arms of a MuJoCo model.

    Args:
        model: The scene's model (robot names as in ``docs/contracts.md``).
        data: Its data, already reset (e.g. to the ``home`` keyframe).
        profile: Robot profile for the semantic checks, nominal speeds and places.
        control_dt: Control period [s]; a whole number of physics timesteps.
        min_distance: Minimum distance the IK keeps between arms and rigid parts [m].
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        profile: RobotProfile | None = None,
        control_dt: float = 0.01,
        min_distance: float = MIN_DISTANCE_M,
    ) -> None:
        self.model = model
        self.data = data
        self.profile = profile or RobotProfile.default()
        n_sub = control_dt / model.opt.timestep
        if n_sub < 1 or abs(n_sub - round(n_sub)) > 1e-6:
            raise ExecutorError(
                f"control_dt {control_dt} s must be a whole multiple of the model timestep "
                f"{model.opt.timestep} s"
            )
        self.n_substeps = int(round(n_sub))
        self.control_dt = float(control_dt)
        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
        home_qpos = model.key_qpos[key].copy() if key >= 0 else model.qpos0.copy()
        self.ik = DualArmIK(
            model,
            control_dt,
            joint_speed_limits=_velocity_limits(model),
            min_distance=min_distance,
            posture=home_qpos,
        )
        self._speed_limits = _velocity_limits(model)
        self.home_q = {a: home_qpos[self.ik.arms[a].qadr].copy() for a in ARMS}
        # Each tool's opening at the keyframe (its grip actuator's ``ctrl`` there; None
        # without a keyframe): ``home`` narrows an empty tool to it (actions.run_home).
        self.home_tool_width: dict[str, float | None] = {}
        for a in ARMS:
            act = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, GRIP_ACTUATOR[a])
            self.home_tool_width[a] = float(model.key_ctrl[key][act]) if key >= 0 <= act else None
        self.q_cmd = {a: data.qpos[self.ik.arms[a].qadr].copy() for a in ARMS}
        self.v_cmd = {a: np.zeros(6) for a in ARMS}
        self.ctx = {a: ArmContext(self, a) for a in ARMS}
        self._fk = mujoco.MjData(model)
        # Per arm: qpos addresses of the joints between the world and the arm, and the
        # home tool position for their last values (see _home_tcp).
        self._upstream_qadr: dict[str, np.ndarray] = {}
        self._home_tcp_cache: dict[str, tuple[bytes, np.ndarray]] = {}
        #: Per arm, the IK's watched pairs ``(geom, geom, min distance)`` it takes part in.
        self.arm_pairs: dict[str, list[tuple[int, int, float]]] = {}
        self._index_arm_pairs()
        #: Scratch state and per-arm geom ids of the transit planner (planner.py).
        self.planner_data = mujoco.MjData(model)
        self.planner_arm_geoms = {a: np.array(self.ik.arms[a].geoms, dtype=int) for a in ARMS}
        #: Fruit and rachis geoms (bodies ``plant*/truss*``): kept off a transit's path.
        self.planner_soft_geoms = np.array(
            [
                g
                for g in range(model.ngeom)
                if model.geom_contype[g] or model.geom_conaffinity[g]
                if "/truss" in (model.body(model.geom_bodyid[g]).name or "")
            ],
            dtype=int,
        )
        #: Arms whose grasps reach a far pre-grasp pose in joint space first.
        self.transit_planning: set[str] = {"right"}
        self._act_ids: dict[str, int] = {}
        self.shoulder_body = {a: model.body(f"{a}/shoulder_link").id for a in ARMS}
        self.arm_reach = {a: _arm_reach(model, a) for a in ARMS}
        robot_bodies = _robot_bodies(model)
        self.world = WorldIndex(model, robot_bodies)
        tool_bodies = {"right": model.body("right/hand").id, "left": model.body("left/cutter").id}
        self.holds = HoldManager(model, data, tool_bodies)
        self.contacts = ContactMonitor(model)
        #: The largest force the robot kept on each truss's fruit (scoring's crush check).
        self.fruit_press = FruitPressMonitor(
            model, self.contacts.categories, round(FRUIT_PRESS_WINDOW_S / self.control_dt)
        )
        # Each geom's body (_dragging_held).
        self._geom_body = model.geom_bodyid.copy()
        self._drag_speed = {a: HELD_DRAG_SPEED_FRACTION * self.joint_speed_limit(a) for a in ARMS}
        self.claw_site = model.site("left/claw_center").id
        #: Per arm, the bodies of the tool's fingers (claws), for the clamp test.
        self.finger_bodies = {
            "right": [model.body(f"right/finger_{k}_link").id for k in "ab"],
            "left": [model.body(f"left/claw_{k}_link").id for k in "ab"],
        }
        self._rail_q = model.jnt_qposadr[model.joint("base/rail").id]
        # Limited hinge/slide joints, clipped into range before each IK solve so that
        # mink's configuration limit stays feasible when physics pushes a passive
        # joint (a leaf hinge) slightly past its range.
        lim = model.jnt_limited.astype(bool) & (
            (model.jnt_type == mujoco.mjtJoint.mjJNT_HINGE)
            | (model.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE)
        )
        self._lim_adr = model.jnt_qposadr[lim]
        self._lim_lo = model.jnt_range[lim, 0] + 1e-9
        self._lim_hi = model.jnt_range[lim, 1] - 1e-9
        # Servo lead per arm joint [s]: (kv + joint damping) / kp of its position actuator.
        self._lead = {}
        self._ctrl_lo, self._ctrl_hi = {}, {}
        self._jac = np.empty((3, model.nv))
        for a in ARMS:
            acts = self.ik.arms[a].actuators
            kp = model.actuator_gainprm[acts, 0]
            kv = -model.actuator_biasprm[acts, 2]
            self._lead[a] = (kv + model.dof_damping[self.ik.arms[a].dofadr]) / kp
            self._ctrl_lo[a] = model.actuator_ctrlrange[acts, 0].copy()
            self._ctrl_hi[a] = model.actuator_ctrlrange[acts, 1].copy()
        # Per control period, the most a commanded joint (and its servo target) may
        # change [rad] (the joint speed limit), and how far the command may lead the
        # measured joint [rad] (TRACKING_BOUND_PERIODS of that).
        self._step_max = {a: self.joint_speed_limit(a) * self.control_dt for a in ARMS}
        self._track_bound = {a: TRACKING_BOUND_PERIODS * self._step_max[a] for a in ARMS}
        # The most an arm's commanded tool site moves per period [m].
        self._tool_step_max = {
            a: TOOL_COMMAND_SPEED_FRACTION
            * self.profile.arm(a).max_tool_speed_m_s
            * self.control_dt
            for a in ARMS
        }
        # Arms whose servo targets have not yet reached their held command.
        self._ctrl_settling = dict.fromkeys(ARMS, False)
        # Servo targets stay near the measured joints; pushed arms slow down
        # (primitives.executor.compliance).
        self._speed_limit = {a: self.joint_speed_limit(a) for a in ARMS}
        self.push = {a: PushGovernor() for a in ARMS}
        self._bundles: dict[tuple[str, ...], _ArmBundle] = {}
        # Scratch configuration of the IK, and the qpos addresses of both arms' joints.
        self._q_ik = np.empty(model.nq)
        self._sites = {a: self.ik.arms[a].site for a in ARMS}
        # Each arm's dofs as a slice (a view, no copy; hinges: contiguous like its qpos).
        self._arm_dofs = {a: _as_slice(self.ik.arms[a].dofadr) for a in ARMS}
        if any(sl is None for sl in self._arm_dofs.values()):
            raise ExecutorError("an arm's joints are not contiguous in qvel")
        # The tool speed governor's cheap bound: per joint, the most a unit step moves
        # the tool site [m/rad] (_tool_levers), the coast term's gain, the step it allows
        # (less a rounding margin: under it, the governor keeps the offsets as they are).
        # The waist (uncommanded; the arms' reactions turn it): its dof, and per arm a
        # bound on its axis's distance to the tool site times the period [m s].
        waist = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "torso/waist")
        self._waist_dof = int(model.jnt_dofadr[waist]) if waist >= 0 else None
        self._lever, self._waist_lever = _tool_levers(model, self.ik, waist, self.control_dt)
        self._coast_gain = SERVO_RESPONSE_VELOCITY * self.control_dt
        self._governor_step = GOVERNOR_SPEED_M_S * self.control_dt * (1.0 - 1e-6)
        # Per arm, the governor's feedback (compliance.governor_feedback): its factor,
        # (sim time, measured joints, predicted arm tool step [m]) of its last period,
        # and the step the cheap bound allows (the governor's, over the factor).
        self._governor_factor = dict.fromkeys(ARMS, 1.0)
        self._governor_last: dict[str, tuple[float, np.ndarray, float] | None] = dict.fromkeys(ARMS)
        self._governor_arm_step = dict.fromkeys(ARMS, self._governor_step)
        # Whether v_cmd[arm] is the zeros a held arm gets (not rebuilt every period),
        # and a held arm's servo window (compliance.servo_window at its speed limit).
        self._v_zero = dict.fromkeys(ARMS, False)
        self._hold_window = {
            a: SERVO_WINDOW_LEADS * self._lead[a] * self._speed_limit[a] for a in ARMS
        }
        self._dtcp = np.empty(3)
        self._cmd_qadr = np.concatenate([self.ik.arms[a].qadr for a in ARMS])
        # Per arm, its joints' qpos addresses as a slice (each arm's are contiguous).
        self._qslices = [(a, _as_slice(self.ik.arms[a].qadr)) for a in ARMS]
        if any(sl is None for _, sl in self._qslices):
            raise ExecutorError("an arm's joints are not contiguous in qpos")
        self._qslice = dict(self._qslices)
        # Per arm, the tool site's position in the simulated data (a view).
        self._tcp_view = {a: data.site_xpos[self.ik.arms[a].site] for a in ARMS}
        # (moving arms, commands, speeds, and the per-arm views of them) of the last
        # period in which several arms moved (see _command).
        self._last_cmd: tuple | None = None
        # Hold everything where it is: the arms' and tools' current commands.
        for a in ARMS:
            data.ctrl[self.ik.arms[a].actuators] = self.q_cmd[a]
        self._running: dict[str, _Running | None] = dict.fromkeys(ARMS)
        self._stopping: dict[str, tuple[np.ndarray, float, float] | None] = dict.fromkeys(ARMS)
        self._pending: dict[str, _Running | None] = dict.fromkeys(ARMS)
        self._results: dict[int, Result] = {}
        # Snapshot of a running primitive per handle, for repeated polls in one period.
        self._poll_cache: dict[int, tuple[float, Result]] = {}
        self._base_move: Handle | None = None
        # Pairs a base move can close: the arms against rigid parts (not each other).
        self._static_pairs = [
            (a, b, self.ik.min_distances[k])
            for k in ("arm_rigid", "tool_rigid")
            for a, b in self.ik.pair_groups[k]
        ]
        self.base_goal = 0.0  # rail goal of the last move_base [m]
        self._rail_v = model.jnt_dofadr[model.joint("base/rail").id]
        self._next_id = 0
        # IK solves so far (not timed here: a CPU clock read costs ~5 us on this class
        # of machine, more than a tenth of a solve; benchmarks/bench_executor.py times
        # them).
        self.ik_calls = 0
        mujoco.mj_forward(model, data)

    # -- public API -----------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    def busy(self, arm: str) -> bool:
        """Whether ``arm`` is running (or stopping after) a primitive, or the base moves."""
        return (
            self._running[arm] is not None
            or self._pending[arm] is not None
            or self._base_move is not None
        )

    def move_base(self, position: float, *, speed: float = 1.0) -> Handle:
        """Start the base towards rail ``position`` [m] (a ``move_base`` primitive).

        Returns its handle (poll it like any primitive). Both arms must be idle.
        """
        return self.submit(
            {"arm": "left", "action": "move_base", "rail": float(position), "speed": speed}
        )

    def submit(self, primitive: Any) -> Handle:
        """Validate a primitive and start it on its arm.

        Args:
            primitive: A primitive model or a dict as in a command file.

        Raises:
            InvalidPrimitiveError: The schema or a semantic check failed (issues list
                the JSON paths and reasons).
            ArmBusyError: The arm already runs a primitive.
        """
        p = parse_primitive(primitive)
        issues = check_semantics([p], self.profile, self.rail_position(), paths=[""])
        cutter = Issue("arm", "cut_and_grip needs the cutter-gripper: arm 'left'")
        if p.action == "cut_and_grip" and p.arm != "left" and cutter not in issues:
            issues.append(cutter)
        if issues:
            raise InvalidPrimitiveError(issues)
        arm = p.arm
        if self._base_move is not None:
            raise ArmBusyError(arm, "move_base")
        for a in ARMS if p.action == "move_base" else (arm,):
            if self._running[a] is not None or self._pending[a] is not None:
                busy = self._running[a] or self._pending[a]
                raise ArmBusyError(a, busy.handle.action if busy else "?")
        handle = Handle(self._next_id, arm, p.action)
        self._next_id += 1
        run = _Running(handle, p, RUNNERS[p.action](self.ctx[arm], p), self.sim_time)
        self._results[handle.id] = Result(Status.RUNNING, arm=arm, action=p.action)
        if p.action == "move_base":
            self._base_move = handle
        if self._stopping[arm] is not None:
            self._pending[arm] = run
        else:
            self._start(run)
        return handle

    def poll(self, handle: Handle) -> Result:
        """The primitive's current :class:`Result`."""
        try:
            result = self._results[handle.id]
        except (KeyError, AttributeError):
            raise UnknownHandleError(f"unknown handle {handle!r}") from None
        if result.status is not Status.RUNNING:  # (not result.done)
            return result
        run = self._running.get(handle.arm)
        if run is not None and run.handle.id == handle.id:
            now = self.data.time
            cached = self._poll_cache.get(handle.id)
            if cached is not None and cached[0] == now:
                return cached[1]
            snap = self._snapshot(run, Status.RUNNING, Reason.OK, "")
            self._poll_cache[handle.id] = (float(now), snap)
            return snap
        return result

    def cancel(self, handle: Handle) -> Result:
        """Cancel a running primitive: the arm decelerates smoothly and holds.

        Returns the (cancelled) result; cancelling a finished primitive changes
        nothing and returns its result.
        """
        result = self.poll(handle)
        arm = handle.arm
        pending = self._pending[arm]
        if pending is not None and pending.handle.id == handle.id:
            self._pending[arm] = None
            if self._base_move is not None and self._base_move.id == handle.id:
                self._base_move = None
            self._finish_result(pending, Status.CANCELLED, Reason.CANCELLED, "cancelled")
            return self._results[handle.id]
        run = self._running[arm]
        if result.done or run is None or run.handle.id != handle.id:
            return result
        run.gen.close()
        self._finish(arm, Status.CANCELLED, Reason.CANCELLED, "cancelled")
        self.stop_arm(arm)
        return self._results[handle.id]

    def step(self) -> None:
        """Advance one control period: actions, IK, actuator commands, physics."""
        now = float(self.data.time)  # (the actions do not advance it)
        running = self._running
        for arm in ARMS:
            run = running[arm]
            if run is None:
                continue
            try:
                next(run.gen)
            except StopIteration as stop:
                reason, detail = stop.value
                status = Status.SUCCEEDED if reason is Reason.OK else Status.FAILED
                self._finish(arm, status, reason, detail)
            except HarvestBTError as err:
                self._finish(arm, Status.FAILED, Reason.INVALID, str(err))
            else:
                if now - run.t0 > run.primitive.timeout_s:
                    run.gen.close()
                    self._finish(arm, Status.FAILED, Reason.TIMEOUT, "timed out")
                    self.stop_arm(arm)
        self._command()
        mujoco.mj_step(self.model, self.data, nstep=self.n_substeps)
        self._observe()

    def run(
        self, command_file: str | os.PathLike[str] | Any, max_sim_s: float = 600.0
    ) -> list[Result]:
        """Perform a command file, blocking; every primitive is checked before any moves.

        Primitives are performed in file order, one at a time. A failed primitive
        stops the run; the results list holds one result per primitive performed.

        Args:
            command_file: Path of a command file, or a :class:`CommandFile`.
            max_sim_s: Simulated-time budget of the whole run [s].

        Raises:
            CommandFileError: The file cannot be read or fails validation (nothing
                moved).
        """
        from primitives.models import CommandFile

        if isinstance(command_file, CommandFile):
            cf = command_file
            issues = check_semantics(cf, self.profile, self.rail_position())
            if issues:
                raise InvalidCommandFileError("<command file>", issues)
        else:
            cf = load_command_file(Path(command_file), self.profile, self.rail_position())
        results: list[Result] = []
        t_end = self.sim_time + max_sim_s
        for p in cf.primitives:
            h = self.submit(p)
            while not self.poll(h).done and self.sim_time < t_end:
                self.step()
            if not self.poll(h).done:
                self.cancel(h)
            r = self.poll(h)
            results.append(r)
            if not r.ok:
                break
        return results

    # -- helpers used by the actions -------------------------------------------------
    def rail_position(self) -> float:
        """The base's rail position along world y [m]."""
        return float(self.data.qpos[self._rail_q])

    def base_path_blocked(self, start: float, goal: float, step: float = 0.01) -> str:
        """Why sliding the base from ``start`` to ``goal`` [m] would collide, or "".

        Samples the rail every ``step`` [m] with the arms at their commanded joints and
        measures every watched pair against a rigid part or the robot's body.
        """
        fk = self._fk
        fk.qpos[:] = self.data.qpos
        for a in ARMS:
            fk.qpos[self.ik.arms[a].qadr] = self.q_cmd[a]
        ft = np.empty(6)
        n = int(np.ceil(abs(goal - start) / step)) + 1
        for rail in np.linspace(start, goal, n):
            fk.qpos[self._rail_q] = rail
            mujoco.mj_kinematics(self.model, fk)
            for a, b, dmin in self._static_pairs:
                d = mujoco.mj_geomDistance(self.model, fk, a, b, dmin + 0.01, ft)
                if d < dmin:
                    return (
                        f"at rail {rail:.3f} m the arms (held as they are) would come "
                        f"{d * 1000:.0f} mm between '{_geom_label(self.model, a)}' and "
                        f"'{_geom_label(self.model, b)}' (minimum {dmin * 1000:.0f} mm): "
                        "move the arms first"
                    )
        return ""

    def rail_velocity(self) -> float:
        """The base's speed along the rail [m/s]."""
        return float(self.data.qvel[self._rail_v])

    def actuator_id(self, name: str) -> int:
        """Id of an actuator by name (cached)."""
        i = self._act_ids.get(name)
        if i is None:
            i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if i < 0:
                names = [self.model.actuator(k).name for k in range(self.model.nu)]
                raise ExecutorError(f"actuator '{name}' does not exist. Available: {names}")
            self._act_ids[name] = i
        return i

    def tool_range(self, actuator: str) -> tuple[float, float]:
        """Control range of a tool actuator."""
        lo, hi = self.model.actuator_ctrlrange[self.actuator_id(actuator)]
        return float(lo), float(hi)

    def set_tool(self, actuator: str, value: float) -> None:
        """Command a tool actuator (clipped to its range)."""
        lo, hi = self.tool_range(actuator)
        self.data.ctrl[self.actuator_id(actuator)] = min(max(float(value), lo), hi)

    def speed_profile(self, arm: str, scale: float) -> SpeedProfile:
        """The arm's two-phase speed profile at ``scale`` times nominal."""
        a = self.profile.arm(arm)
        return SpeedProfile(
            nominal=a.nominal_speed_m_s,
            scale=scale,
            cap=TOOL_PLAN_SPEED_FRACTION * a.max_tool_speed_m_s,
        )

    def joint_speed_limit(self, arm: str) -> np.ndarray:
        """Joint speed limits of the arm's joints [rad/s]."""
        from primitives.executor.ik import ARM_JOINTS

        return np.array([self._speed_limits[f"{arm}/{j}"] for j in ARM_JOINTS])

    def commanded_tool_pose(self, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose of the commanded joint positions."""
        fk = self._fk
        fk.qpos[:] = self.data.qpos
        for a in ARMS:
            fk.qpos[self.ik.arms[a].qadr] = self.q_cmd[a]
        mujoco.mj_kinematics(self.model, fk)
        s = self.ik.arms[arm].site
        return fk.site_xpos[s].copy(), quat_from_matrix(fk.site_xmat[s].reshape(3, 3))

    def arm_blocked(self, arm: str, margin: float = 0.005) -> bool:
        """Whether a watched geom pair of ``arm`` is within the minimum distance + margin."""
        return self.pairs_within(self.data, arm, margin)

    def blocked_by(self, arm: str, margin: float = 0.005) -> tuple[str, ...]:
        """Kinds of ``arm``'s watched pairs within their minimum distance + ``margin``.

        Nearest to its minimum first (each kind once): what the collision limit holds
        the arm off now (``arm_target_fruit``, ``arm_rigid``, ...; the keys of
        :data:`~primitives.executor.ik.PAIR_MIN_DISTANCES`).
        """
        kind_of = {p: k for k, ps in self.ik.pair_groups.items() for p in ps}
        fromto = np.empty(6)
        near: dict[str, float] = {}
        for a, b, dmin in self.arm_pairs[arm]:
            limit = dmin + margin
            dist = mujoco.mj_geomDistance(self.model, self.data, a, b, limit, fromto)
            if dist < limit:
                kind = kind_of.get((a, b)) or kind_of.get((b, a)) or "other"
                near[kind] = min(near.get(kind, np.inf), dist - dmin)
        return tuple(sorted(near, key=near.__getitem__))

    def pairs_within(self, data: mujoco.MjData, arm: str, margin: float) -> bool:
        """Whether a watched pair of ``arm`` in ``data`` is within its minimum + ``margin``.

        ``data`` is the simulated state or a scratch configuration (the planner's).
        """
        fromto = np.empty(6)
        for a, b, dmin in self.arm_pairs[arm]:
            limit = dmin + margin
            if mujoco.mj_geomDistance(self.model, data, a, b, limit, fromto) < limit:
                return True
        return False

    def stop_arm(self, arm: str) -> None:
        """Decelerate the arm's commanded joints smoothly to rest, then hold."""
        self.ctx[arm].hold()
        v0 = self.v_cmd[arm].copy()
        duration = max(MIN_STOP_S, STOP_TIME_PER_RAD_S * float(np.max(np.abs(v0))))
        self._stopping[arm] = (v0, self.sim_time, duration)

    def hinges_of(self, body: int) -> list[int]:
        """Limited hinge joints of a body (a leaf's hinge)."""
        return self.world.hinges_of(body)

    def cut_points(self) -> dict[int, np.ndarray]:
        """Cut point of every truss still attached to its plant [m]."""
        out = {}
        for t in self.world.trusses:
            welds = self.world.truss_welds.get(t, [])
            if welds and not any(self.data.eq_active[e] for e in welds):
                continue
            if self.world.peduncles.get(t):
                out[t] = self.world.cut_point(self.data, t)
        return out

    def peduncle_axis(self, truss: int) -> np.ndarray:
        """Unit axis of the truss's peduncle in the world."""
        a, b = self.world.peduncle_segment(self.data, truss)
        v = b - a
        return v / np.linalg.norm(v)

    def peduncle_geoms(self, truss: int) -> list[int]:
        """Peduncle geoms of the truss."""
        return self.world.peduncles.get(truss, [])

    def leaf_geoms(self) -> list[int]:
        """Geoms of every leaf."""
        return self.world.leaf_geoms

    def detach_truss(self, truss: int, carrier: str | None = None) -> None:
        """Cut: switch off the truss's peduncle weld(s).

        The IK stops keeping the ``carrier`` arm (the cutter, whose claws hold it; None:
        every arm) off the truss's fruit; the other arm stays off them until the truss
        is let go (:meth:`unwatch_body`).
        """
        for e in self.world.truss_welds.get(truss, []):
            self.data.eq_active[e] = 0
        geoms = self._body_geoms(truss)
        if self.ik.unwatch_geoms(geoms, arms=None if carrier is None else (carrier,)):
            self._pairs_changed()

    def watch_held(self, arm: str, body: int) -> None:
        """Keep the fruit of ``body``, which ``arm``'s tool now holds, clear as it is carried.

        See :meth:`DualArmIK.watch_held`: until it is let go (:meth:`unwatch_body`).
        """
        if self.ik.watch_held(arm, self._body_geoms(body), self.holds.tool_bodies[arm]):
            self._pairs_changed()

    def unwatch_body(self, body: int) -> None:
        """Stop keeping any arm off ``body``'s geoms (a truss let go, or fallen)."""
        if self.ik.unwatch_geoms(self._body_geoms(body)):
            self._pairs_changed()

    def let_go(self, arm: str) -> int | None:
        """Switch off ``arm``'s hold; returns the body it held, or None.

        Its contacts count again, and no arm is kept off it any more (:meth:`unwatch_body`).
        """
        body = self.holds.detach(arm)
        self.contacts.set_ignored(arm, [])
        if body is not None:
            self.unwatch_body(int(body))
        return body

    def _body_geoms(self, body: int) -> np.ndarray:
        """Geom ids of ``body``."""
        return np.flatnonzero(self.model.geom_bodyid == body)

    def watch_cut_target(self, truss: int | None) -> None:
        """Keep the cutter's arm off this truss's fruit (None: off no truss's).

        See :data:`~primitives.executor.ik.TARGET_FRUIT_ARMS`: from a cut until the
        truss is cut (:meth:`detach_truss` drops its pairs) or the arm is home. Until
        then its wrist and tool may pass the fruit of the other trusses on that plant
        (:data:`~primitives.executor.ik.FRUIT_CLEAR_WRIST_ARMS`), not the other plants'.
        """
        geoms: list[int] = []
        spared: list[int] = []
        if truss is not None:
            geoms = self._body_geoms(truss).tolist()
            for t in self.world.siblings(truss):
                spared += self._body_geoms(t).tolist()
        if self.ik.watch_target_fruit(geoms, spared):
            self._pairs_changed()

    def _pairs_changed(self) -> None:
        """The IK's pair list changed: re-index the arms' pairs, drop cached tool pairs."""
        self._index_arm_pairs()
        for ctx in self.ctx.values():
            ctx.forget_tool_pairs()

    def _index_arm_pairs(self) -> None:
        """Per arm, the IK's watched pairs it takes part in (again after unwatching)."""
        for a in ARMS:
            geoms = set(self.ik.arms[a].geoms).union(self.ik.carried_geoms(a))
            self.arm_pairs[a] = [p for p in self.ik.pairs if p[0] in geoms or p[1] in geoms]

    def in_place(self, place: str, body: int) -> bool:
        """Whether ``body``'s centre of mass rests inside the named place (the bin's box)."""
        box = self.world.bin_box(self.data) if place == "bin" else None
        pos = self.data.xipos[body]
        if box is None:
            target = np.asarray(self.profile.places[place])
            return bool(np.linalg.norm(pos[:2] - target[:2]) < 0.15)
        lo, hi = box
        return bool(np.all(pos[:2] >= lo[:2]) and np.all(pos[:2] <= hi[:2]) and pos[2] <= hi[2])

    def lowest_point(self, body: int) -> float:
        """Height of the lowest point of ``body``'s geoms (bounding spheres) [m]."""
        geoms = np.flatnonzero(self.model.geom_bodyid == body)
        if not len(geoms):
            return float(self.data.xpos[body][2])
        return float(np.min(self.data.geom_xpos[geoms, 2] - self.model.geom_rbound[geoms]))

    def place_rim(self, place: str) -> float:
        """Height of the named place's rim (the bin's walls) [m]; its own height otherwise."""
        box = self.world.bin_box(self.data) if place == "bin" else None
        if box is None:
            return float(self.profile.places[place][2])
        return float(box[1][2])

    # -- internals ------------------------------------------------------------------
    def _start(self, run: _Running) -> None:
        run.t0 = self.sim_time
        run.last_tcp = self.data.site_xpos[self.ik.arms[run.handle.arm].site].copy()
        self._running[run.handle.arm] = run

    def _finish(self, arm: str, status: Status, reason: Reason, detail: str) -> None:
        run = self._running[arm]
        if run is None:
            return
        if self._base_move is not None and run.handle.id == self._base_move.id:
            self._base_move = None
            self.set_tool("base/rail", self.rail_position())  # hold where it is
        self._running[arm] = None
        self.ctx[arm].hold()
        self._finish_result(run, status, reason, detail)

    def _finish_result(self, run: _Running, status: Status, reason: Reason, detail: str) -> None:
        self._poll_cache.pop(run.handle.id, None)
        self._results[run.handle.id] = self._snapshot(run, status, reason, detail)

    def _snapshot(self, run: _Running, status: Status, reason: Reason, detail: str) -> Result:
        arm = run.handle.arm
        ctx = self.ctx[arm]
        pos_err = ang_err = _NAN
        st = ctx.last_status
        if st is not None and ctx.progress_target is not None:
            pos_err, ang_err = st.position_error_m * 1000.0, st.orientation_error_deg
        if run.handle.action == "move_base":
            pos_err = abs(self.rail_position() - self.base_goal) * 1000.0
            ang_err = 0.0
        elif run.handle.action == "home":
            pos_err = _norm(self._tcp_view[arm] - self._home_tcp(arm)) * 1000.0
        contacts = run.contacts_view
        if contacts is None:
            contacts = run.contacts_view = MappingProxyType(dict(run.contacts))
        blocked = self.blocked_by(arm) if reason is Reason.COLLISION else ()
        if blocked and detail:
            detail = f"{detail}; held off by {', '.join(blocked)}"
        return make_result(
            status,
            reason,
            pos_err,
            ang_err,
            float(self.data.time) - run.t0,
            run.path,
            contacts,
            self.holds.held_name(arm),
            arm,
            run.handle.action,
            "" if reason is Reason.OK else detail,
            blocked,
        )

    def _home_tcp(self, arm: str) -> np.ndarray:
        """Tool position of the arm at its home joints [m], the rest of the robot as it is.

        It depends on the joints between the world and the arm (rail, waist) only:
        cached for their current values (polls of a running ``home`` ask every period).
        """
        upstream = self._upstream_qadr.get(arm)
        if upstream is None:
            upstream = self._upstream_qadr[arm] = _upstream_qadr(
                self.model, self.model.site_bodyid[self.ik.arms[arm].site], self.ik.arms[arm]
            )
        key = self.data.qpos.take(upstream).tobytes()
        cached = self._home_tcp_cache.get(arm)
        if cached is not None and cached[0] == key:
            return cached[1]
        fk = self._fk
        fk.qpos[:] = self.data.qpos
        fk.qpos[self.ik.arms[arm].qadr] = self.home_q[arm]
        mujoco.mj_kinematics(self.model, fk)
        tcp = fk.site_xpos[self.ik.arms[arm].site].copy()
        self._home_tcp_cache[arm] = (key, tcp)
        return tcp

    def _command(self) -> None:
        """One IK solve for every arm that moves this period, then the actuator commands.

        Reaches give the IK a tool target; joint-space paths (home) and stops give it
        a joint step to track: every motion passes the collision and joint limits.
        """
        now = float(self.data.time)
        dt = self.control_dt
        targets: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        steps: dict[str, np.ndarray] = {}
        moved: list[str] = []
        q_cmd = self.q_cmd
        for arm in ARMS:
            ctx = self.ctx[arm]
            if ctx.reach is not None:
                targets[arm] = ctx.reach.ik_target(now + dt)
                moved.append(arm)
                continue
            if ctx.joint_path is not None:
                steps[arm] = ctx.joint_command(now + dt) - q_cmd[arm]
                moved.append(arm)
                continue
            stop = self._stopping[arm]
            if stop is not None:
                v0, t0, dur = stop
                tau = min((now + dt - t0) / dur, 1.0)
                if tau >= 1.0:
                    self._stopping[arm] = None
                    pending = self._pending[arm]
                    if pending is not None:
                        self._pending[arm] = None
                        self._start(pending)
                else:
                    steps[arm] = v0 * (1.0 - 3.0 * tau**2 + 2.0 * tau**3) * dt
                    moved.append(arm)
        if not moved:
            for arm in ARMS:
                self._hold_arm(arm)
            return
        moving = tuple(moved)
        b = self._bundles.get(moving)
        if b is None:
            b = self._bundles[moving] = _ArmBundle.of(self, moving)
        data = self.data
        # The IK linearises about the commanded arm joints, the rest as measured, the
        # limited joints clipped into range (so mink's configuration limit stays
        # feasible when physics pushes a passive joint, a leaf hinge, past its range).
        q = self._q_ik
        q[:] = data.qpos
        for arm, sl in self._qslices:
            q[sl] = q_cmd[arm]
        lim = q.take(self._lim_adr)
        np.maximum(lim, self._lim_lo, out=lim)
        np.minimum(lim, self._lim_hi, out=lim)
        q.put(self._lim_adr, lim)
        # The compliance rules' step bounds (compliance.step_bounds, in place): the
        # command stays within the tracking bound of the measured joint (``below`` and
        # ``above``, also the clip of the step below) and speeds up gradually.
        qm = data.qpos[b.qslice] if b.qslice is not None else data.qpos.take(b.qadr)
        # The moving arms' commands and speeds in one array each: the arrays the last
        # period's commands are views of, when the same arms moved then.
        last = self._last_cmd
        if len(moving) == 1:
            q_old, v_old = q_cmd[moving[0]], self.v_cmd[moving[0]]
        elif (
            last is not None
            and last[0] == moving
            and all(
                q_cmd[a] is last[3][k] and self.v_cmd[a] is last[4][k] for k, a in enumerate(moving)
            )
        ):
            q_old, v_old = last[1], last[2]
        else:
            q_old = np.concatenate([q_cmd[a] for a in moving])
            v_old = np.concatenate([self.v_cmd[a] for a in moving])
        # (Array operands where a scalar would do: the same numbers, a cheaper ufunc call.)
        below = qm - b.bound
        below -= q_old
        np.minimum(below, b.zero, out=below)
        above = qm + b.bound
        above -= q_old
        np.maximum(above, b.zero, out=above)
        prev = v_old * b.dt
        lower = np.minimum(prev, b.zero)
        lower -= b.room
        np.maximum(below, lower, out=lower)
        upper = np.maximum(prev, b.zero, out=prev)
        upper += b.room
        np.minimum(above, upper, out=upper)
        v = self.ik.driven_velocity(
            q, targets, steps, (lower, upper), self._tool_step_max, measured=data
        )
        self.ik_calls += 1
        self._command_joints(moving, b, v, qm, q_old, below, above)
        if len(moving) < len(ARMS):
            for arm in ARMS:
                if arm not in moving:
                    self._hold_arm(arm)

    def _hold_arm(self, arm: str) -> None:
        """Commands of an arm that does not move this period: it holds, and yields."""
        if not self._v_zero[arm]:
            self.v_cmd[arm] = np.zeros(6)
            self._v_zero[arm] = True
        self.push[arm].relax()
        # A held arm yields to a push: its command stays within HOLD_YIELD_RAD of
        # where the joints are, so a contact that pushed it cannot leave a wound-up
        # servo that snaps the joint back at several times its speed limit once the
        # contact lets go (measured 4.4x on a held truss pushed by the other hand).
        data = self.data
        qm = data.qpos[self._qslice[arm]]  # (read only: a view)
        q_cmd = self.q_cmd[arm]
        yielded = np.maximum(q_cmd, qm - HOLD_YIELD_RAD)
        np.minimum(yielded, qm + HOLD_YIELD_RAD, out=yielded)
        if np.count_nonzero(yielded != q_cmd):
            self.q_cmd[arm] = yielded
            self._ctrl_settling[arm] = True
        acts = self.ik.arms[arm].actuators
        ctrl = data.ctrl.take(acts)
        if not self._ctrl_settling[arm]:
            # Settled: nothing to do unless the servo target left the servo window
            # (compliance.servo_window) around the measured joint.
            window = self._hold_window[arm]
            inside = np.maximum(ctrl, qm - window)
            np.minimum(inside, qm + window, out=inside)
            if not np.count_nonzero(inside != ctrl) and not self._governed(arm, ctrl, qm):
                return
        # Held: its servo target goes on to the held command (no lead), at most at the
        # speed limit.
        lead, limit = self._lead[arm], self._speed_limit[arm]
        want = np.minimum(np.maximum(self.q_cmd[arm], self._ctrl_lo[arm]), self._ctrl_hi[arm])
        dmax = self._step_max[arm]
        ctrl = np.minimum(np.maximum(want, ctrl - dmax), ctrl + dmax)
        ctrl = servo_window(ctrl, qm, lead, limit)
        ctrl = qm + self._govern(arm, ctrl - qm)
        data.ctrl[acts] = ctrl
        self._ctrl_settling[arm] = bool(np.count_nonzero(np.abs(ctrl - want) > 1e-12))

    def _govern(self, arm: str, offset: np.ndarray) -> np.ndarray:
        """An arm's servo offsets (target minus measured) under the tool speed governor.

        ``compliance.tool_speed_governor`` with the tool site's Jacobian at the
        measured joints: the arm's predicted tool step over the next period stays
        under ``compliance.GOVERNOR_SPEED_M_S``.
        """
        dofs = self._arm_dofs[arm]
        data, dt = self.data, self.control_dt
        mujoco.mj_jacSite(self.model, data, self._jac, None, self._sites[arm])
        w = self._waist_dof
        drift = None
        if w is not None:
            drift = self._jac[:, w] * (float(data.qvel[w]) * dt)
        jac = self._jac[:, dofs]
        qm = data.qpos[self._qslice[arm]]
        velocity = data.qvel[dofs]
        now = float(data.time)
        last = self._governor_last[arm]
        factor = self._governor_factor[arm]
        if last is None or now - last[0] > 1.5 * dt:
            factor = 1.0  # (not governed in the last period: no measured step to go on)
        elif now - last[0] > 0.5 * dt:
            moved = float(np.linalg.norm(jac @ (qm - last[1])))
            factor = governor_feedback(factor, moved, last[2], dt)
        # (else: called again in the same period; the factor stands)
        self._governor_factor[arm] = factor
        self._governor_arm_step[arm] = self._governor_step / factor
        out = tool_speed_governor(
            offset, velocity, jac, dt, GOVERNOR_SPEED_M_S / factor, drift=drift
        )
        step = SERVO_RESPONSE_OFFSET * out
        step += self._coast_gain * velocity
        self._governor_last[arm] = (now, qm.copy(), float(np.linalg.norm(jac @ step)))
        return out

    def _waist_bound(self, arm: str) -> float:
        """Bound on the tool step the waist's motion adds over a period [m]."""
        if self._waist_dof is None:
            return 0.0
        return self._waist_lever[arm] * abs(float(self.data.qvel[self._waist_dof]))

    def _governed(self, arm: str, ctrl: np.ndarray, qm: np.ndarray) -> bool:
        """Whether the governor would shrink a held arm's servo offsets."""
        offset = ctrl - qm
        if float(np.max(np.abs(offset))) < 1e-4:
            return False
        step = SERVO_RESPONSE_OFFSET * offset
        step += self._coast_gain * self.data.qvel[self._arm_dofs[arm]]
        np.abs(step, out=step)
        if float(step @ self._lever[arm]) + self._waist_bound(arm) <= self._governor_arm_step[arm]:
            return False  # (the bound: the governor would keep them)
        return self._govern(arm, offset) is not offset

    def _dragging_held(self, moving: tuple[str, ...]) -> tuple[str, ...] | None:
        """The moving arms that drag the body the other, held, arm's tool holds.

        A held body (a leaf) is fixed to the holding tool; an arm that pushes it drags
        the holding arm through the hold (hard 50: the cutter arm's wrist on the held
        leaf back-drove the right wrist past its motor's 28 N m, its tool at 1.08 m/s).
        An arm drags it while it touches the body and a joint of the holding arm moves
        faster than ``compliance.HELD_DRAG_SPEED_FRACTION`` of its speed limit (a held
        arm stands still); it then slows as a pushed arm does
        (``compliance.PushGovernor``).

        Returns:
            Those arms, or None (the common case: no held arm holds a body, or no
            moving arm touches it).
        """
        held = self.holds.held
        if len(moving) == len(ARMS) or held[ARMS[0]] is None and held[ARMS[1]] is None:
            return None
        data = self.data
        ncon = data.ncon
        if ncon == 0:
            return None
        out = None
        for arm in moving:
            other = ARMS[1] if arm == ARMS[0] else ARMS[0]
            body = held[other]
            if body is None:
                continue
            # (only while the holding arm is being moved: it stands still when held)
            speed = np.abs(data.qvel[self._arm_dofs[other]])
            if not np.count_nonzero(speed > self._drag_speed[other]):
                continue
            geoms = data.contact.geom[:ncon]
            touching = self._geom_body.take(geoms) == body
            if not np.count_nonzero(touching):
                continue
            cat = self.contacts.categories.take(geoms)
            mine = cat == ARM_CATEGORY[arm]
            hit = (touching[:, 0] & mine[:, 1]) | (touching[:, 1] & mine[:, 0])
            hit &= data.contact.dist[:ncon] <= 0.0
            if np.count_nonzero(hit):
                out = (arm,) if out is None else (*out, arm)
        return out

    def _command_joints(
        self,
        moving: tuple[str, ...],
        b: _ArmBundle,
        v: np.ndarray | None,
        qm: np.ndarray,
        q_old: np.ndarray,
        below: np.ndarray,
        above: np.ndarray,
    ) -> None:
        """Commanded joints and servo targets of the arms that move this period.

        ``v`` is the IK's velocity of the moving arms' joints, in ``ARMS`` order (None:
        hold); ``qm`` their measured and ``q_old`` their commanded positions; ``below``
        and ``above`` the most the command may move back and on (the tracking bound,
        see :meth:`_command`). Both arms at once when both move.
        """
        step = v * b.dt if v is not None else np.zeros(len(b.dofadr))
        # A pushed arm slows (compliance.PushGovernor): the joints driven away from
        # their command, all arms' at once; then each arm's governor.
        offset = qm - q_old
        pushed = np.abs(offset) > b.bound
        any_pushed = np.count_nonzero(pushed)
        if any_pushed:  # (rare: a joint off its command by more than the bound)
            away = np.sign(offset)
            away *= self.data.qvel.take(b.dofadr)
            pushed &= away > b.push_speed
            any_pushed = np.count_nonzero(pushed)
        dragging = self._dragging_held(moving)
        if any_pushed or dragging:
            flags = pushed.tolist() if any_pushed else [False] * len(step)
            for k, arm in enumerate(moving):
                drag = dragging is not None and arm in dragging
                scale = self.push[arm].record(drag or any(flags[6 * k : 6 * k + 6]))
                if scale != 1.0:
                    step[6 * k : 6 * k + 6] *= scale
        else:
            for k, arm in enumerate(moving):
                gov = self.push[arm]
                gov.relax()
                if gov.scale != 1.0:
                    step[6 * k : 6 * k + 6] *= gov.scale
        # The command may not run more than the tracking bound ahead of the measured
        # joint (it is never pulled back: a step only shrinks).
        np.maximum(step, below, out=step)
        np.minimum(step, above, out=step)
        q_new = q_old + step
        np.maximum(q_new, b.lower, out=q_new)
        np.minimum(q_new, b.upper, out=q_new)
        qd = q_new - q_old
        qd /= b.dt
        # Velocity lead: a position servo trails a joint moving at qd by lead * qd;
        # commanding that much ahead makes the joint track q_new. The servo target
        # changes by at most the speed limit per period (the lead term would otherwise
        # jump with the commanded speed, and drop at a stop); it stays within the servo
        # window of the measured joint (compliance.servo_window) and the control range.
        ctrl = b.lead * qd
        ctrl += q_new
        prev = self.data.ctrl.take(b.actuators)
        lo = prev - b.step_max
        prev += b.step_max
        np.maximum(ctrl, lo, out=ctrl)
        np.minimum(ctrl, prev, out=ctrl)
        np.subtract(qm, b.window, out=lo)
        np.maximum(ctrl, lo, out=ctrl)
        np.add(qm, b.window, out=lo)
        np.minimum(ctrl, lo, out=ctrl)
        # The tool speed governor (compliance.tool_speed_governor) on the offsets from
        # the measured joints, for the arms whose bound on the predicted tool step
        # (each joint's step times its lever, b.lever) passes the governor's speed.
        ctrl -= qm
        step = b.response * ctrl
        step += b.coast * self.data.qvel.take(b.dofadr)
        np.abs(step, out=step)
        step *= b.lever
        reach = step.reshape(-1, 6).sum(axis=1).tolist()
        for k, arm in enumerate(moving):
            if reach[k] + self._waist_bound(arm) > self._governor_arm_step[arm]:
                ctrl[6 * k : 6 * k + 6] = self._govern(arm, ctrl[6 * k : 6 * k + 6])
        ctrl += qm
        np.maximum(ctrl, b.ctrl_lo, out=ctrl)
        np.minimum(ctrl, b.ctrl_hi, out=ctrl)
        self.data.ctrl.put(b.actuators, ctrl)
        if len(moving) == 1:
            arm = moving[0]
            self.q_cmd[arm] = q_new
            self.v_cmd[arm] = qd
            self._v_zero[arm] = False
            self._ctrl_settling[arm] = True  # held next period: the lead is taken off
            return
        qs, vs = [], []
        for k, arm in enumerate(moving):
            qs.append(q_new[6 * k : 6 * k + 6])
            vs.append(qd[6 * k : 6 * k + 6])
            self.q_cmd[arm] = qs[k]
            self.v_cmd[arm] = vs[k]
            self._v_zero[arm] = False
            self._ctrl_settling[arm] = True  # held next period: the lead is taken off
        self._last_cmd = (moving, q_new, qd, qs, vs)

    def _observe(self) -> None:
        events = self.contacts.update(self.data)
        self.fruit_press.update(self.data)
        dtcp = self._dtcp
        for arm in ARMS:
            run = self._running[arm]
            if run is None:
                continue
            tcp = self._tcp_view[arm]
            last = run.last_tcp
            if last is not None:
                np.subtract(tcp, last, out=dtcp)
                run.path += math.sqrt(float(dtcp.dot(dtcp)))  # (vector_norm's)
                last[:] = tcp  # (the run's own copy, see _start)
            else:
                run.last_tcp = tcp.copy()
            for ev in events:
                if ev.arm is None or ev.arm == arm:
                    run.contacts[ev.kind] += 1
                    run.contacts_view = None


@dataclass(frozen=True)
class _ArmBundle:
    """Index and limit arrays of a set of moving arms, concatenated in arm order.

    Attributes:
        qadr: qpos addresses of their joints.
        qslice: The same as a slice, where they are contiguous (else None).
        dofadr: dof addresses.
        actuators: Position-actuator ids.
        lower: Joint lower limits [rad].
        upper: Joint upper limits [rad].
        lead: Servo velocity lead per joint [s].
        step_max: Largest change per control period [rad].
        bound: Largest lead of the command over the measured joint [rad].
        ctrl_lo: Actuator control range, low end [rad].
        ctrl_hi: Actuator control range, high end [rad].
        room: Most a commanded joint speeds up per period, as a step [rad]
            (``step_max / ACCELERATION_PERIODS``, see ``compliance.step_bounds``).
        push_speed: Speed away from its command above which a joint is pushed [rad/s]
            (``PUSH_SPEED_FRACTION`` of ``step_max / dt``, see
            ``compliance.PushGovernor``).
        window: Servo window around the measured joint [rad] (``compliance.servo_window``
            at the speed limit ``step_max / dt``).
        zero: Zeros, one per joint.
        dt: The control period [s], one per joint.
        response: ``compliance.SERVO_RESPONSE_OFFSET`` per joint [1].
        coast: ``compliance.SERVO_RESPONSE_VELOCITY`` times the period per joint [s].
        lever: Bound on each joint's axis distance to its tool site [m]
            (``_tool_levers``).
    """

    qadr: np.ndarray
    qslice: slice | None
    dofadr: np.ndarray
    actuators: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    lead: np.ndarray
    step_max: np.ndarray
    bound: np.ndarray
    ctrl_lo: np.ndarray
    ctrl_hi: np.ndarray
    room: np.ndarray
    push_speed: np.ndarray
    window: np.ndarray
    zero: np.ndarray
    dt: np.ndarray
    response: np.ndarray
    coast: np.ndarray
    lever: np.ndarray

    @classmethod
    def of(cls, ex: Executor, arms: tuple[str, ...]) -> _ArmBundle:
        """The bundle of ``arms`` of the executor ``ex``."""
        idx = [ex.ik.arms[a] for a in arms]
        step_max = np.concatenate([ex._step_max[a] for a in arms])
        lead = np.concatenate([ex._lead[a] for a in arms])
        speed = step_max / ex.control_dt
        qadr = np.concatenate([i.qadr for i in idx])
        return cls(
            qadr=qadr,
            qslice=_as_slice(qadr),
            dofadr=np.concatenate([i.dofadr for i in idx]),
            actuators=np.concatenate([i.actuators for i in idx]),
            lower=np.concatenate([i.lower for i in idx]),
            upper=np.concatenate([i.upper for i in idx]),
            lead=lead,
            step_max=step_max,
            bound=np.concatenate([ex._track_bound[a] for a in arms]),
            ctrl_lo=np.concatenate([ex._ctrl_lo[a] for a in arms]),
            ctrl_hi=np.concatenate([ex._ctrl_hi[a] for a in arms]),
            room=step_max / ACCELERATION_PERIODS,
            push_speed=PUSH_SPEED_FRACTION * speed,
            window=SERVO_WINDOW_LEADS * lead * speed,
            zero=np.zeros(len(qadr)),
            dt=np.full(len(qadr), ex.control_dt),
            response=np.tile(SERVO_RESPONSE_OFFSET, len(arms)),
            coast=np.tile(ex._coast_gain, len(arms)),
            lever=np.concatenate([ex._lever[a] for a in arms]),
        )


def _tool_levers(
    model: mujoco.MjModel, ik: DualArmIK, waist: int, dt: float
) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """Bounds on how far a joint's motion moves each arm's tool site.

    Per arm joint, a bound on the distance from its axis to the tool site [m]: a
    hinge's column of the site's positional Jacobian is ``axis x (site - anchor)``, no
    longer than the anchor's distance to the site, which is at most the sum of the
    distances from each joint's anchor to the next one's and from the last to the site:
    each of those is fixed whatever the joints (both anchors lie on axes fixed in the
    same body). Per arm, the same for the ``waist`` joint (-1: none, 0) times ``dt``
    [m s]: the distance from the waist's axis to the arm's first anchor (both fixed in
    the torso) plus the first joint's bound. Measured at the reference configuration.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    lever: dict[str, np.ndarray] = {}
    waist_lever = dict.fromkeys(ARMS, 0.0)
    for arm in ARMS:
        idx = ik.arms[arm]
        joints = [int(j) for j in model.dof_jntid[idx.dofadr]]
        points = [data.xanchor[j] for j in joints] + [data.site_xpos[idx.site]]
        gaps = [float(np.linalg.norm(b - a)) for a, b in zip(points[:-1], points[1:], strict=True)]
        lever[arm] = np.cumsum(gaps[::-1])[::-1].copy()
        if waist >= 0:
            axis = data.xaxis[waist]
            r = data.xanchor[joints[0]] - data.xanchor[waist]
            r -= (r @ axis) * axis
            waist_lever[arm] = (float(np.linalg.norm(r)) + float(lever[arm][0])) * dt
    return lever, waist_lever


def _as_slice(index: np.ndarray) -> slice | None:
    """``index`` (ascending, step 1) as a slice; None where it is not contiguous."""
    k = [int(i) for i in index]
    if not k or k != list(range(k[0], k[0] + len(k))):
        return None
    return slice(k[0], k[0] + len(k))


def _geom_label(model: mujoco.MjModel, g: int) -> str:
    return model.geom(g).name or model.body(model.geom_bodyid[g]).name


def _velocity_limits(model: mujoco.MjModel) -> dict[str, float]:
    out: dict[str, float] = {}
    for i in range(model.nnumeric):
        name = model.numeric(i).name
        if name.startswith("velocity_limit/"):
            out[name.removeprefix("velocity_limit/")] = float(model.numeric(i).data[0])
    if not out:
        raise ExecutorError(
            "the model states no joint speed limits: expected <custom><numeric "
            "name='velocity_limit/<joint>'> elements (see harvest_bt/scene/robot.py)"
        )
    return out


def _upstream_qadr(model: mujoco.MjModel, body: int, arm: Any) -> np.ndarray:
    """The qpos addresses of the joints of ``body``'s ancestors that are not the arm's own."""
    own = set(int(j) for j in arm.joints)
    out = []
    b = int(body)
    while b > 0:
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            if j not in own:
                adr = int(model.jnt_qposadr[j])
                width = {0: 7, 1: 4}.get(int(model.jnt_type[j]), 1)  # free, ball, else 1
                out.extend(range(adr, adr + width))
        b = int(model.body_parentid[b])
    return np.array(sorted(out), dtype=int)


def _robot_bodies(model: mujoco.MjModel) -> set[int]:
    base = model.body("base").id
    out = set()
    for b in range(model.nbody):
        c = b
        while c > 0:
            if c == base:
                out.add(b)
                break
            c = int(model.body_parentid[c])
    return out


def _arm_reach(model: mujoco.MjModel, arm: str) -> float:
    """Largest shoulder-to-tool distance of the arm [m] (stretched out), with 2 cm slack."""
    d = mujoco.MjData(model)
    from primitives.executor.ik import arm_index

    idx = arm_index(model, arm)
    d.qpos[idx.qadr] = 0.0
    mujoco.mj_kinematics(model, d)
    sh = d.xpos[model.body(f"{arm}/shoulder_link").id]
    return float(np.linalg.norm(d.site_xpos[idx.site] - sh)) + 0.02


def results_as_mapping(results: Mapping[int, Result]) -> dict[int, dict[str, Any]]:
    """Results keyed by handle id, as plain JSON (for reports)."""
    return {k: r.to_json() for k, r in results.items()}


__all__ = ["ArmBusyError", "Executor", "ExecutorError", "Handle", "UnknownHandleError"]
