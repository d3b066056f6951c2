"""Base of every harvesting node: services from ``setup``, the blackboard, failures.

Lifecycle, as py_trees has it: ``__init__`` only configures (a tree can be built and
drawn without a simulator); ``setup(**kwargs)`` takes the services (see
:mod:`harvest_bt.behaviours.services`); ``initialise`` starts work; ``update`` polls
and never blocks; ``terminate`` cleans up.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees import common

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.services import need

#: Outcomes a failed truss can end with (the report's ``outcome``).
OUTCOMES: tuple[str, ...] = ("harvested", "dropped", "missed", "skipped", "failed")


class HarvestNode(py_trees.behaviour.Behaviour):
    """A behaviour with the harvest services and a ``/harvest`` blackboard client.

    Subclasses list the services they use in :attr:`SERVICES`.

    Args:
        name: Node name; defaults to the class name.
    """

    #: Services this node needs from ``setup(**kwargs)``.
    SERVICES: tuple[str, ...] = ("clock",)

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name=name or type(self).__name__)
        self.bb = blackboard.client(self)
        self.services: dict[str, Any] = {}

    def setup(self, **kwargs: Any) -> None:
        """Take the services named in :attr:`SERVICES` from ``kwargs``."""
        values = need(kwargs, self.name, *self.SERVICES)
        self.services = dict(zip(self.SERVICES, values, strict=True))
        self.services.update({k: v for k, v in kwargs.items() if k not in self.services})

    def service(self, key: str) -> Any:
        """A service given at setup; raises naming the node if ``setup`` was skipped."""
        try:
            return self.services[key]
        except KeyError:
            raise SetupError(
                f"{self.name}: no {key!r}; call tree.setup({key}=...) before ticking "
                f"(services given: {sorted(self.services)})"
            ) from None

    # -------------------------------------------------------------- helpers
    def _profile(self) -> Any:
        """The ``profile`` service, or the default robot profile (kept as that service)."""
        profile = self.services.get("profile")
        if profile is None:
            from primitives.profile import RobotProfile

            profile = RobotProfile.default()
            self.services["profile"] = profile
        return profile

    @property
    def truss_id(self) -> str:
        """Id of the current target, or ""."""
        target = self.bb.target
        return "" if target is None else str(target.id)

    def fail(self, outcome: str, reason: str, message: str = "") -> common.Status:
        """Record why the current target failed and return FAILURE.

        Args:
            outcome: One of :data:`OUTCOMES` but ``harvested``.
            reason: A word or two (``cut_blocked``, ``3 failed leaf attempts``).
            message: Longer text for ``feedback_message``; default ``reason``.
        """
        if outcome not in OUTCOMES or outcome == "harvested":
            raise SetupError(
                f"{self.name}: outcome {outcome!r} is not a failure; valid: {list(OUTCOMES[1:])}"
            )
        self.feedback_message = message or reason
        self.bb.failure = {"node": self.name, "outcome": outcome, "reason": reason}
        return common.Status.FAILURE
