"""The outcome of one primitive: status, reason code, errors, timings, contacts.

A :class:`Result` is what :meth:`primitives.executor.Executor.poll` returns. It is a
frozen value: the executor builds a new one whenever the primitive's state changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import Any

#: Contact categories counted per primitive (see :mod:`primitives.executor.contacts`).
CONTACT_KINDS: tuple[str, ...] = ("arm_arm", "arm_plant", "arm_fruit")


class Status(StrEnum):
    """Life-cycle state of a submitted primitive."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


class Reason(StrEnum):
    """Why a primitive ended (``ok`` while it runs and when it succeeds).

    Attributes:
        OK: Succeeded (or still running).
        UNREACHABLE: The target lies outside what the arm can reach: the IK stopped
            making progress with the arm at a joint limit or stretched out.
        IK_STALLED: The IK stopped making progress short of the target for another
            reason (e.g. a singular or cramped configuration).
        COLLISION: Progress was blocked by the collision-avoidance limit, or the arm
            touched the other arm or a rigid part.
        TIMEOUT: The primitive's simulated-time budget ran out.
        MISSED: A grasp closed but the pinch point was not at a body (or the fingers
            did not close to the requested width); nothing is held.
        CUT_BLOCKED: The blades were not across the peduncle within tolerance, or a
            leaf was between the blades.
        DROPPED: The truss detached but the claws did not hold it, or a carried body
            did not land at the place.
        LEAF_OVERSTRETCHED: A lifted leaf was pulled past its hinge range; the hand let
            it go.
        CANCELLED: :meth:`Executor.cancel` was called.
        INVALID: The primitive failed its schema or semantic checks.
    """

    OK = "ok"
    UNREACHABLE = "unreachable"
    IK_STALLED = "ik_stalled"
    COLLISION = "collision"
    TIMEOUT = "timeout"
    MISSED = "missed"
    CUT_BLOCKED = "cut_blocked"
    DROPPED = "dropped"
    LEAF_OVERSTRETCHED = "leaf_overstretched"
    CANCELLED = "cancelled"
    INVALID = "invalid"


def _zero_contacts() -> MappingProxyType[str, int]:
    return MappingProxyType(dict.fromkeys(CONTACT_KINDS, 0))


@dataclass(frozen=True)
class Result:
    """Outcome of one primitive.

    Attributes:
        status: ``running``, ``succeeded``, ``failed`` or ``cancelled``.
        reason: Reason code (see :class:`Reason`).
        final_error_mm: Distance from the tool site to the primitive's last target
            in [mm] (latest value while running; NaN for primitives without a
            Cartesian target, e.g. ``release``).
        orientation_error_deg: Angle between the tool frame and its target frame in
            [deg] (NaN where no orientation is commanded).
        sim_duration_s: Simulated time since the primitive was accepted in [s].
        path_length_m: Length of the path the tool site travelled in [m].
        contacts: Contact onsets seen while it ran, per kind (``arm_arm``,
            ``arm_plant``, ``arm_fruit``).
        held: Name of the body the tool holds at the end, or None.
        arm: ``left`` or ``right``.
        action: The primitive's action name.
        detail: Human-readable detail of a failure (empty when ``ok``).
        blocked_by: When it failed ``collision``: the kinds of the collision limit's
            geom pairs that held the arm off, nearest first (those within their
            minimum distance + 5 mm at the end; see
            :data:`primitives.executor.ik.PAIR_MIN_DISTANCES`: ``arm_target_fruit``
            the fruit of the truss it cuts, ``arm_rigid`` a stem or post, ...); else
            empty.
    """

    status: Status
    reason: Reason = Reason.OK
    final_error_mm: float = float("nan")
    orientation_error_deg: float = float("nan")
    sim_duration_s: float = 0.0
    path_length_m: float = 0.0
    contacts: MappingProxyType[str, int] = field(default_factory=_zero_contacts)
    held: str | None = None
    arm: str = ""
    action: str = ""
    detail: str = ""
    blocked_by: tuple[str, ...] = ()

    @property
    def done(self) -> bool:
        """True once the primitive has ended (any status but ``running``)."""
        return self.status is not Status.RUNNING

    @property
    def ok(self) -> bool:
        """True when the primitive succeeded."""
        return self.status is Status.SUCCEEDED

    def to_json(self) -> dict[str, Any]:
        """Plain-JSON form (NaN written as None)."""

        def num(x: float) -> float | None:
            return None if x != x else round(float(x), 6)

        return {
            "status": str(self.status),
            "reason": str(self.reason),
            "final_error_mm": num(self.final_error_mm),
            "orientation_error_deg": num(self.orientation_error_deg),
            "sim_duration_s": num(self.sim_duration_s),
            "path_length_m": num(self.path_length_m),
            "contacts": dict(self.contacts),
            "held": self.held,
            "arm": self.arm,
            "action": self.action,
            "detail": self.detail,
            "blocked_by": list(self.blocked_by),
        }


def make_result(
    status: Status,
    reason: Reason,
    final_error_mm: float,
    orientation_error_deg: float,
    sim_duration_s: float,
    path_length_m: float,
    contacts: MappingProxyType[str, int],
    held: str | None,
    arm: str,
    action: str,
    detail: str,
    blocked_by: tuple[str, ...] = (),
) -> Result:
    """A :class:`Result` with every field given, built without the frozen ``__init__``.

    The same value as ``Result(...)`` with these fields (a frozen dataclass's
    ``__init__`` sets each field through ``object.__setattr__``: ~5 us, and the executor
    builds one per running primitive and poll).
    """
    r = _new(Result)
    r.__dict__.update(
        status=status,
        reason=reason,
        final_error_mm=final_error_mm,
        orientation_error_deg=orientation_error_deg,
        sim_duration_s=sim_duration_s,
        path_length_m=path_length_m,
        contacts=contacts,
        held=held,
        arm=arm,
        action=action,
        detail=detail,
        blocked_by=blocked_by,
    )
    return r


_new = object.__new__
