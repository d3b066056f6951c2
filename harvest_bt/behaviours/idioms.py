"""Subtree builders users reuse, as ``py_trees.idioms`` does.

:func:`copick_loop` is CoPickVLM's Algorithm 1 for one target: while the cut point is
hidden and attempts remain, grasp the leaf and re-evaluate; then cut-and-grip, place
and release the leaf. :func:`harvest_row` wraps a per-truss subtree into the whole
job: choose targets by cost until none is left within reach, step the base, until the
row is done, all under a reactive safety guard.

The nodes share the ``/harvest`` blackboard (keys in
:mod:`harvest_bt.behaviours.blackboard`).
"""

from __future__ import annotations

import py_trees

from harvest_bt.behaviours.clock import SimTimeout
from harvest_bt.behaviours.cut_and_grip import CutAndGrip, CutSource
from harvest_bt.behaviours.cut_through import CutThrough, LetGoIfBlocked, WaitForRetraction
from harvest_bt.behaviours.grasp_leaf import GraspLeaf, HomeAfterBackOff
from harvest_bt.behaviours.home import HomeIfAway, HomeInBackground, clear_view
from harvest_bt.behaviours.leaf_loop import LeafLoop
from harvest_bt.behaviours.move_base import MoveBase
from harvest_bt.behaviours.occlusion_check import OcclusionCheck
from harvest_bt.behaviours.outcome import RecordOutcome
from harvest_bt.behaviours.place import Place
from harvest_bt.behaviours.position_base import PositionBase
from harvest_bt.behaviours.re_evaluate import ReEvaluate
from harvest_bt.behaviours.release_leaf import ReleaseLeaf
from harvest_bt.behaviours.safety import SafetyGuard
from harvest_bt.behaviours.select_target import RAIL_SLACK_M, SIDE_WEIGHT, SelectTarget

Behaviour = py_trees.behaviour.Behaviour

#: Default number of leaf attempts per truss.
DEFAULT_MAX_LEAF_ATTEMPTS = 4

#: Consecutive failed leaf attempts that skip a truss (the VR paper's protocol).
MAX_FAILED_ATTEMPTS = 3

#: Simulated time one leaf attempt may take before it counts as failed [s]. At 10 s, two
#: of colour hard seeds 0-31 (2, 3) lost a grasp that held after 9.6-9.7 s: the lift
#: (0.3 s) was cancelled and the hand let go; failed grasps end by themselves in 2-8 s.
LEAF_ATTEMPT_TIMEOUT_S = 12.0


def leaf_attempt(
    re_evaluate: bool = True, approach: str = "normal", timeout: float = LEAF_ATTEMPT_TIMEOUT_S
) -> Behaviour:
    """One leaf attempt: grasp and lift the occluding leaf, then (optionally) look again.

    Without re-evaluation the attempt trusts the lift: it marks the cut point visible.
    The attempt is bounded by ``timeout`` seconds of simulated time (a stalled grasp
    is cancelled and counts as a failed attempt); the hand's retraction from the
    previous attempt does not count.

    Args:
        re_evaluate: Look again after the lift.
        approach: Approach strategy of the grasp (``normal``, ``candidates``, ``templates``).
        timeout: Simulated-time bound of the attempt [s].
    """
    seq = py_trees.composites.Sequence(name="Leaf attempt", memory=True)
    seq.add_child(GraspLeaf(approach=approach))
    if re_evaluate:
        seq.add_child(ReEvaluate())
    else:
        seq.add_child(
            py_trees.behaviours.SetBlackboardVariable(
                name="Assume clear",
                variable_name="/harvest/occluded",
                variable_value=False,
                overwrite=True,
            )
        )
    return SimTimeout("Leaf attempt timeout", seq, duration=timeout, pause_while_retracting="right")


def pick_and_record(pick: Behaviour) -> Behaviour:
    """Run ``pick``; record ``harvested``, or on failure free the hand and record why."""
    success = py_trees.composites.Sequence(name="Pick", memory=True)
    success.add_children([pick, RecordOutcome(harvested=True)])
    cleanup = py_trees.composites.Sequence(name="Clean up", memory=True)
    let_go = py_trees.decorators.FailureIsSuccess(
        name="Let go anyway", child=ReleaseLeaf(name="ReleaseLeaf (clean up)")
    )
    cleanup.add_children([let_go, RecordOutcome()])
    either = py_trees.composites.Selector(name="Pick or record", memory=True)
    either.add_children([success, cleanup])
    return either


def copick_loop(
    max_leaf_attempts: int = DEFAULT_MAX_LEAF_ATTEMPTS,
    max_failed: int = MAX_FAILED_ATTEMPTS,
    re_evaluate: bool = True,
    cut_source: CutSource = "perceiver",
    name: str = "CoPick",
    approach: str = "normal",
    cut_when_stuck: bool = True,
    let_go_retry: bool = True,
) -> Behaviour:
    """CoPickVLM for the current target: uncover, cut-and-grip, release the leaf, place.

    Before the leaf loop the base moves so both tools reach the truss and the camera
    looks again from there; once the truss is cut and held the hand lets the leaf go
    and goes home while the cutter carries the truss to the bin (:func:`deliver`; the
    base moves, if needed, so the cutter reaches the bin).

    When the leaf loop gives up (``max_failed`` consecutive failed attempts, or
    ``max_leaf_attempts`` without uncovering the cut point) the truss is skipped with
    that reason if ``cut_when_stuck`` is False (the VR paper's protocol); if True
    (default) the cutter tries anyway (:class:`CutThrough`) and the cut's physical gate
    decides: a leaf between the blades ends it ``cut_blocked``.

    Args:
        max_leaf_attempts: Most leaf attempts per truss.
        max_failed: Consecutive failed attempts that skip the truss.
        re_evaluate: Look again after each lift (False: trust the lift).
        cut_source: ``perceiver`` (Q3) or ``offset`` (fruit centre + fixed offset).
        name: Name of the subtree's root.
        approach: Approach strategy of the grasp and the cut (``normal``,
            ``candidates``, ``templates``).
        cut_when_stuck: Cut through the leaves when the leaf loop gives up (else skip).
        let_go_retry: When the cut ends short (``collision``, ``ik_stalled``,
            ``unreachable``) with the leaf held, release it, send the hand home and cut
            once more (:class:`LetGoIfBlocked`), without first trying the cut's other
            approaches with the hand still in the way. That cut's way to its pre-cut
            pose is planned (``transit`` ``planned``): the leaf let go falls back over
            the peduncle, and a straight line there dragged it between the blades
            (colour moderate seeds 8, 43 and 48 ``cut_blocked``, 35 ``collision``; seeds
            0-49: harvested 43 -> 45 of 50, 12 and 25 lost; easy and hard unchanged).
    """
    uncover: Behaviour = LeafLoop(
        "Uncover",
        leaf_attempt(re_evaluate, approach),
        max_attempts=max_leaf_attempts,
        max_failed=max_failed,
    )
    if cut_when_stuck:
        through = py_trees.composites.Sequence(name="Cut through", memory=True)
        # A hand that backed off a failed grasp waits in front of the leaf: home first.
        through.add_children([CutThrough(), HomeAfterBackOff(name="Hand home (cut through)")])
        either = py_trees.composites.Selector(name="Uncover or cut through", memory=True)
        either.add_children([uncover, through])
        uncover = either
    cut: Behaviour = CutAndGrip(
        source=cut_source,
        approach=approach,
        reach_retries_leaf_held=0 if let_go_retry else None,
    )
    if let_go_retry:
        again = py_trees.composites.Sequence(name="Let go and cut", memory=True)
        again.add_children(
            [
                LetGoIfBlocked(),
                WaitForRetraction(name="Cutter home first", arm="left"),
                ReleaseLeaf(name="ReleaseLeaf (for the cutter)"),
                HomeIfAway(name="Hand out of the way", arm="right"),
                CutAndGrip(
                    name="CutAndGrip (hand away)",
                    source=cut_source,
                    approach=approach,
                    reach_retries=1,
                    reuse_cut_point=True,
                    transit="planned",
                ),
            ]
        )
        either = py_trees.composites.Selector(name="Cut", memory=True)
        either.add_children([cut, again])
        cut = either
    seq = py_trees.composites.Sequence(name=name, memory=True)
    seq.add_children(
        [
            OcclusionCheck(reuse_frame=True),
            PositionBase(goal="truss", ask_cut=cut_source == "perceiver"),
            OcclusionCheck(name="OcclusionCheck (new view)", reuse_frame=True),
            uncover,
            cut,
            deliver(),
        ]
    )
    return seq


def deliver(place: str = "bin") -> Behaviour:
    """Deliver the held truss with both arms at once.

    The hand lets the leaf go and goes home while the cutter carries the truss to
    ``place`` (the base moves, when it must, once both arms are still:
    :class:`PositionBase` waits for them). Measured against the sequence it replaces
    (release, hand home, then the carry): see the README's cycle-time figures. The
    delivery ends with the place: the hand's way home runs on
    (:class:`HomeInBackground`) and the next node that needs the hand (the next
    ``clear_view``) waits for it; on colour hard seeds 0-31 the hand's home ended
    0-2.3 s (mean 0.8 s) after the place.

    A parallel that succeeds when both branches did; a failure of either stops the
    other (its arm retracts) and fails the truss with that branch's reason.
    """
    hand = py_trees.composites.Sequence(name="Hand away", memory=True)
    hand.add_children([ReleaseLeaf(), HomeInBackground(name="Hand home", arm="right")])
    truss = py_trees.composites.Sequence(name="To the bin", memory=True)
    truss.add_children([PositionBase(goal="place", place=place), Place(place=place)])
    par = py_trees.composites.Parallel(
        name="Deliver", policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=True)
    )
    par.add_children([hand, truss])
    return par


def cut_only(
    cut_source: CutSource = "perceiver", name: str = "Cut only", approach: str = "normal"
) -> Behaviour:
    """Single-arm baseline: cut-and-grip and place, leaves left where they are."""
    seq = py_trees.composites.Sequence(name=name, memory=True)
    seq.add_children(
        [
            OcclusionCheck(reuse_frame=True),
            PositionBase(goal="truss", with_leaf=False, ask_cut=cut_source == "perceiver"),
            OcclusionCheck(name="OcclusionCheck (new view)", reuse_frame=True),
            CutAndGrip(source=cut_source, approach=approach),
            PositionBase(goal="place"),
            Place(),
        ]
    )
    return seq


def harvest_row(
    per_truss: Behaviour,
    arms: tuple[str, ...] = ("left", "right"),
    name: str = "Harvest row",
    side_weight: float = SIDE_WEIGHT,
    rail_slack: float = RAIL_SLACK_M,
) -> Behaviour:
    """The whole row: target by target, then the next working position, under a guard.

    Args:
        per_truss: The subtree that works on ``target`` (e.g. :func:`copick_loop`).
        arms: Arms that must reach a truss for it to be a target.
        name: Name of the root.
        side_weight: :class:`SelectTarget`'s weight of the cutter's side in its cost
            [1/m] (0: occlusion and distance only).
        rail_slack: How far along the rail the base may move for a truss to count as
            within reach [m] (:data:`~harvest_bt.behaviours.select_target.RAIL_SLACK_M`:
            ``per_truss`` positions the base for its target first, as
            :func:`copick_loop` and :func:`cut_only` do; 0 for one that does not).
    """
    truss = py_trees.composites.Sequence(name="Next truss", memory=True)
    # Arms home first, so the camera looks for the next target with them out of its
    # view (the colour perceiver takes an arm in front of a truss for a leaf).
    truss.add_children(
        [
            clear_view(),
            PositionBase(name="Back to work", goal="work"),
            SelectTarget(arms=arms, side_weight=side_weight, rail_slack=rail_slack),
            pick_and_record(per_truss),
        ]
    )
    move = py_trees.composites.Sequence(name="Next position", memory=True)
    move.add_children([clear_view(name="Home both"), MoveBase()])
    work = py_trees.composites.Selector(name="Work", memory=True)
    work.add_children([truss, move])
    root = py_trees.composites.Selector(name=name, memory=False)
    root.add_children([SafetyGuard(), work])
    return root
