"""Runs a tree against an executor: services, blackboard, ticks and steps.

:class:`TreeRuntime` builds the services every node gets at ``setup`` (the clock,
the channel, the arm registry, the decision log), resets the ``/harvest`` blackboard,
and ticks: service the arms, tick the tree, then advance the executor
``steps_per_tick`` control periods. A post-tick handler keeps one status log for the
whole tree (which nodes changed status at which tick), for the recorder and for
replay, instead of logging in every node.

Per tick the bookkeeping is kept to what changes: the tree is ticked without
py_trees' visitor passes while it has no visitors (:class:`LeanBehaviourTree`), and
the status log compares a flat list of statuses before it builds a dict (a py_trees
``iterate()`` over the ~46 nodes of the CoPick tree costs ~50 us, each tick).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import py_trees
from py_trees import common

from harvest_bt.behaviours import blackboard
from harvest_bt.behaviours.arms import ArmRegistry
from harvest_bt.behaviours.channel import PrimitiveChannel, Validator
from harvest_bt.behaviours.clock import SimClock
from harvest_bt.behaviours.errors import SetupError
from harvest_bt.behaviours.services import DecisionLog
from primitives.exceptions import HarvestBTError


def walk(root: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """Every node under ``root`` in ``root.iterate()``'s order (post-order), as a list.

    The same nodes in the same order as py_trees' generator, ~6x faster (no nested
    generators).
    """
    out = []
    stack = [root]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(node.children)
    out.reverse()
    return out


class LeanBehaviourTree(py_trees.trees.BehaviourTree):
    """A ``BehaviourTree`` whose tick skips the visitor passes while it has no visitors.

    py_trees' ``tick`` walks the whole tree once more after ticking it, for "full"
    visitors, even when there are none. With visitors added, it ticks as py_trees does.
    """

    def tick(
        self,
        pre_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
        post_tick_handler: Callable[[py_trees.trees.BehaviourTree], None] | None = None,
    ) -> None:
        """Tick once, with the handlers, as ``BehaviourTree.tick``."""
        if self.visitors:
            super().tick(pre_tick_handler, post_tick_handler)
            return
        if pre_tick_handler is not None:
            pre_tick_handler(self)
        for handler in self.pre_tick_handlers:
            handler(self)
        for _ in self.root.tick():
            pass
        for handler in self.post_tick_handlers:
            handler(self)
        if post_tick_handler is not None:
            post_tick_handler(self)
        self.count += 1


class TreeRuntime:
    """A tree, its services and its tick loop.

    Args:
        root: The tree's root (e.g. ``build_tree("copick")``).
        executor: Executor (``submit/step/poll/cancel/sim_time``).
        perceiver: A ``Perceiver``.
        observe: Renders the head camera now and returns an ``Observation``.
        validator: Contract check for the channel; default the contract's.
        recorder: Rerun recorder, or None; it is handed to every node's setup.
        steps_per_tick: Executor control periods per tree tick (>= 1).
        working_positions: Rail positions [m] the base works from, in order.
        joint_limits: Optional ``() -> list[str]`` of joints past their limits.
        profile: Robot profile for target reachability (default ``RobotProfile.default()``).
    """

    def __init__(
        self,
        root: py_trees.behaviour.Behaviour,
        executor: Any,
        perceiver: Any,
        observe: Callable[[], Any],
        validator: Validator | None = None,
        recorder: Any = None,
        steps_per_tick: int = 5,
        working_positions: list[float] | None = None,
        joint_limits: Callable[[], list[str]] | None = None,
        profile: Any = None,
    ) -> None:
        if not (isinstance(steps_per_tick, int) and steps_per_tick >= 1):
            raise SetupError(f"steps_per_tick must be an integer >= 1, got {steps_per_tick!r}")
        self.executor = executor
        self.steps_per_tick = steps_per_tick
        self.clock = SimClock.from_executor(executor)
        self.channel = PrimitiveChannel(
            executor,
            validator=validator,
            tick_source=lambda: self.clock.tick,
            rail_source=lambda: float(blackboard.read("rail_position")),
        )
        self.arms = ArmRegistry(self.channel)
        self.decisions = DecisionLog(self.clock)
        positions = list(working_positions) if working_positions else [0.0]
        blackboard.reset(
            working_positions=positions, rail_position=positions[0], work_rail=positions[0]
        )
        self.tree = LeanBehaviourTree(root)
        #: Called after every executor control step (e.g. to log body poses).
        self.step_hooks: list[Callable[[], None]] = []
        self.status_log: list[tuple[int, dict[str, str]]] = []
        self._last_status: dict[str, str] = {}
        self._last_nodes: list[py_trees.behaviour.Behaviour] = []
        self._last_codes: list[common.Status] = []
        #: Whether the last tick changed a node's status or the tree's nodes (a
        #: recorder logs statuses only then).
        self.status_changed = False
        self.tree.add_post_tick_handler(self._post_tick)
        self.tree.setup(
            executor=executor,
            perceiver=perceiver,
            recorder=recorder,
            clock=self.clock,
            channel=self.channel,
            arms=self.arms,
            decisions=self.decisions,
            observe=observe,
            joint_limits=joint_limits,
            profile=profile,
        )

    def _post_tick(self, tree: py_trees.trees.BehaviourTree) -> None:
        nodes = walk(tree.root)
        codes = [node.status for node in nodes]
        if codes == self._last_codes and nodes == self._last_nodes:
            self.status_changed = False
            return  # no node changed status (the common tick): nothing to log
        self.status_changed = True
        self._last_nodes, self._last_codes = nodes, codes
        statuses = {node.name: node.status.value for node in nodes}
        changed = {k: v for k, v in statuses.items() if self._last_status.get(k) != v}
        if changed:
            self.status_log.append((self.clock.tick, changed))
        self._last_status = statuses

    def statuses(self) -> dict[str, str]:
        """Every node's status after the last tick, by name."""
        return dict(self._last_status)

    def tick(self) -> common.Status:
        """Service the arms, tick the tree once, step the executor; the root's status."""
        self.arms.service()
        self.tree.tick()
        self.clock.tick += 1
        for _ in range(self.steps_per_tick):
            try:
                self.executor.step()
            except HarvestBTError as exc:
                self.channel.report_error(f"step: {exc}")
                break
            for hook in self.step_hooks:
                hook()
        return self.tree.root.status

    @property
    def done(self) -> bool:
        """The row is done and both arms are free."""
        return (
            bool(blackboard.read("row_done"))
            and all(self.arms.is_free(a) for a in ("left", "right"))
            and not self.channel.running()
        )

    def run(self, max_sim_time: float = 600.0, max_ticks: int = 1_000_000) -> bool:
        """Tick until :attr:`done` or a limit; True when the row was finished.

        Args:
            max_sim_time: Simulated-time limit [s].
            max_ticks: Tick limit.
        """
        for _ in range(max_ticks):
            if self.done:
                return True
            if self.clock.now() >= max_sim_time:
                return False
            self.tick()
        return self.done
