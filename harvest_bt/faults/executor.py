"""FaultyExecutor: injects executor-side faults around a real executor, untouched.

It forwards everything to the wrapped :class:`primitives.executor.Executor` and adds
the faults of a :class:`~harvest_bt.faults.plan.FaultPlan`, acting only through the
executor's own API:

- ``leaf_slip``: ``delay_s`` into a ``lift`` of the right hand that holds a leaf, the
  hold is switched off (``Executor.let_go``), the fingers' grip loosens by
  :data:`SLIP_LOOSEN_M` (``set_tool``) and the leaf slides out between the pads: its
  geoms stop colliding with the robot (``geom_conaffinity`` 0, the one change made
  to the model) until they are :data:`SLIP_CLEAR_M` clear of every arm geom (at most
  :data:`SLIP_PASS_MAX_S`), so it springs back on its hinge while the lift goes on
  with the empty hand. (Measured on oracle moderate seed 0: with the hold switched
  off alone, the closed pads kept the leaf pinched by friction, no slip at all; with
  the grip loosened too, the lower finger carried the leaf up like a shelf.)
- ``truss_slip``: ``delay_s`` into a ``place`` of the left claws that hold a truss,
  the hold is switched off on the way to the bin: the truss falls;
- ``ik_unreachable``: ``delay_s`` into a reach, the primitive is cancelled (the arm
  decelerates and holds: the executor's ``cancel``) and reported as failed with the
  reason ``unreachable``, as when the IK finds the target out of reach;
- ``step_raises`` / ``submit_raises``: ``step()`` / ``submit()`` raises
  :class:`~harvest_bt.faults.errors.InjectedFaultError` (a ``HarvestBTError``; the
  control period is lost, the primitive never starts).

Each opportunity is drawn when the fault could act (a leaf actually held, the
primitive still running), so a fault is logged only when it changed something.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from harvest_bt.faults.errors import InjectedFaultError
from harvest_bt.faults.plan import FaultPlan, FaultState

_MID_MOTION = ("leaf_slip", "truss_slip", "ik_unreachable")

#: How far the hand's fingers open when a leaf slips out of them [m].
SLIP_LOOSEN_M = 0.03
#: A slipped leaf collides with the robot again once this clear of every arm geom [m].
SLIP_CLEAR_M = 0.005
#: ... or at the latest this long after the slip [s].
SLIP_PASS_MAX_S = 3.0
#: The tool actuator of each arm (as the executor names them).
_GRIP = {"right": "right/grip", "left": "left/claw"}


@dataclass
class _Live:
    handle: Any
    arm: str
    action: str
    t0: float
    pending: list[int]  # indices of mid-motion specs not yet tried on it


def _arm_action(primitive: Any) -> tuple[str, str]:
    if isinstance(primitive, dict):
        return str(primitive.get("arm", "")), str(primitive.get("action", ""))
    return str(getattr(primitive, "arm", "")), str(getattr(primitive, "action", ""))


class FaultyExecutor:
    """An executor that injects the executor faults of a plan.

    Args:
        inner: The real executor (``submit/step/poll/cancel/sim_time``, ``holds``).
        plan: The fault plan (its perceiver faults are ignored here).
        state: Shared run-time state (draws and log); a new one when None, so a
            :class:`~harvest_bt.faults.perceiver.FaultyPerceiver` can share it.
    """

    def __init__(self, inner: Any, plan: FaultPlan, state: FaultState | None = None) -> None:
        self.inner = inner
        self.plan = plan
        self.state = state if state is not None else FaultState(plan)
        self._live: dict[Any, _Live] = {}
        self._unreachable: dict[Any, str] = {}
        self._passing: list[tuple[np.ndarray, np.ndarray, float]] = []
        self._arm_geoms: np.ndarray | None = None

    def __getattr__(self, name: str) -> Any:
        # Only called for names not found on the wrapper: model, data, holds, ...
        return getattr(self.__dict__["inner"], name)

    @property
    def sim_time(self) -> float:
        """Simulated time of the wrapped executor [s]."""
        return float(self.inner.sim_time)

    def _specs(self, kind: str | tuple[str, ...]) -> list[int]:
        kinds = (kind,) if isinstance(kind, str) else kind
        return [i for i, f in enumerate(self.plan.faults) if f.kind in kinds]

    # ----------------------------------------------------------------- submit
    def submit(self, primitive: Any) -> Any:
        """Submit to the wrapped executor, unless a ``submit_raises`` fault fires."""
        arm, action = _arm_action(primitive)
        now = self.sim_time
        for i in self._specs("submit_raises"):
            if self.plan.faults[i].hits_primitive(arm, action) and self.state.draw(i, now):
                self.state.record(i, now, f"executor.submit {arm} {action}", "submit raised")
                raise InjectedFaultError("submit_raises", f"submit of {arm} {action} failed")
        handle = self.inner.submit(primitive)
        pending = [
            i for i in self._specs(_MID_MOTION) if self.plan.faults[i].hits_primitive(arm, action)
        ]
        if pending:
            self._live[handle] = _Live(handle, arm, action, now, pending)
        return handle

    # ----------------------------------------------------------------- step
    def step(self) -> None:
        """Act on due mid-motion faults, then step the wrapped executor."""
        now = self.sim_time
        for i in self._specs("step_raises"):
            if self.state.draw(i, now):
                self.state.record(i, now, "executor.step", "step raised")
                raise InjectedFaultError("step_raises", f"control step at {now:.2f} s failed")
        for key, live in list(self._live.items()):
            if self.inner.poll(live.handle).done:
                del self._live[key]
                continue
            for i in list(live.pending):
                spec = self.plan.faults[i]
                if now - live.t0 + 1e-9 < spec.delay_s:
                    continue
                live.pending.remove(i)
                if self._applicable(spec.kind, live) and self.state.draw(i, now):
                    self._apply(i, live, now)
            if not live.pending:
                self._live.pop(key, None)
        self.inner.step()
        if self._passing:
            self._restore_clear_leaves()

    def _robot_geoms(self) -> np.ndarray:
        if self._arm_geoms is None:
            m = self.inner.model
            geoms = []
            for g in range(m.ngeom):
                body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g]))
                if (body or "").startswith(("left/", "right/")) and m.geom_contype[g]:
                    geoms.append(g)
            self._arm_geoms = np.array(geoms, dtype=int)
        return self._arm_geoms

    def _let_slip(self, body: int) -> None:
        """The leaf ``body`` passes through the robot until it is clear of it."""
        m = self.inner.model
        geoms = np.flatnonzero(m.geom_bodyid == body)
        saved = m.geom_conaffinity[geoms].copy()
        m.geom_conaffinity[geoms] = 0
        self._passing.append((geoms, saved, self.sim_time))

    def _restore_clear_leaves(self) -> None:
        m, d = self.inner.model, self.inner.data
        keep = []
        for geoms, saved, t0 in self._passing:
            clear = self.sim_time - t0 > SLIP_PASS_MAX_S or all(
                mujoco.mj_geomDistance(m, d, int(g), int(a), SLIP_CLEAR_M, None) >= SLIP_CLEAR_M
                for g in geoms
                for a in self._robot_geoms()
            )
            if clear:
                m.geom_conaffinity[geoms] = saved
            else:
                keep.append((geoms, saved, t0))
        self._passing = keep

    def _applicable(self, kind: str, live: _Live) -> bool:
        if kind in ("leaf_slip", "truss_slip"):
            return self.inner.holds.held.get(live.arm) is not None
        return True

    def _apply(self, i: int, live: _Live, now: float) -> None:
        kind = self.plan.faults[i].kind
        site = f"{live.arm} {live.action}"
        if kind in ("leaf_slip", "truss_slip"):
            name = self.inner.holds.held_name(live.arm)
            body = self.inner.let_go(live.arm)
            if kind == "leaf_slip":
                grip = _GRIP[live.arm]
                adr = self.inner.actuator_id(grip)
                self.inner.set_tool(grip, float(self.inner.data.ctrl[adr]) + SLIP_LOOSEN_M)
                if body is not None:
                    self._let_slip(int(body))
            self.state.record(i, now, site, f"{name} slipped out of the {live.arm} tool")
        elif kind == "ik_unreachable":
            detail = "injected fault: the target became unreachable mid-motion"
            self.inner.cancel(live.handle)
            self._unreachable[live.handle] = detail
            self.state.record(i, now, site, "target became unreachable: arm stopped")

    # ----------------------------------------------------------------- poll, cancel
    def poll(self, handle: Any) -> Any:
        """The wrapped executor's result; ``unreachable`` for a primitive a fault stopped."""
        result = self.inner.poll(handle)
        detail = self._unreachable.get(handle)
        if detail is None or not result.done:
            return result
        from primitives.executor.result import Reason, Status

        return dataclasses.replace(
            result, status=Status.FAILED, reason=Reason.UNREACHABLE, detail=detail
        )

    def cancel(self, handle: Any) -> Any:
        """Cancel on the wrapped executor (decelerate and hold)."""
        self.inner.cancel(handle)
        return self.poll(handle)
