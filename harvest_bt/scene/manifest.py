"""Ground truth of a generated scene: trusses, leaves, bin (scoring and oracle data)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from primitives.exceptions import HarvestBTError

Difficulty = Literal["easy", "moderate", "hard"]
DIFFICULTIES: tuple[Difficulty, ...] = ("easy", "moderate", "hard")

Vec3 = tuple[float, float, float]


class SceneError(HarvestBTError):
    """A scene could not be generated or loaded (bad argument, unknown name or id)."""


@dataclass(frozen=True)
class LeafTruth:
    """One compound leaf.

    Attributes:
        id: ``plant{i}/leaf{k}`` (also its body name).
        hinge: Name of its petiole hinge joint (+q lifts the tip) [rad].
        base: Petiole base (hinge position) in [m], world.
        tip: Leaf tip at rest in [m], world.
        normal: Unit leaf normal at rest.
        grasp_region: Midrib segment (start, end) at rest where a pinch can hold the
            leaf (35-65 % of its length), world [m].
        grasp_point: Middle of the grasp region in [m], world.
        hinge_range: (lower, upper) in [rad].
    """

    id: str
    hinge: str
    base: Vec3
    tip: Vec3
    normal: Vec3
    grasp_region: tuple[Vec3, Vec3]
    grasp_point: Vec3
    hinge_range: tuple[float, float]


@dataclass(frozen=True)
class TrussTruth:
    """One tomato truss.

    Attributes:
        id: ``plant{i}/truss{j}`` (also its body name).
        plant: ``plant{i}``.
        ripeness: ``ripe`` (red), ``turning`` (orange) or ``unripe`` (green).
        difficulty: The class its measured occlusion falls in.
        fruit_centres: Fruit centres in [m], world.
        fruit_radii: Fruit radii in [m].
        fruit_geoms: Fruit geom names.
        cut_point: Peduncle cut point in [m], world.
        cut_axis: Unit peduncle direction at the cut point (stem to truss).
        peduncle_geom: Name of the peduncle geom.
        weld: Weld equality holding the truss to the stem; switch it off to detach.
        occluding_leaves: Leaf ids covering the cut-point region or the fruits.
        cut_occlusion: Measured occluded fraction of the cut-point region.
        fruit_occlusion: Measured occluded fraction of the fruit pixels.
        view_rail: Rail position of the base [m] for which the occlusion was measured.
    """

    id: str
    plant: str
    ripeness: str
    difficulty: Difficulty
    fruit_centres: tuple[Vec3, ...]
    fruit_radii: tuple[float, ...]
    fruit_geoms: tuple[str, ...]
    cut_point: Vec3
    cut_axis: Vec3
    peduncle_geom: str
    weld: str
    occluding_leaves: tuple[str, ...]
    cut_occlusion: float
    fruit_occlusion: float
    view_rail: float


@dataclass(frozen=True)
class Manifest:
    """Everything the generator knows about a scene.

    Attributes:
        seed: Generator seed.
        trusses: Every truss, in plant/truss order.
        leaves: Every leaf, in plant/leaf order.
        bin_centre: Drop point above the bin in [m], world.
        camera: Head camera name.
        attempts: Leaf layouts tried before every truss fell in its class.
    """

    seed: int
    trusses: tuple[TrussTruth, ...]
    leaves: tuple[LeafTruth, ...]
    bin_centre: Vec3
    camera: str
    attempts: int

    def truss(self, truss_id: str) -> TrussTruth:
        """The truss with this id; raises :class:`SceneError` naming the valid ids."""
        for t in self.trusses:
            if t.id == truss_id:
                return t
        raise SceneError(f"truss '{truss_id}' does not exist. Available: {self.truss_ids}")

    def leaf(self, leaf_id: str) -> LeafTruth:
        """The leaf with this id; raises :class:`SceneError` naming the valid ids."""
        for leaf in self.leaves:
            if leaf.id == leaf_id:
                return leaf
        ids = [leaf.id for leaf in self.leaves]
        raise SceneError(f"leaf '{leaf_id}' does not exist. Available: {ids}")

    @property
    def truss_ids(self) -> list[str]:
        """Ids of all trusses."""
        return [t.id for t in self.trusses]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        return asdict(self)
