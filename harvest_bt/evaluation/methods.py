"""The methods an evaluation compares: a tree, and which perceiver it asks.

==================  =================  =====================================================
method              tree               perceiver
==================  =================  =====================================================
``copick``          ``copick``         the run's ``--perceiver`` (CoPickVLM, Algorithm 1)
``single_arm``      ``single_arm``     the run's (cut without moving leaves)
``offset_cut``      ``offset_cut``     the run's (cut point = fruit centre + (0, .06, .06) m)
``no_reevaluate``   ``no_reevaluate``  the run's (lift once, cut without looking again)
``oracle``          ``copick``         ``oracle``: ground truth, **upper bound**
==================  =================  =====================================================
"""

from __future__ import annotations

from dataclasses import dataclass

from harvest_bt.evaluation.errors import EvaluationError


@dataclass(frozen=True)
class Method:
    """One compared method.

    Attributes:
        name: Method name (a row label of the summary table).
        tree: Tree name for :func:`harvest_bt.behaviours.trees.build_tree`.
        perceiver: Perceiver it always uses, or None for the run's ``--perceiver``.
        upper_bound: True when it reads ground truth (labelled so in every output).
        description: One line for tables and ``--help``.
    """

    name: str
    tree: str
    perceiver: str | None
    upper_bound: bool
    description: str

    def perceiver_for(self, run_perceiver: str) -> str:
        """The perceiver this method uses in a run whose ``--perceiver`` is given."""
        return self.perceiver or run_perceiver


#: Methods by name, in the order tables list them.
METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("copick", "copick", None, False, "dual arm, leaf removal, re-evaluation"),
        Method("single_arm", "single_arm", None, False, "cutter alone, leaves untouched"),
        Method("offset_cut", "offset_cut", None, False, "cut point = fruit + (0, 0.06, 0.06) m"),
        Method("no_reevaluate", "no_reevaluate", None, False, "lift once, no second look"),
        Method("oracle", "copick", "oracle", True, "copick on ground truth (upper bound)"),
    )
}


def get_method(name: str) -> Method:
    """The method called ``name``.

    Raises:
        EvaluationError: Unknown name; the message lists the valid ones.
    """
    try:
        return METHODS[name]
    except KeyError:
        raise EvaluationError(f"unknown method {name!r}; valid methods: {list(METHODS)}") from None


def parse_methods(text: str) -> list[str]:
    """Method names from a comma list (``copick,single_arm``), checked, duplicates dropped."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise EvaluationError(f"--tree: no method named; valid methods: {list(METHODS)}")
    out: list[str] = []
    for n in names:
        get_method(n)
        if n not in out:
            out.append(n)
    return out
