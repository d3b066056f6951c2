"""SelectTarget: choose the next truss by an occlusion, distance and row-side cost.

After the VR expert-capture paper's path reward: experts picked the least occluded,
nearest fruit first. Each ripe truss in view that is within reach of the arms named in
``arms`` (the workspace boxes of the robot profile, shifted by the base's rail
position) and not dealt with yet gets

    cost = occlusion_weight * occlusion_ratio + distance_weight * distance
           + side_weight * behind

where ``distance`` [m] runs from the last truss dealt with (from the base's working
position at first) and ``behind`` [m] is how much farther than :data:`SIDE_BAND_M`
the truss lies from the candidate farthest towards the cutter's side (the side of the
cutter arm's workspace) along the row: the trusses on that side come first
(:data:`SIDE_WEIGHT`), while blobs of one truss (a truss seen in pieces between
leaves) are ordered by occlusion and distance alone. The cheapest becomes
``target``; the rest, in cost order, ``targets``. FAILURE when none is left here (the
row idiom then moves the base).
"""

from __future__ import annotations

import math

from py_trees import common

from harvest_bt.behaviours.perceiving import PerceivingNode
from primitives.exceptions import HarvestBTError

#: Trusses closer than this to one dealt with (failed, skipped, dropped) are the same
#: truss [m].
SAME_TRUSS_M = 0.10
#: ... and this close to one harvested [m]: a harvested truss is in the bin, so a truss
#: seen near where it hung is another one, unless it is the same detection within the
#: perceiver's scatter between views (3-4 cm measured). In rows, trusses of neighbouring
#: plants hang within 10 cm of each other (mixed seed 9: plant 1's truss 8.6 cm from
#: where plant 0's was harvested was taken for it and never tried).
HARVESTED_SAME_TRUSS_M = 0.03
#: Weight of a truss's lag behind the truss farthest towards the cutter's side, along
#: the row, in the cost [1/m] (beyond :data:`SIDE_BAND_M`): the trusses on that side
#: come first. The cutter's forearm reaches across its own side to a cut: on the
#: default scene (seed 0), harvesting from the other end, its wrist pressed the next
#: plant's truss at 750 N while cutting and carrying; with that side harvested first
#: it met no hanging truss (fruit forces 0 / 63 / 752 N -> 4 / 0 / 0).
SIDE_WEIGHT = 20.0
#: A truss counts as within reach when the arms reach it with the base up to this far
#: along the rail from where it is [m]: the per-truss subtree moves the base for its
#: target first (``PositionBase(goal="truss")``). In rows of 3 plants a truss hanging
#: sideways from the end plant lay 5 cm beyond the arms' shared workspace from the
#: working position and was never tried (mixed seed 16: "not detected"); rows (mixed
#: 0-23): never tried 9 -> 2, harvested with no fruit crushed 30 -> 34 of 72.
RAIL_SLACK_M = 0.10
#: Lags along the row up to this count for nothing [m]: the colour perceiver sees a
#: truss behind leaves as several blobs a few cm apart (hard 32: four within 6 cm),
#: which are ordered by occlusion and distance (a side term over them lost hard 32).
SIDE_BAND_M = 0.10


class SelectTarget(PerceivingNode):
    """Find the ripe trusses in view and choose the next target.

    Args:
        name: Node name.
        arms: Arms that must reach the truss (``("left", "right")`` for CoPickVLM).
        occlusion_weight: Weight of the occluded share in the cost [1].
        distance_weight: Weight of the distance in the cost [1/m].
        margin: Keep this far inside the workspace boxes [m].
        cutter: The arm that cuts; its side of the row comes first.
        side_weight: Weight of the lag behind the truss farthest towards the
            cutter's side in the cost [1/m] (:data:`SIDE_WEIGHT`; 0: none).
        rail_slack: How far along the rail the base may move for a truss to be
            within reach [m] (0: from where it is; :data:`RAIL_SLACK_M` when the
            per-truss subtree positions the base first, as :func:`harvest_row`'s do).
    """

    def __init__(
        self,
        name: str | None = None,
        arms: tuple[str, ...] = ("left", "right"),
        occlusion_weight: float = 1.0,
        distance_weight: float = 2.0,
        margin: float = 0.03,
        cutter: str = "left",
        side_weight: float = SIDE_WEIGHT,
        rail_slack: float = 0.0,
    ) -> None:
        super().__init__(name)
        self.arms = tuple(arms)
        self.occlusion_weight = float(occlusion_weight)
        self.distance_weight = float(distance_weight)
        self.margin = float(margin)
        self.cutter = str(cutter)
        self.side_weight = float(side_weight)
        if not rail_slack >= 0.0:
            raise ValueError(f"rail_slack must be >= 0 m, got {rail_slack!r}")
        self.rail_slack = float(rail_slack)

    def cutter_side(self) -> float:
        """+1 when the cutter's workspace lies towards +y of the other arm's, else -1."""
        profile = self._profile()
        other = "right" if self.cutter == "left" else "left"
        return 1.0 if profile.arm(self.cutter).centre_y >= profile.arm(other).centre_y else -1.0

    def reachable(self, position: tuple[float, float, float], rail: float) -> bool:
        """Whether every arm in :attr:`arms` reaches ``position`` from one rail position.

        That rail position lies within :attr:`rail_slack` of ``rail`` and in the
        profile's rail range.
        """
        profile = self._profile()
        r_lo, r_hi = profile.rail_range
        r_lo, r_hi = max(r_lo, rail - self.rail_slack), min(r_hi, rail + self.rail_slack)
        y = float(position[1])
        for arm in self.arms:
            lo, hi = profile.arm(arm).workspace_at(0.0)
            for axis in (0, 2):
                if not (lo[axis] + self.margin <= float(position[axis]) <= hi[axis] - self.margin):
                    return False
            # the arm's box holds y from these rail positions
            r_lo = max(r_lo, y - (hi[1] - self.margin))
            r_hi = min(r_hi, y - (lo[1] + self.margin))
        return r_lo <= r_hi + 1e-9

    def _handled(self, position: tuple[float, float, float]) -> bool:
        """Whether a truss seen at ``position`` is one dealt with already."""
        for record in self.bb.outcomes.values():
            radius = HARVESTED_SAME_TRUSS_M if record.outcome == "harvested" else SAME_TRUSS_M
            if math.dist(position, record.position) < radius:
                return True
        return False

    def update(self) -> common.Status:
        """Choose the cheapest reachable truss not yet dealt with."""
        self.bb.target = None
        obs = self.observe()
        try:
            found = self.ask("find_trusses", obs)
        except HarvestBTError as exc:
            self.feedback_message = f"{self.name}: {exc}"
            return common.Status.FAILURE
        rail = float(self.bb.rail_position)
        candidates = [
            t
            for t in found.trusses
            if not self._handled(t.position) and self.reachable(t.position, rail)
        ]
        if not candidates:
            self.bb.targets = []
            self.feedback_message = f"no reachable truss left at rail {rail:+.2f} m"
            return common.Status.FAILURE
        done = list(self.bb.outcomes.values())  # in the order they were dealt with
        origin = done[-1].position if done else (0.5, rail, 1.15)
        side = self.cutter_side() if self.side_weight else 0.0
        front = max(side * (float(t.position[1]) - rail) for t in candidates)
        scored = []
        for truss in candidates:
            ratio = 0.0
            if self.occlusion_weight:
                try:
                    ratio = float(self.ask("occlusion", obs, truss).ratio)
                except HarvestBTError:
                    ratio = 1.0
            cost = (
                self.occlusion_weight * ratio
                + self.distance_weight * math.dist(origin, truss.position)
                + self.side_weight
                * max(0.0, front - side * (float(truss.position[1]) - rail) - SIDE_BAND_M)
            )
            scored.append((cost, truss.id, truss))
        scored.sort(key=lambda item: (item[0], item[1]))
        target = scored[0][2]
        self.bb.targets = [t for _, _, t in scored]
        self.bb.target = target
        self.bb.target_started = self.service("clock").now()
        for key, value in (
            ("occlusion", None),
            ("observation", obs),  # the next look may reuse this frame (nothing moved)
            ("occlusion_first", None),
            ("occluded", False),
            ("leaf_attempts", 0),
            ("failed_attempts", 0),
            ("uncover_gave_up", None),
            ("leaf_point", None),
            ("cut_point", None),
            ("cut_point_estimated", None),
            ("failure", None),
        ):
            setattr(self.bb, key, value)
        self.feedback_message = f"target {target.id} (cost {scored[0][0]:.2f}, {len(scored)} left)"
        return common.Status.SUCCESS
