"""Perception: the three CoPickVLM questions (occlusion, leaf grasp point, cut point).

Perceivers: :class:`ColorPerceiver` (default; images and calibration only),
:class:`OraclePerceiver` (ground truth, the labelled upper bound) and
:class:`VLMPerceiver` (an OpenAI-compatible vision model).
"""

from harvest_bt.perception.answers import (
    Answer,
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.base import Perceiver
from harvest_bt.perception.color import ColorPerceiver
from harvest_bt.perception.color_config import ColorConfig
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.geometry import backproject, window_depth
from harvest_bt.perception.grasp_score import GraspScoreWeights, leaf_grasp_score
from harvest_bt.perception.observation import Intrinsics, Observation
from harvest_bt.perception.vlm import VLMPerceiver
from harvest_bt.perception.vlm_client import VLMConfig
from harvest_bt.perception.vlm_schema import answer_schema

__all__ = [
    "Answer",
    "ColorConfig",
    "ColorPerceiver",
    "CutPointAnswer",
    "GraspScoreWeights",
    "Intrinsics",
    "Observation",
    "OcclusionAnswer",
    "PerceptionError",
    "Perceiver",
    "PointAnswer",
    "TrussRef",
    "TrussesAnswer",
    "VLMConfig",
    "VLMPerceiver",
    "answer_schema",
    "backproject",
    "leaf_grasp_score",
    "window_depth",
]
