"""MuJoCo + mink executor that performs motion primitives on both arms.

The robot moves only through its actuators; grasps and cuts are gated by physical
tolerances (:mod:`primitives.executor.actions`) and can fail.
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
