"""The Perceiver protocol: the three CoPickVLM questions plus truss finding."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.observation import Observation


@runtime_checkable
class Perceiver(Protocol):
    """What the behaviour tree asks of perception.

    Attributes:
        name: Short name (``color``, ``oracle``, ``vlm``).
        upper_bound: True only for a perceiver that reads ground truth (the oracle).
    """

    name: str
    upper_bound: bool

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        """Ripe trusses in view, with image boxes and world positions."""
        ...

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        """Q1: is the truss's cut point hidden by a leaf, and by how much."""
        ...

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        """Q2: where to grasp the occluding leaf (pixel and world point)."""
        ...

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: the peduncle cut point (pixel, world point, axis if known)."""
        ...
