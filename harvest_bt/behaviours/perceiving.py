"""Base of the nodes that render the head camera and ask the perceiver a question."""

from __future__ import annotations

from typing import Any

from harvest_bt.behaviours.node import HarvestNode


class PerceivingNode(HarvestNode):
    """A node that renders a frame and asks a question, logging the decision."""

    SERVICES = ("clock", "perceiver", "observe", "decisions")

    def observe(self) -> Any:
        """Render the head camera now (an ``Observation``)."""
        return self.service("observe")()

    def ask(self, question: str, obs: Any, target: Any = None, **extra: Any) -> Any:
        """Ask ``perceiver.<question>(obs[, target])`` and log it as a decision."""
        perceiver = self.service("perceiver")
        method = getattr(perceiver, question)
        call = (lambda: method(obs)) if target is None else (lambda: method(obs, target))
        truss = "" if target is None else str(target.id)
        return self.service("decisions").ask(
            type(self).__name__, truss, question, call, extra=extra or None
        )
