"""The episode plan: every (difficulty, method, seed) an evaluation runs, each with a key.

Every method runs on the same seeds (paired comparison): ``--episodes N --seed-start S``
gives seeds ``S .. S+N-1`` for each difficulty and method. The plan is ordered seed by
seed, so the running success rate of a partial run covers every method and difficulty.
An episode's key, ``"{difficulty}/{method}/{seed}"``, is stable: it names the same
episode in every run with the same :class:`EvalSettings`, and resuming skips the keys
``results.jsonl`` already holds.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from harvest_bt.evaluation.errors import EvaluationError
from harvest_bt.evaluation.methods import get_method

#: Difficulties a plan may name (``mixed``: one truss of each class per episode).
PLAN_DIFFICULTIES = ("easy", "moderate", "hard", "mixed")


@dataclass(frozen=True)
class EvalSettings:
    """Options shared by every episode of a run (stored in ``DIR/run.json``).

    Attributes:
        perceiver: The run's perceiver (``color``, ``oracle``, ``vlm``); the ``oracle``
            method uses the oracle whatever this says.
        approach: ``normal``, ``candidates`` or ``templates``.
        max_sim_time_s: Simulated-time limit per episode [s].
        max_leaf_attempts: Leaf attempts per truss (>= 1).
        n_plants: Plants per scene for a single difficulty (one truss each).
        noise: Sensor noise on.
    """

    perceiver: str = "color"
    approach: str = "normal"
    max_sim_time_s: float = 90.0
    max_leaf_attempts: int = 4
    n_plants: int = 1
    noise: bool = True

    def __post_init__(self) -> None:
        if not (self.max_sim_time_s > 0.0):
            raise EvaluationError(f"max_sim_time_s must be > 0 [s], got {self.max_sim_time_s!r}")
        if not (isinstance(self.n_plants, int) and 1 <= self.n_plants <= 8):
            raise EvaluationError(f"n_plants must be an integer in 1..8, got {self.n_plants!r}")

    def to_json(self) -> dict[str, Any]:
        """The settings as plain JSON."""
        return asdict(self)


@dataclass(frozen=True)
class EpisodeSpec:
    """One planned episode: everything a worker needs to run it.

    Attributes:
        difficulty: Scene class (``easy``, ``moderate``, ``hard``, ``mixed``).
        method: Method name (:data:`harvest_bt.evaluation.methods.METHODS`).
        seed: Scene and sensor-noise seed.
        settings: The run's shared options.
    """

    difficulty: str
    method: str
    seed: int
    settings: EvalSettings

    @property
    def key(self) -> str:
        """Stable key ``"{difficulty}/{method}/{seed}"``."""
        return episode_key(self.difficulty, self.method, self.seed)

    @property
    def tree(self) -> str:
        """Tree name the method runs."""
        return get_method(self.method).tree

    @property
    def perceiver(self) -> str:
        """Perceiver the method asks in this run."""
        return get_method(self.method).perceiver_for(self.settings.perceiver)

    @property
    def upper_bound(self) -> bool:
        """True for a ground-truth method."""
        return get_method(self.method).upper_bound or self.perceiver == "oracle"

    def to_json(self) -> dict[str, Any]:
        """What the results file records about the plan of this episode."""
        return {
            "key": self.key,
            "difficulty": self.difficulty,
            "method": self.method,
            "seed": self.seed,
            "tree": self.tree,
            "perceiver": self.perceiver,
            "upper_bound": self.upper_bound,
        }


def episode_key(difficulty: str, method: str, seed: int) -> str:
    """The stable key of an episode."""
    return f"{difficulty}/{method}/{seed}"


def parse_difficulties(text: str) -> list[str]:
    """Difficulties from a comma list (``easy,moderate,hard``), checked, duplicates dropped."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise EvaluationError(f"--difficulty: none named; valid: {list(PLAN_DIFFICULTIES)}")
    out: list[str] = []
    for n in names:
        if n not in PLAN_DIFFICULTIES:
            raise EvaluationError(
                f"--difficulty: {n!r} is not valid; valid: {list(PLAN_DIFFICULTIES)}"
            )
        if n not in out:
            out.append(n)
    return out


def check_settings(settings: EvalSettings, methods: list[str]) -> None:
    """Check every method's episode options with the episode's own validation.

    Raises:
        EvaluationError: The first invalid option (perceiver, tree, approach, attempts),
            with the episode module's message (which lists the valid choices), or the
            VLM perceiver without a configured endpoint.
    """
    from harvest_bt.episode import EpisodeConfig
    from primitives.exceptions import HarvestBTError

    for name in methods:
        m = get_method(name)
        try:
            EpisodeConfig(
                seed=0,
                difficulty="easy",
                perceiver=m.perceiver_for(settings.perceiver),
                tree=m.tree,
                max_leaf_attempts=settings.max_leaf_attempts,
                approach=settings.approach,
                max_sim_time_s=settings.max_sim_time_s,
            )
        except HarvestBTError as exc:
            raise EvaluationError(f"method {name!r}: {exc}") from exc
        if m.perceiver_for(settings.perceiver) == "vlm":
            # Every episode would fail the same way: say so once, before anything runs.
            from harvest_bt.perception.vlm_client import VLMConfig

            try:
                VLMConfig.from_env()
            except HarvestBTError as exc:
                raise EvaluationError(f"method {name!r}, --perceiver vlm: {exc}") from exc


def make_plan(
    episodes: int,
    difficulties: list[str],
    methods: list[str],
    seed_start: int = 0,
    settings: EvalSettings | None = None,
) -> list[EpisodeSpec]:
    """Every episode of a run, seed by seed.

    Args:
        episodes: Episodes per difficulty per method (>= 1).
        difficulties: Scene classes, each in :data:`PLAN_DIFFICULTIES`.
        methods: Method names, each in :data:`~harvest_bt.evaluation.methods.METHODS`.
        seed_start: First seed (>= 0).
        settings: Shared options (defaults if None).

    Raises:
        EvaluationError: Bad counts, seeds, names or duplicates.
    """
    settings = settings or EvalSettings()
    if not (isinstance(episodes, int) and episodes >= 1):
        raise EvaluationError(f"--episodes must be an integer >= 1, got {episodes!r}")
    if not (isinstance(seed_start, int) and seed_start >= 0):
        raise EvaluationError(f"--seed-start must be an integer >= 0, got {seed_start!r}")
    for d in difficulties:
        if d not in PLAN_DIFFICULTIES:
            raise EvaluationError(
                f"difficulty {d!r} is not valid; valid: {list(PLAN_DIFFICULTIES)}"
            )
    for m in methods:
        get_method(m)
    for label, names in (("difficulties", difficulties), ("methods", methods)):
        if not names or len(set(names)) != len(names):
            raise EvaluationError(f"{label} must be non-empty and distinct, got {names!r}")
    return [
        EpisodeSpec(d, m, seed, settings)
        for seed in range(seed_start, seed_start + episodes)
        for d in difficulties
        for m in methods
    ]
