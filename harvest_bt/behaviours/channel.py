"""The one channel through which every node sends primitives to the executor.

A node never calls the executor itself. It hands a primitive (a JSON-like dict) to
:meth:`PrimitiveChannel.send`, which

1. checks it against the contract (the schema and the semantic checks against the
   robot profile, the workspace shifted by the base's rail position) and refuses it
   with :class:`~harvest_bt.behaviours.errors.PrimitiveRefusedError`, whose message
   lists every ``json/path: reason``, before the executor sees anything;
2. submits exactly that JSON to the executor and records it, so the report's
   ``primitives`` list is exactly what reached the executor;
3. keeps the latest :class:`Result` of every primitive it sent, for the safety guard,
   the recorder and the report.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NoReturn

from harvest_bt.behaviours.errors import PrimitiveRefusedError, SetupError
from primitives.exceptions import HarvestBTError

#: A validator: (primitive dict, rail position [m]) -> list of "path: reason" lines.
Validator = Callable[[dict[str, Any], float], list[str]]

#: Result statuses after which a primitive is over.
TERMINAL = ("succeeded", "failed", "cancelled")


@dataclass
class SentPrimitive:
    """One primitive that reached the executor, and what became of it.

    Attributes:
        tick: Tree tick at which it was sent.
        json: The primitive exactly as submitted (a JSON-ready dict).
        node: Name of the node that sent it.
        truss: Id of the truss it worked on, or "" (e.g. a retraction).
        handle: The executor's handle.
        sim_time: Simulated time it was sent at in [s].
        result: The latest result polled, or None before the first poll.
    """

    tick: int
    json: dict[str, Any]
    node: str
    truss: str
    handle: Any
    sim_time: float
    result: Any = None

    @property
    def arm(self) -> str:
        """The arm that performs it."""
        return str(self.json.get("arm", ""))

    @property
    def done(self) -> bool:
        """True once its result is terminal."""
        return self.result is not None and str(self.result.status) in TERMINAL

    def to_report(self) -> dict[str, Any]:
        """The report's entry: ``tick, json, status, reason, sim_duration_s, final_error_mm``."""
        r = self.result
        status = str(r.status) if r is not None else "running"
        reason = str(r.reason) if r is not None else "ok"
        duration = float(r.sim_duration_s) if r is not None else 0.0
        error = float(r.final_error_mm) if r is not None else math.nan
        return {
            "tick": self.tick,
            "json": copy.deepcopy(self.json),
            "status": status,
            "reason": reason,
            "sim_duration_s": round(duration, 6),
            "final_error_mm": round(error, 4) if math.isfinite(error) else None,
            "node": self.node,
            "truss": self.truss,
        }


@dataclass
class Refusal:
    """A primitive the channel refused (it never reached the executor)."""

    tick: int
    node: str
    json: Any
    problems: list[str] = field(default_factory=list)


def _plain_json(primitive: Any) -> dict[str, Any]:
    """The primitive as a plain JSON dict (from a dict or a pydantic model)."""
    if hasattr(primitive, "to_json") and not isinstance(primitive, dict):
        primitive = primitive.to_json()
    elif hasattr(primitive, "model_dump") and not isinstance(primitive, dict):
        primitive = primitive.model_dump(mode="json", exclude_none=True)
    if not isinstance(primitive, dict):
        raise TypeError(f"a primitive is a JSON object, got {type(primitive).__name__}")
    # A JSON round trip: what we record is what a JSON reader would see.
    return json.loads(json.dumps(primitive, allow_nan=False))


class PrimitiveChannel:
    """Validates, submits and records primitives on behalf of the tree's nodes.

    Args:
        executor: Object with ``submit(dict) -> handle``, ``poll(handle) -> Result``,
            ``cancel(handle)`` and ``sim_time`` (``primitives.executor.Executor``).
        validator: Contract check; default: the contract's schema and semantic checks
            against ``RobotProfile.default()`` (see :func:`contract_validator`).
        tick_source: Callable returning the current tree tick.
        rail_source: Callable returning the base's rail position in [m] (the workspace
            boxes shift with it); default 0.
    """

    def __init__(
        self,
        executor: Any,
        validator: Validator | None = None,
        tick_source: Callable[[], int] | None = None,
        rail_source: Callable[[], float] | None = None,
    ) -> None:
        for method in ("submit", "poll", "cancel"):
            if not callable(getattr(executor, method, None)):
                raise SetupError(
                    f"PrimitiveChannel: executor {type(executor).__name__} has no {method}(); "
                    "it needs submit, poll, cancel and sim_time"
                )
        self.executor = executor
        self.validator = validator if validator is not None else contract_validator()
        self._tick = tick_source or (lambda: 0)
        self._rail = rail_source or (lambda: 0.0)
        self.sent: list[SentPrimitive] = []
        self.refused: list[Refusal] = []
        self.errors: list[str] = []
        self.base_moves: list[dict[str, Any]] = []
        self._by_handle: dict[Any, SentPrimitive] = {}
        # The records of ``sent`` not yet known to be over, in ``sent`` order (a
        # terminal result stays terminal: ``running`` need not look at the others).
        self._live: list[SentPrimitive] = []
        #: Called with the record right after a primitive reached the executor.
        self.on_sent: list[Callable[[SentPrimitive], None]] = []
        #: Called with the record once, when its result first turns terminal.
        self.on_finished: list[Callable[[SentPrimitive], None]] = []

    # ------------------------------------------------------------------ sending
    def send(self, primitive: Any, *, node: str, truss: str = "") -> Any:
        """Check a primitive and submit it; returns the executor's handle.

        Args:
            primitive: A dict (as in a command file) or a primitive model.
            node: Name of the sending node (for messages and the report).
            truss: Id of the truss the primitive works on, or "".

        Raises:
            PrimitiveRefusedError: The contract check failed, or the executor refused
                it (arm busy, its own checks); the message lists why.
        """
        try:
            data = _plain_json(primitive)
        except (TypeError, ValueError) as exc:
            self._refuse(node, primitive, [f"not JSON: {exc}"])
        problems = self.validator(data, float(self._rail()))
        if problems:
            self._refuse(node, data, problems)
        try:
            handle = self.executor.submit(copy.deepcopy(data))
        except HarvestBTError as exc:
            self.errors.append(f"{node}: submit: {exc}")
            self._refuse(node, data, [f"executor refused: {exc}"])
        record = SentPrimitive(
            tick=int(self._tick()),
            json=data,
            node=node,
            truss=truss,
            handle=handle,
            sim_time=float(self.executor.sim_time),
        )
        self.sent.append(record)
        self._live.append(record)
        self._by_handle[handle] = record
        for listener in self.on_sent:
            listener(record)
        return handle

    def move_base(
        self, position: float, *, node: str, speed: float = 1.0, arm: str = "left", truss: str = ""
    ) -> Any:
        """Send a ``move_base`` primitive to rail ``position`` [m]; returns its handle.

        The base move is a primitive like any other (``{"arm": arm, "action":
        "move_base", "rail": position, "speed": speed}``): it goes through
        :meth:`send` (schema and semantic checks, recorded in :attr:`sent`, listed in
        the report's ``primitives`` and logged by the ``on_sent`` listeners). With
        ``rail`` given, ``arm`` only names the primitive's arm field (it picks the
        workspace box for a ``target``); the nodes use ``left`` (the contract's
        default, as ``Executor.move_base`` does). The executor runs a ``move_base``
        only while both arms are idle and keeps both busy until it ends; the arm
        registry's ownership is not consulted here (the base is moved with the arms
        home, or holding a truss for its own branch). Each base move sent is also
        summarised in :attr:`base_moves` (``tick``, ``position``, ``node``).

        Args:
            position: Rail position of the base along world y [m].
            node: Name of the sending node.
            speed: Base speed as a fraction of nominal, in (0, 1].
            arm: The primitive's ``arm`` field, ``left`` or ``right``.
            truss: Id of the truss the move is for, or "".

        Raises:
            PrimitiveRefusedError: The contract check failed or the executor refused it
                (an arm busy, the rail's range).
        """
        rail = round(float(position), 6)
        primitive = {"arm": arm, "action": "move_base", "rail": rail, "speed": float(speed)}
        handle = self.send(primitive, node=node, truss=truss)
        self.base_moves.append({"tick": int(self._tick()), "position": rail, "node": node})
        return handle

    def _refuse(self, node: str, data: Any, problems: list[str]) -> NoReturn:
        self.refused.append(Refusal(int(self._tick()), node, data, list(problems)))
        raise PrimitiveRefusedError(node, data, problems)

    # ------------------------------------------------------------------ polling
    def poll(self, handle: Any) -> Any:
        """The latest result of a primitive this channel sent (non-blocking)."""
        result = self.executor.poll(handle)
        record = self._by_handle.get(handle)
        if record is not None:
            was_done = record.done
            record.result = result
            if record.done and not was_done:
                for listener in self.on_finished:
                    listener(record)
        return result

    def cancel(self, handle: Any) -> None:
        """Ask the executor to stop a primitive (it decelerates and holds)."""
        record = self._by_handle.get(handle)
        if record is not None and record.done:
            return
        self.executor.cancel(handle)

    def running(self) -> list[SentPrimitive]:
        """Primitives sent and not yet known to be over (polls them first)."""
        out = []
        live = []
        for record in self._live:
            if not record.done:
                self.poll(record.handle)
                if not record.done:
                    out.append(record)
                    live.append(record)
        self._live = live
        return out

    def cancel_all(self) -> list[SentPrimitive]:
        """Cancel every running primitive; returns those cancelled."""
        live = self.running()
        for record in live:
            self.executor.cancel(record.handle)
        return live

    def last_arm_primitive(self, arm: str) -> dict[str, Any] | None:
        """The JSON of the last primitive sent to ``arm``'s tool, or None if none yet.

        A ``move_base`` names an arm but moves no tool: it is skipped.
        """
        for record in reversed(self.sent):
            if record.arm == arm and record.json.get("action") != "move_base":
                return record.json
        return None

    def record_of(self, handle: Any) -> SentPrimitive | None:
        """The record of a handle this channel sent, or None."""
        return self._by_handle.get(handle)

    def report_error(self, message: str) -> None:
        """Note an executor error seen outside the channel (e.g. in ``step()``)."""
        self.errors.append(message)

    def contacts(self) -> dict[str, int]:
        """Contact onsets summed over every primitive's latest result."""
        total = {"arm_arm": 0, "arm_plant": 0, "arm_fruit": 0}
        for record in self.sent:
            if record.result is None:
                continue
            for kind, n in dict(getattr(record.result, "contacts", {}) or {}).items():
                total[kind] = total.get(kind, 0) + int(n)
        return total

    def report(self) -> list[dict[str, Any]]:
        """The report's ``primitives`` list (every primitive that reached the executor)."""
        for record in self.sent:
            if not record.done:
                self.poll(record.handle)
        return [record.to_report() for record in self.sent]


def contract_validator(profile: Any = None) -> Validator:
    """The contract's checks: schema (pydantic models) and semantics (robot profile).

    Args:
        profile: A ``primitives.profile.RobotProfile``; default ``RobotProfile.default()``.

    Returns:
        A validator returning ``path: reason`` lines (empty when valid).
    """
    from primitives.exceptions import InvalidPrimitiveError
    from primitives.profile import RobotProfile
    from primitives.validation import check_semantics, parse_primitive

    prof = profile if profile is not None else RobotProfile.default()

    def validate(data: dict[str, Any], rail: float) -> list[str]:
        try:
            model = parse_primitive(data)
        except InvalidPrimitiveError as exc:
            return [str(issue) for issue in exc.issues]
        return [str(issue) for issue in check_semantics([model], prof, rail, paths=[""])]

    return validate
