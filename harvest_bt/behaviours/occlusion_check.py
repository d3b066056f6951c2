"""OcclusionCheck: Q1, is the target's cut point hidden by a leaf?"""

from __future__ import annotations

from py_trees import common

from harvest_bt.behaviours.perceiving import PerceivingNode
from primitives.exceptions import HarvestBTError


class OcclusionCheck(PerceivingNode):
    """Render, ask ``occlusion(obs, target)``, write ``occluded`` and ``occlusion``.

    SUCCESS whatever the answer (the leaf loop reads ``occluded``); FAILURE when there
    is no target or the perceiver cannot answer.

    Args:
        name: Node name.
        reuse_frame: Ask on the frame the previous node left in ``observation`` (when
            nothing moved since) instead of rendering a new one.
    """

    def __init__(self, name: str | None = None, reuse_frame: bool = False) -> None:
        super().__init__(name)
        self.reuse_frame = bool(reuse_frame)

    def update(self) -> common.Status:
        """Ask Q1 once and store the answer."""
        target = self.bb.target
        if target is None:
            return self.fail("failed", "no target", f"{self.name}: no target on the blackboard")
        obs = self.bb.observation if self.reuse_frame else None
        if obs is None:
            obs = self.observe()
        try:
            answer = self.ask("occlusion", obs, target)
        except HarvestBTError as exc:
            return self.fail("failed", "perception", f"{self.name}: {exc}")
        self.bb.occlusion = answer
        self.bb.observation = obs
        self.bb.occluded = bool(answer.occluded)
        if self.bb.occlusion_first is None:
            self.bb.occlusion_first = float(answer.ratio)
        self.feedback_message = f"occluded={answer.occluded} ratio={answer.ratio:.2f}"
        return common.Status.SUCCESS
