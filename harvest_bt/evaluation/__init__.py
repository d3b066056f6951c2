"""Evaluation at scale: seeded episode plans, local and Ray backends, resume, summaries.

``harvest-bt eval`` is the command line of this package; from Python::

    from harvest_bt.evaluation import EvalSettings, LocalBackend, make_plan, run_evaluation

    plan = make_plan(10, ["easy", "hard"], ["copick", "single_arm"], settings=EvalSettings())
    run_evaluation(plan, "runs/eval", LocalBackend(workers=2))
"""

from harvest_bt.evaluation.backends import (
    BACKENDS,
    Backend,
    InlineBackend,
    LocalBackend,
    RayBackend,
    make_backend,
)
from harvest_bt.evaluation.errors import EvaluationError
from harvest_bt.evaluation.methods import METHODS, Method, get_method, parse_methods
from harvest_bt.evaluation.plan import (
    PLAN_DIFFICULTIES,
    EpisodeSpec,
    EvalSettings,
    check_settings,
    episode_key,
    make_plan,
    parse_difficulties,
)
from harvest_bt.evaluation.results import RunDir
from harvest_bt.evaluation.runner import RunReport, run_evaluation
from harvest_bt.evaluation.summary import build_summary, summarise, wilson_interval, write_summary
from harvest_bt.evaluation.task import EpisodeOutcome, call_episode, outcome_view, run_spec

__all__ = [
    "BACKENDS",
    "METHODS",
    "PLAN_DIFFICULTIES",
    "Backend",
    "EpisodeOutcome",
    "EpisodeSpec",
    "EvalSettings",
    "EvaluationError",
    "InlineBackend",
    "LocalBackend",
    "Method",
    "RayBackend",
    "RunDir",
    "RunReport",
    "build_summary",
    "call_episode",
    "check_settings",
    "episode_key",
    "get_method",
    "make_backend",
    "make_plan",
    "outcome_view",
    "parse_difficulties",
    "parse_methods",
    "run_evaluation",
    "run_spec",
    "summarise",
    "wilson_interval",
    "write_summary",
]
