"""Fault injection: a seeded plan and wrappers that inject faults without touching code.

>>> from harvest_bt.faults import FaultPlan, run_faulty_episode
>>> plan = FaultPlan.of("perceiver_raises", question="cut_point", seed=3)

See :mod:`harvest_bt.faults.plan` (the plan and its kinds),
:mod:`harvest_bt.faults.perceiver` (perception faults),
:mod:`harvest_bt.faults.executor` (executor faults) and
:mod:`harvest_bt.faults.world` (an episode with faults, and what its report adds).
"""

from harvest_bt.faults.errors import FaultPlanError, InjectedFaultError
from harvest_bt.faults.executor import FaultyExecutor
from harvest_bt.faults.perceiver import FaultyPerceiver
from harvest_bt.faults.plan import (
    EXECUTOR_FAULTS,
    FAULT_KINDS,
    PERCEIVER_FAULTS,
    FaultPlan,
    FaultSpec,
    FaultState,
)
from harvest_bt.faults.world import FaultyWorld, JointStepMonitor, run_faulty_episode

__all__ = [
    "EXECUTOR_FAULTS",
    "FAULT_KINDS",
    "PERCEIVER_FAULTS",
    "FaultPlan",
    "FaultPlanError",
    "FaultSpec",
    "FaultState",
    "FaultyExecutor",
    "FaultyPerceiver",
    "FaultyWorld",
    "InjectedFaultError",
    "JointStepMonitor",
    "run_faulty_episode",
]
