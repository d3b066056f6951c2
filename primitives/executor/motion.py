"""Following a Cartesian plan with one arm, and deciding when a reach has ended.

A :class:`Reach` samples its plan each control period to give the IK a tool target,
then holds the final pose and watches the real tool site (the simulated one, not the
IK's model of it) until it settles. A small integral correction on the IK target
removes the steady offset the position actuators leave under load. A reach ends:

- ``ok`` when the tool is within :data:`POSITION_TOLERANCE_M` and
  :data:`ORIENTATION_TOLERANCE_DEG` of the target and has settled (or is within the
  tight :data:`SETTLED_POSITION_M`);
- otherwise once it stops making progress (:data:`STALL_WINDOW_S` without
  :data:`STALL_PROGRESS_M` of progress), or :data:`SETTLE_TIMEOUT_S` after the plan
  ends: ``unreachable`` when the arm is at a joint limit or stretched out, ``collision``
  when the collision limit holds it back, else ``ik_stalled``.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from primitives.executor.result import Reason
from primitives.executor.trajectory import CartesianPlan, quat_angle
from primitives.executor.trajectory import vector_norm as _norm

#: A reach succeeds within this distance of the target [m].
POSITION_TOLERANCE_M: float = 0.002
#: ... and within this angle of the target orientation [deg].
ORIENTATION_TOLERANCE_DEG: float = 2.0
#: A reach ends at once when this close [m] ...
SETTLED_POSITION_M: float = 0.0003
#: ... and this close in angle [deg].
SETTLED_ORIENTATION_DEG: float = 0.3
#: Tool speed under which the tool counts as still [m/s].
STILL_SPEED_M_S: float = 0.002
#: Time after the end of the plan the reach may take to settle [s].
SETTLE_TIMEOUT_S: float = 1.5
#: Window over which progress is measured once the plan has ended [s].
STALL_WINDOW_S: float = 0.4
#: Least progress over the window that counts as still converging [m].
STALL_PROGRESS_M: float = 0.0003
#: Per-period fraction of the remaining position error fed into the IK target bias.
BIAS_GAIN: float = 0.08
#: Largest IK target bias [m].
BIAS_LIMIT_M: float = 0.03
#: A joint this close to its limit [rad] counts as at the limit.
JOINT_LIMIT_MARGIN: float = 0.05


@dataclass(frozen=True)
class ReachStatus:
    """What one control period of a reach found.

    Attributes:
        done: The reach has ended.
        reason: Its reason code when done (``ok`` while running).
        position_error_m: Distance from the tool site to the final target [m].
        orientation_error_deg: Angle to the final orientation [deg].
    """

    done: bool
    reason: Reason
    position_error_m: float
    orientation_error_deg: float


def _status(done: bool, reason: Reason, err: float, ang: float) -> ReachStatus:
    """``ReachStatus(done, reason, err, ang)`` without the frozen ``__init__`` (~1.5 us).

    The running status is built every control period per arm; the value is the same.
    """
    st = _new(ReachStatus)
    st.__dict__.update(done=done, reason=reason, position_error_m=err, orientation_error_deg=ang)
    return st


_new = object.__new__


class Reach:
    """One arm following a plan, then settling on its final pose.

    Args:
        plan: The plan (start time 0 = when the reach starts).
        start_time: Simulated time the reach starts [s].
        control_dt: Control period [s].
        check_orientation: Whether the orientation counts for success.
        position_tolerance: Success distance [m].
    """

    def __init__(
        self,
        plan: CartesianPlan,
        start_time: float,
        control_dt: float,
        check_orientation: bool = True,
        position_tolerance: float = POSITION_TOLERANCE_M,
    ) -> None:
        self.plan = plan
        self.t0 = start_time
        self.dt = control_dt
        self.check_orientation = check_orientation
        self.tolerance = position_tolerance
        self.bias = np.zeros(3)
        window = max(int(round(STALL_WINDOW_S / control_dt)), 2)
        self._errors: deque[float] = deque(maxlen=window)
        self._last_pos: np.ndarray | None = None
        self._delta = np.empty(3)
        # The plan's constants, read every period.
        self._goal_p, self._goal_q = plan.end_position, plan.end_orientation
        self._duration = float(plan.duration)

    @property
    def target(self) -> tuple[np.ndarray, np.ndarray]:
        """Final pose of the reach: position [m], quaternion (w, x, y, z)."""
        return self.plan.end_position, self.plan.end_orientation

    def ik_target(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        """Tool target for the IK at simulated time ``now`` [s] (with the bias)."""
        pos, quat = self.plan.sample(now - self.t0)
        return pos + self.bias, quat

    def update(
        self,
        now: float,
        tool_pos: np.ndarray,
        tool_quat: np.ndarray,
        diagnose: Callable[[], Reason],
    ) -> ReachStatus:
        """Judge the reach after a control period.

        Args:
            now: Simulated time [s].
            tool_pos: Measured tool-site position [m].
            tool_quat: Measured tool-site orientation (w, x, y, z).
            diagnose: Called when the reach fails, returns why: ``unreachable`` when
                an arm joint is at its limit or the arm is stretched out,
                ``collision`` when the collision limit holds it back, else
                ``ik_stalled``.
        """
        goal_p, goal_q = self._goal_p, self._goal_q
        err_vec = goal_p - tool_pos
        err = _norm(err_vec)
        ang = math.degrees(quat_angle(goal_q, tool_quat))
        last = self._last_pos
        elapsed = now - self.t0
        if elapsed < self._duration:  # following the plan: the speed is not needed yet
            if last is None:
                self._last_pos = tool_pos.copy()
            else:
                last[:] = tool_pos
            return _status(False, Reason.OK, err, ang)
        if last is None:
            speed = 0.0
            self._last_pos = tool_pos.copy()
        else:
            np.subtract(tool_pos, last, out=self._delta)
            speed = _norm(self._delta) / self.dt
            last[:] = tool_pos
        ang_ok = (not self.check_orientation) or ang <= ORIENTATION_TOLERANCE_DEG
        ang_tight = (not self.check_orientation) or ang <= SETTLED_ORIENTATION_DEG
        # Plan over: settle. Integral correction of the steady offset.
        self.bias = self.bias + BIAS_GAIN * err_vec
        n = _norm(self.bias)
        if n > BIAS_LIMIT_M:
            self.bias *= BIAS_LIMIT_M / n
        self._errors.append(err)
        if err <= SETTLED_POSITION_M and ang_tight:
            return ReachStatus(True, Reason.OK, err, ang)
        full = len(self._errors) == self._errors.maxlen
        stalled = full and (self._errors[0] - min(self._errors)) < STALL_PROGRESS_M
        timed_out = elapsed >= self._duration + SETTLE_TIMEOUT_S
        if err <= self.tolerance and ang_ok and speed < STILL_SPEED_M_S and len(self._errors) > 5:
            return ReachStatus(True, Reason.OK, err, ang)
        if stalled or timed_out:
            if err <= self.tolerance and ang_ok:
                return ReachStatus(True, Reason.OK, err, ang)
            return ReachStatus(True, diagnose(), err, ang)
        return _status(False, Reason.OK, err, ang)
