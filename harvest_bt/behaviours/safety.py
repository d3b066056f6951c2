"""SafetyGuard: a reactive guard at the top of the tree.

Placed first under a non-memory selector, it is ticked before the work on every tick.
While all is well it returns FAILURE, so the selector goes on to the work. When it
sees a fault

- arm-arm contact (a new ``arm_arm`` contact onset in any primitive's result),
- a joint-limit hit (the ``joint_limits`` service names joints beyond their range),
- an executor error (an exception from ``submit``/``step``, noted on the channel),

it cancels every running primitive, retracts both arms, marks the current truss
``failed`` with the reason and returns RUNNING: the selector preempts the work branch
(whose nodes cancel their own primitives). Once both arms are free again it returns
FAILURE and the work starts over with the next truss. Every fault is kept in
:attr:`SafetyGuard.faults`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from py_trees import common

from harvest_bt.behaviours.node import HarvestNode
from harvest_bt.behaviours.outcome import record_outcome

#: A joint counts as past its limit beyond this margin [rad or m].
JOINT_LIMIT_MARGIN = 0.01

#: The six arm joints per arm (tool joints such as claws rest on their limits).
ARM_JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")


def joint_limit_monitor(
    model: Any,
    data: Any,
    prefixes: tuple[str, ...] = ("left/", "right/"),
    margin: float = JOINT_LIMIT_MARGIN,
) -> Callable[[], list[str]]:
    """A ``joint_limits`` service: names of arm joints beyond their range by ``margin``.

    Args:
        model: ``mujoco.MjModel``.
        data: ``mujoco.MjData``.
        prefixes: Joint-name prefixes of the arms.
        margin: Tolerance beyond the range [rad or m].
    """
    import mujoco

    joints = []
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
        arm_joint = name.split("/")[-1] in ARM_JOINT_NAMES
        if name.startswith(prefixes) and arm_joint and model.jnt_limited[j]:
            joints.append((name, int(model.jnt_qposadr[j]), *model.jnt_range[j]))

    names = [n for n, _, _, _ in joints]
    adr = np.array([a for _, a, _, _ in joints], dtype=np.int64)
    low = np.array([lo - margin for _, _, lo, _ in joints], dtype=float)
    high = np.array([hi + margin for _, _, _, hi in joints], dtype=float)

    def check() -> list[str]:
        # One array comparison per tick (a NaN joint counts as beyond, as before).
        q = data.qpos[adr]
        within = (low <= q) & (q <= high)
        if within.all():
            return []
        return [n for n, ok in zip(names, within.tolist(), strict=True) if not ok]

    return check


class SafetyGuard(HarvestNode):
    """Watch for faults; on one, stop everything, retract, fail the truss.

    Args:
        name: Node name.
    """

    SERVICES = ("clock", "channel", "arms")

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.faults: list[dict[str, Any]] = []
        self._seen_errors = 0
        self._arm_arm_seen: dict[Any, int] = {}
        # Records whose final result was checked (a final result never changes).
        self._final_checked: set[int] = set()
        self._handling = False

    def _detect(self) -> str | None:
        channel = self.service("channel")
        if len(channel.errors) > self._seen_errors:
            message = channel.errors[-1]
            self._seen_errors = len(channel.errors)
            return f"executor error: {message}"
        for record in channel.sent:
            result = record.result
            if result is None or id(record) in self._final_checked:
                continue
            n = int(dict(getattr(result, "contacts", {}) or {}).get("arm_arm", 0))
            if n > self._arm_arm_seen.get(id(record), 0):
                self._arm_arm_seen[id(record)] = n
                return f"arm-arm contact ({record.arm} {record.json.get('action')})"
            if record.done:
                self._final_checked.add(id(record))
        limits = self.services.get("joint_limits")
        if limits is not None:
            beyond = list(limits())
            if beyond:
                return "joint limit: " + ", ".join(np.unique(beyond).tolist())
        return None

    def update(self) -> common.Status:
        """FAILURE while all is well; RUNNING while a fault is being handled."""
        arms = self.service("arms")
        if self._handling:
            arms.service()
            if all(arms.is_free(a) for a in ("left", "right")):
                self._handling = False
                self.feedback_message = "recovered"
                return common.Status.FAILURE
            return common.Status.RUNNING
        self.service("channel").running()  # poll, so contacts are current
        fault = self._detect()
        if fault is None:
            self.feedback_message = "ok"
            return common.Status.FAILURE
        now = self.service("clock").now()
        truss = self.truss_id
        self.faults.append(
            {"tick": self.service("clock").tick, "sim_time": now, "truss": truss, "reason": fault}
        )
        self.feedback_message = fault
        self.service("channel").cancel_all()
        arms.retract_all(fault)
        if self.bb.target is not None:
            reason = fault.split(" (")[0].split(":")[0]
            record_outcome(self.bb, now, "failed", reason)
        self.bb.holding_leaf = False
        self._handling = True
        return common.Status.RUNNING
