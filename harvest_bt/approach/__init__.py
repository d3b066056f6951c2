"""Approach selection: grasp-pose candidates, approach templates, the normal baseline."""

from harvest_bt.approach.candidates import (
    WALL_NORMAL,
    Candidate,
    CandidateSettings,
    Ranking,
    candidate_directions,
    rank_candidates,
)
from harvest_bt.approach.errors import ApproachError
from harvest_bt.approach.free_space import Corridor, DepthOccupancy
from harvest_bt.approach.reach import IKSettings, OneShotIK, ReachCheck, manipulability
from harvest_bt.approach.strategy import (
    STRATEGIES,
    ApproachChoice,
    ApproachSettings,
    ApproachStrategy,
    check_strategy,
    choose_approach,
)
from harvest_bt.approach.templates import (
    TemplateSettings,
    choose_template,
    dominant_occlusion,
    template_bank,
)

__all__ = [
    "STRATEGIES",
    "WALL_NORMAL",
    "ApproachChoice",
    "ApproachError",
    "ApproachSettings",
    "ApproachStrategy",
    "Candidate",
    "CandidateSettings",
    "Corridor",
    "DepthOccupancy",
    "IKSettings",
    "OneShotIK",
    "Ranking",
    "ReachCheck",
    "TemplateSettings",
    "candidate_directions",
    "check_strategy",
    "choose_approach",
    "choose_template",
    "dominant_occlusion",
    "manipulability",
    "rank_candidates",
    "template_bank",
]
