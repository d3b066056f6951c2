"""What a tree node adds to its primitive for an approach strategy.

The grasp-leaf and cut-and-grip nodes call :func:`approach_fields` with the strategy
they were built with. ``normal`` adds nothing (the executor's default approach is the
plant-wall normal, +x), so the primitives of the baseline tree stay as they were;
``candidates`` and ``templates`` add ``approach`` (a unit vector, world frame), chosen
from the node's fresh frame, the truss axis from shape completion and the executor's
robot model and current state.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from harvest_bt.approach.strategy import ApproachChoice, check_strategy, choose_approach
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.observation import Observation
from harvest_bt.perception.shape_completion import complete_truss


def truss_axis_from_frame(obs: Observation, box: tuple[int, int, int, int] | None) -> Any:
    """The completed truss's axis in the truss box, or None when no fruit fits."""
    try:
        return np.array(complete_truss(obs, box).axis)
    except PerceptionError:
        return None


def approach_fields(
    strategy: str,
    obs: Observation | None,
    point: Any,
    arm: str,
    executor: Any,
    box: tuple[int, int, int, int] | None = None,
) -> tuple[dict[str, Any], ApproachChoice]:
    """Primitive fields for a strategy, and the choice (for the decision log).

    Args:
        strategy: ``normal``, ``candidates`` or ``templates``.
        obs: The node's frame (unused by ``normal``).
        point: Tool target [m], world.
        arm: Arm that moves.
        executor: The executor (its ``model`` and ``data`` are read, never written).
        box: Image box of the target truss (for its axis), or None.

    Raises:
        ApproachError: unknown strategy, or an executor without a model and data.
    """
    strategy = check_strategy(strategy)
    if strategy == "normal":
        return {}, choose_approach("normal", obs, point)
    model = getattr(executor, "model", None)
    data = getattr(executor, "data", None)
    axis = truss_axis_from_frame(obs, box) if obs is not None else None
    choice = choose_approach(strategy, obs, point, arm=arm, model=model, data=data, axis=axis)
    return {"approach": [round(c, 6) for c in choice.direction]}, choice
