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
  along is what back-drives the joint, so a slower sweep back-drives it slower.
"""

from __future__ import annotations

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
        if bool(np.any(pushed)):
            self.pushed_periods += 1
            self.scale = max(self.scale * PUSH_DECREASE, PUSH_MIN_SCALE)
        else:
            self.relax()
        return self.scale

    def relax(self) -> None:
        """One period without a push: the scale grows back towards 1."""
        self.scale = min(1.0, self.scale + PUSH_RECOVER)
