"""How a moving arm gives way to the plants that push it, without jumps.

Position servos (kp 2000-20000 N m/rad, force limits 28-150 N m) saturate within
0.01 rad of error, so a far-off servo target adds no push, only a snap: a joint pushed
0.1-0.2 rad off its target by a truss was pulled back at 3-5x its speed limit once the
truss let go (measured with :mod:`harvest_bt.faults.joint_speed`). Two rules keep every
arm joint within its speed limit while the arm still pushes as hard as its actuators
allow (a cutter pushing a fruit aside):

- :func:`servo_window`: a joint's servo target stays within
  :data:`SERVO_WINDOW_LEADS` x lead x speed limit of the measured joint. A freed joint
  then runs towards it at about its speed limit (a PD servo's free speed is
  error / lead), and the window's stall torque (kp x window: 55 N m on a wrist,
  420-1170 N m on the others) still exceeds the force limit.
- :class:`PushGovernor`: while a plant drives a joint away from its command faster
  than :data:`PUSH_SPEED_FRACTION` of its limit, the arm's commanded steps shrink
  (:data:`PUSH_DECREASE` per period, to :data:`PUSH_MIN_SCALE`) and grow back by
  :data:`PUSH_RECOVER` per period once it stops: the arm sweeping a leaf or a truss
  along is what back-drives the joint, so a slower sweep back-drives it slower. An arm
  that drags the body the other, held, arm holds (it touches it while the holding arm's
  joints move: :data:`HELD_DRAG_SPEED_FRACTION`) counts as pushed too: the body's hold
  back-drives the other arm.

And :func:`step_bounds` gives the IK's QP the per-joint step bounds of the command (it
stays near the measured joint, and speeds up by at most its speed limit per
:data:`ACCELERATION_PERIODS` periods), so that its step keeps the arms apart.
"""

from __future__ import annotations

import math

import numpy as np

#: Servo window per joint, in leads x speed limit (lead = (kv + damping) / kp) [1].
SERVO_WINDOW_LEADS: float = 1.15
#: A joint moving away from its command faster than this fraction of its speed limit
#: (while off it by more than the tracking bound) is being pushed [1].
PUSH_SPEED_FRACTION: float = 0.6
#: The arm's step scale is multiplied by this every period a joint is pushed [1] ...
PUSH_DECREASE: float = 0.5
#: ... down to this [1] ...
PUSH_MIN_SCALE: float = 0.05
#: ... and grows back by this per period without a push (full speed in 20 periods) [1].
PUSH_RECOVER: float = 0.05
#: An arm that touches the body the other, held, arm's tool holds is pushed (its
#: :class:`PushGovernor` slows it) while a joint of the holding arm moves faster than
#: this fraction of its speed limit: the held body drags the holding arm through its
#: hold (hard 50: the cutter arm's wrist on the held leaf back-drove the right wrist past
#: its motor's 28 N m, its wrist at up to 1.5x its speed limit; over the 0.3 s before,
#: with the leaf held and not dragged, the hand's joints moved at under 0.03x). At
#: 0.1x a cutter rubbing a held leaf slowed on most leaf-held cuts (the hand rocks at
#: 0.1-0.15x) and oracle moderate 1 lost its truss on the let-go path; 0.3x slows
#: only the drags that move the hand fast [1].
HELD_DRAG_SPEED_FRACTION: float = 0.3
#: A commanded joint speeds up from rest to its speed limit in no fewer periods than
#: this: 78 rad/s^2 at 3.14 rad/s and 10 ms, above 99.9 %
#: of the plans' own changes; an IK freed from a constraint (a reach whose target was
#: out of reach 4 cm for a second) no longer jumps from 0.1x to 0.8x its limit in two
#: periods, which the servo followed at 1.19x (:func:`step_bounds`) [1].
ACCELERATION_PERIODS: float = 4.0


#: One control period's joint step of a servoed arm joint, as measured: about
#: ``SERVO_RESPONSE_OFFSET * (target - joint) + SERVO_RESPONSE_VELOCITY * velocity * dt``
#: per joint (shoulder_pan ... wrist_3; least squares over 12244 contact-free moving
#: periods of colour copick episodes, both arms; the tool step it predicts through the
#: Jacobian: measured / predicted median 1.00, p95 1.11 over periods faster than
#: 0.8 m/s) (:func:`tool_speed_governor`).
SERVO_RESPONSE_OFFSET = np.array([0.380, 0.461, 0.873, 0.623, 0.657, 0.984])
SERVO_RESPONSE_VELOCITY = np.array([0.156, 0.133, 0.041, 0.247, 0.289, -0.179])
#: The tool speed the governor keeps the predicted step under [m/s]: 0.85 of the
#: 1 m/s cap, under the model's p95 error (1.11) (:func:`tool_speed_governor`).
GOVERNOR_SPEED_M_S: float = 0.85


def tool_speed_governor(
    offset: np.ndarray,
    velocity: np.ndarray,
    jac_p: np.ndarray,
    dt: float,
    speed_max: float = GOVERNOR_SPEED_M_S,
    drift: np.ndarray | None = None,
) -> np.ndarray:
    """One arm's servo offsets shrunk so that the predicted tool step stays under a speed.

    The joints' step over the next period is predicted from the offsets and the
    measured velocities (:data:`SERVO_RESPONSE_OFFSET`, :data:`SERVO_RESPONSE_VELOCITY`)
    and mapped to the tool site through its Jacobian. A prediction over ``speed_max``
    scales all the offsets by the largest factor in ``[0, 1]`` that brings it down to
    ``speed_max`` (or the one that brings it closest; 0: the servo targets the measured
    joints, and its damping brakes an arm that coasts faster). The tool's ``drift``
    (a waist the arm's reaction turns) counts in the prediction. A joint that a
    contact held back, with its servo target far ahead, then comes free at the speed
    the tool may move instead of snapping at its own speed limit.

    Args:
        offset: Servo target minus measured position per joint [rad].
        velocity: Measured joint velocities [rad/s].
        jac_p: The tool site's positional Jacobian over the arm's joints (3 x 6).
        dt: Control period [s].
        speed_max: Tool speed bound [m/s].
        drift: The tool site's step over the period from joints upstream of the arm
            that it does not command (the waist, turned by the arm's reaction) [m];
            None: none.

    Returns:
        ``offset`` or a scaled copy [rad].
    """
    step = SERVO_RESPONSE_OFFSET * offset
    coast = SERVO_RESPONSE_VELOCITY * velocity
    coast *= dt
    p = jac_p @ (step + coast)
    if drift is not None:
        p += drift
    cap2 = (speed_max * dt) ** 2
    if float(p @ p) <= cap2:
        return offset
    u = jac_p @ step
    w = p - u
    a = float(u @ u)
    if a < 1e-18:
        return offset
    b = float(u @ w)
    c = float(w @ w) - cap2
    disc = b * b - a * c
    scale = (-b + math.sqrt(disc)) / a if disc >= 0.0 else -b / a
    return offset * min(max(scale, 0.0), 1.0)


#: The governor's feedback: the most its factor slows the tool speed it keeps [1],
#: and the predicted tool speed under which a period's measured step does not count
#: (too small a prediction to compare against) [m/s] (:func:`governor_feedback`).
GOVERNOR_FACTOR_MAX: float = 1.5
GOVERNOR_FEEDBACK_MIN_M_S: float = 0.4


def governor_feedback(factor: float, moved: float, predicted: float, dt: float) -> float:
    """The governor's next factor from its last period's measured and predicted tool step.

    The servo response model (:data:`SERVO_RESPONSE_OFFSET`) is fitted on contact-free
    periods; an arm that has accelerated for several periods can move further than
    it predicts. The governor then keeps the tool speed ``GOVERNOR_SPEED_M_S /
    factor``, where ``factor`` is the arm's measured tool step over the predicted one
    in the last governed period (at least 1, at most :data:`GOVERNOR_FACTOR_MAX`); a
    prediction under :data:`GOVERNOR_FEEDBACK_MIN_M_S` halves the factor's excess over
    1 instead.

    Args:
        factor: The factor of the last period [1].
        moved: The tool site's step over the last period from the arm's joints [m].
        predicted: The step the governor predicted for them [m].
        dt: Control period [s].

    Returns:
        The factor for this period [1].
    """
    if predicted < GOVERNOR_FEEDBACK_MIN_M_S * dt:
        return 1.0 + 0.5 * (factor - 1.0)
    return min(max(moved / predicted, 1.0), GOVERNOR_FACTOR_MAX)


def servo_window(
    ctrl: np.ndarray, measured: np.ndarray, lead: np.ndarray, speed_limit: np.ndarray
) -> np.ndarray:
    """Servo targets kept within the window around the measured joints.

    Args:
        ctrl: Wanted servo targets [rad].
        measured: Measured joint positions [rad].
        lead: Servo lead per joint, (kv + damping) / kp [s].
        speed_limit: Joint speed limits [rad/s].

    Returns:
        The targets, each within ``SERVO_WINDOW_LEADS * lead * speed_limit`` of its
        measured joint [rad].
    """
    window = SERVO_WINDOW_LEADS * lead * speed_limit
    return np.minimum(np.maximum(ctrl, measured - window), measured + window)


class PushGovernor:
    """One arm's step scale: shrinks while a plant back-drives a joint, recovers after.

    Attributes:
        scale: The factor on the arm's commanded joint steps this period [1], in
            ``[PUSH_MIN_SCALE, 1]``.
        pushed_periods: Periods so far in which a joint was found pushed.
    """

    def __init__(self) -> None:
        self.scale = 1.0
        self.pushed_periods = 0

    def update(
        self,
        offset: np.ndarray,
        velocity: np.ndarray,
        bound: np.ndarray,
        speed_limit: np.ndarray,
    ) -> float:
        """The step scale for this period, from the arm's joints as measured now.

        Args:
            offset: Measured minus commanded joint positions [rad].
            velocity: Measured joint velocities [rad/s].
            bound: Tracking bound per joint (how far off counts as off) [rad].
            speed_limit: Joint speed limits [rad/s].

        Returns:
            The new :attr:`scale` [1].
        """
        away = np.sign(offset) * velocity
        pushed = (np.abs(offset) > bound) & (away > PUSH_SPEED_FRACTION * speed_limit)
        return self.record(bool(np.any(pushed)))

    def record(self, pushed: bool) -> float:
        """The step scale for this period, given whether a joint of the arm is pushed.

        What :meth:`update` does once it has found the pushed joints (the executor
        finds them for both arms at once).

        Returns:
            The new :attr:`scale` [1].
        """
        if pushed:
            self.pushed_periods += 1
            self.scale = max(self.scale * PUSH_DECREASE, PUSH_MIN_SCALE)
        else:
            self.relax()
        return self.scale

    def relax(self) -> None:
        """One period without a push: the scale grows back towards 1."""
        self.scale = min(1.0, self.scale + PUSH_RECOVER)


def step_bounds(
    measured: np.ndarray,
    commanded: np.ndarray,
    track_bound: np.ndarray,
    previous: np.ndarray,
    step_max: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint bounds on one period's commanded step, for the IK's QP [rad].

    Two bounds, both containing 0 (so they never make a QP infeasible on their own):
    the command may not run more than ``track_bound`` ahead of the measured joint (it
    may always move back towards it), and it may speed up by at most its speed limit
    per :data:`ACCELERATION_PERIODS` periods (slowing down to rest is free). Inside the
    QP, the step still keeps every watched pair's minimum distance; the same bounds
    applied to the QP's step afterwards, joint by joint, turned a step that separated
    the cutter from the other hand (4.5 -> 15 mm) into one that did not (4.5 mm, then
    contact).

    Args:
        measured: Measured joint positions [rad].
        commanded: Commanded joint positions [rad].
        track_bound: Largest lead of the command over the measured joint [rad].
        previous: Commanded joint velocities of the last period [rad/s].
        step_max: Speed limit times the control period, per joint [rad].
        dt: Control period [s].

    Returns:
        ``(lower, upper)`` step bounds [rad].
    """
    room = step_max / ACCELERATION_PERIODS
    lower = np.maximum(
        np.minimum(measured - track_bound - commanded, 0.0),
        np.minimum(previous * dt, 0.0) - room,
    )
    upper = np.minimum(
        np.maximum(measured + track_bound - commanded, 0.0),
        np.maximum(previous * dt, 0.0) + room,
    )
    return lower, upper
