"""MuJoCo + mink executor that performs motion primitives on both arms.

The robot moves only through its actuators; grasps and cuts are gated by physical
tolerances (:mod:`primitives.executor.actions`) and can fail.

What works on generated scenes (measured on the default scene, seed 0):

- cut: ``move_base`` with ``arm: left`` and ``target`` = the cut point (the base
  centres it in the cutter's box), then ``cut_and_grip`` with ``approach`` [1, 0, 0]
  and ``cut_axis`` = the peduncle direction (stem to truss): 5 of 6 trusses cut and
  held, the sixth refused (a leaf between the blades). The arms reach at most
  ~0.15-0.2 m inboard of their shoulders (the upper arm meets the torso).
- leaf: pinch it 3-5 cm in from its tip, approach along the midrib projected on the
  horizontal, ``grip_width`` ~0.005 (pads that clamp a sloping leaf wider also
  hold); ``lift`` by an ``offset`` straight up follows the leaf's hinge arc.
- place: ``place`` ``bin`` after ``cut_and_grip``. The bin stands at world y = 0.5:
  with the arms at home, the base cannot go beyond rail ~+0.17 m (``collision``).
"""

from primitives.executor.executor import (
    ArmBusyError,
    Executor,
    ExecutorError,
    Handle,
    UnknownHandleError,
)
from primitives.executor.holds import HoldError, add_hold_welds
from primitives.executor.result import Reason, Result, Status

__all__ = [
    "ArmBusyError",
    "Executor",
    "ExecutorError",
    "Handle",
    "HoldError",
    "Reason",
    "Result",
    "Status",
    "UnknownHandleError",
    "add_hold_welds",
]
