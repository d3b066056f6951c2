"""Procedural greenhouse scenes with measured difficulty.

:func:`generate` lays out a row of plants in front of the robot, samples their trusses
and leaves, compiles the scene and measures, from segmentation renders of the head
camera, how much of each truss's cut-point region and fruit the leaves hide. Leaves
are resampled (seeded) until every truss falls in its requested class (a truss hidden
by something rigid is regrown; where that fails in the attempts given, a fallback
regrows whole plants):

- ``easy``: cut-point region occluded <= 2 %;
- ``moderate``: 10 % .. 70 %;
- ``hard``: > 90 % and 10 % .. 85 % of the fruit pixels too (one or two leaves).

The same seed and arguments give the same scene, byte for byte (MJCF text).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np
from numpy.typing import NDArray

from harvest_bt.scene import plant
from harvest_bt.scene.manifest import (
    DIFFICULTIES,
    Difficulty,
    LeafTruth,
    Manifest,
    SceneError,
    TrussTruth,
)
from harvest_bt.scene.occlusion import OcclusionMeasure, measure
from harvest_bt.scene.render import CameraRenderer
from harvest_bt.scene.robot import home_ctrl, home_qpos
from primitives.executor.holds import add_hold_welds
from primitives.resources import scenes_dir

CAMERA = "head/rgbd"
#: Class bounds on (cut-point occlusion, fruit occlusion), inclusive.
CLASS_BOUNDS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "easy": ((0.0, 0.02), (0.0, 1.0)),
    "moderate": ((0.10, 0.70), (0.0, 1.0)),
    "hard": ((0.90, 1.0), (0.10, 0.85)),
}
PLANT_X = 0.55
#: Head camera position in the base frame at home [m] (base at rail 0 = world).
CAMERA_POS = np.array([0.06, 0.0, 1.62])
#: Plants farther than this from the rail position 0 are measured with the base moved
#: to the plant [m] (outside the view at rail 0).
VIEW_HALF_WIDTH = 0.35
#: Largest fraction of a cut-point region that may be hidden by anything but leaves
#: (another truss, a stem); beyond it the truss is regrown.
MAX_BLOCKED = 0.05


def in_class(difficulty: str, cut_ratio: float, fruit_ratio: float) -> bool:
    """Whether measured ratios fall in a difficulty class (see :data:`CLASS_BOUNDS`)."""
    (c0, c1), (f0, f1) = CLASS_BOUNDS[difficulty]
    return c0 <= cut_ratio <= c1 and f0 <= fruit_ratio <= f1


@dataclass(frozen=True)
class Scene:
    """A compiled scene with its ground truth.

    Attributes:
        model: The compiled model (keyframe ``home``).
        xml: Its MJCF text, self-contained (robot and greenhouse inlined).
        manifest: Ground truth (trusses, leaves, measured occlusion); None for a scene
            file loaded without one.
    """

    model: mujoco.MjModel
    xml: str
    manifest: Manifest | None

    def make_data(self) -> mujoco.MjData:
        """A fresh :class:`mujoco.MjData` reset to the ``home`` keyframe (forwarded)."""
        data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, data, self.model.key("home").id)
        mujoco.mj_forward(self.model, data)
        return data


@dataclass(frozen=True)
class _TrussPlan:
    plant: int
    index: int
    difficulty: Difficulty
    geometry: plant.TrussGeometry
    view_rail: float


def _root_xml() -> str:
    folder = scenes_dir()
    return (
        '<mujoco model="harvest_scene">\n'
        f'  <include file="{folder / "greenhouse" / "greenhouse.xml"}"/>\n'
        f'  <include file="{folder / "robot" / "robot.xml"}"/>\n'
        "</mujoco>\n"
    )


def _base_spec() -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_string(_root_xml())
    spec.delete(spec.key("home"))
    spec.nkey = 0  # robot.xml declares <size nkey="1"/>, which would add a blank key
    spec.modelname = "harvest_scene"
    return spec


def _classes(
    rng: np.random.Generator, difficulty: Difficulty | Sequence[Difficulty] | None, n: int
) -> list[Difficulty]:
    if difficulty is None:
        base = [DIFFICULTIES[k % 3] for k in range(n)]
        return [base[int(i)] for i in rng.permutation(n)]
    if isinstance(difficulty, str):
        if difficulty not in DIFFICULTIES:
            raise SceneError(
                f"difficulty '{difficulty}' is not a class. Valid: {list(DIFFICULTIES)} or None"
            )
        return [difficulty] * n
    classes = list(difficulty)
    if len(classes) != n or any(c not in DIFFICULTIES for c in classes):
        raise SceneError(
            f"difficulty list {classes} must hold {n} entries from {list(DIFFICULTIES)}"
        )
    return classes


def _truss_height(rng: np.random.Generator, index: int, trusses_per_plant: int) -> float:
    """Peduncle height [m] of truss ``index``: a random height within its slot."""
    if trusses_per_plant == 1:
        return float(rng.uniform(1.18, 1.38))
    slot = 0.3 / trusses_per_plant
    return 1.40 - slot * (index + float(rng.uniform(0.1, 0.9)))


def _side(trusses_per_plant: int, plant_index: int, index: int) -> int:
    """Side a truss hangs to (see :func:`plant.sample_truss`): alternating per plant."""
    if trusses_per_plant == 1:
        return 0
    return 1 if (plant_index + index) % 2 == 0 else -1


class _Fallback:
    """Resampling where the primary procedure found no layout in its attempts.

    The primary procedure regrows a truss hidden by something rigid on its own and
    resamples only leaves otherwise; with two trusses per plant that can loop forever
    (the upper truss's fruit hang in front of the lower one's cut point whatever height
    the lower one takes; a hard truss's leaf covers the easy one below it). Here the
    whole plant is regrown instead (new heights in the slots and, with a coin flip, the
    two sides swapped) where a truss is hidden by something rigid, together with the
    plants of the trusses that hide it, or where a truss failed its class
    :data:`FOREIGN_PATIENCE` times under another truss's leaf. Its random streams are
    its own (tags 2 and 3), so it is as seeded as the rest.
    """

    FOREIGN_PATIENCE = 3

    def __init__(self, seed: int, stems: list[tuple[float, float]], trusses_per_plant: int) -> None:
        self.seed = seed
        self.stems = stems
        self.per_plant = trusses_per_plant
        self.plant_regrows = [0] * len(stems)
        self.foreign: dict[int, int] = {}

    def _plant_of(self, body: str) -> int | None:
        head = body.split("/", 1)[0]
        if head.startswith("plant") and head[5:].isdigit():
            i = int(head[5:])
            return i if i < len(self.stems) else None
        return None

    def resample(
        self,
        plans: list[_TrussPlan],
        leaves: list[list[plant.LeafGeometry]],
        tries: list[int],
        measures: list[OcclusionMeasure],
        owner: dict[str, int],
        redo: set[int],
        regrow: set[int],
    ) -> None:
        """Regrow plants and resample leaves in place (``plans``, ``leaves``, ``tries``)."""
        plants: set[int] = set()
        for k in regrow:
            plants.add(plans[k].plant)
            plants.update(
                i for b in measures[k].blocking_bodies if (i := self._plant_of(b)) is not None
            )
        for k, (t, m) in enumerate(zip(plans, measures, strict=True)):
            if k in regrow or in_class(t.difficulty, m.cut_ratio, m.fruit_ratio):
                self.foreign.pop(k, None)
                continue
            if any(owner[name] != k for name in m.occluding_leaves):
                self.foreign[k] = self.foreign.get(k, 0) + 1
                if self.foreign[k] >= self.FOREIGN_PATIENCE:
                    plants.add(t.plant)
                    self.foreign[k] = 0
        for i in sorted(plants):
            self.plant_regrows[i] += 1
            sub = np.random.default_rng([self.seed, i, self.plant_regrows[i], 2])
            flip = -1 if sub.uniform() < 0.5 else 1
            for k, t in enumerate(plans):
                if t.plant != i:
                    continue
                z = _truss_height(sub, t.index, self.per_plant)
                side = flip * _side(self.per_plant, t.plant, t.index)
                g = plant.sample_truss(sub, self.stems[i], z, t.geometry.ripeness, side=side)
                plans[k] = _TrussPlan(t.plant, t.index, t.difficulty, g, t.view_rail)
                redo.add(k)
        for k in sorted(redo):
            tries[k] += 1
            rng = np.random.default_rng([self.seed, k, tries[k], 3])
            leaves[k] = _sample_leaves(rng, plans[k])


def _stem_point(g: plant.TrussGeometry, z: float) -> NDArray[np.float64]:
    horiz = np.array([g.direction[0], g.direction[1], 0.0])
    horiz /= np.linalg.norm(horiz)
    stem = g.attach - horiz * plant.STEM_RADIUS
    return np.array([stem[0], stem[1], z])


def _sample_leaves(rng: np.random.Generator, t: _TrussPlan) -> list[plant.LeafGeometry]:
    """Leaves for one truss, placed to make its requested class likely."""
    g = t.geometry
    cam = CAMERA_POS + np.array([0.0, t.view_rail, 0.0])
    cut = g.cut_point
    view = (cut - cam) / np.linalg.norm(cut - cam)
    lateral = np.cross(view, np.array([0.0, 0.0, 1.0]))
    lateral /= np.linalg.norm(lateral)
    up = np.cross(lateral, view)
    leaves = []
    if t.difficulty == "easy":
        # A leaf off the view line: along the row, above or level with the truss.
        side = rng.choice([-1.0, 1.0])
        base = _stem_point(g, cut[2] + rng.uniform(0.06, 0.16))
        target = base + np.array([rng.uniform(-0.02, 0.10), side * 0.16, -rng.uniform(0.0, 0.06)])
        leaves.append(plant.leaf_through(rng, base, target, rng.uniform(0.5, 0.7)))
    elif t.difficulty == "moderate":
        side = rng.choice([-1.0, 1.0])
        delta = rng.uniform(0.05, 0.09)
        offset = side * rng.uniform(0.045, 0.075)
        lift = rng.uniform(-0.01, 0.01)
        target = cut - view * delta + lateral * offset + up * lift
        base = _stem_point(g, cut[2] + rng.uniform(0.07, 0.13))
        leaves.append(plant.leaf_through(rng, base, target, rng.uniform(0.45, 0.6)))
    else:
        delta = rng.uniform(0.05, 0.09)
        target = cut - view * delta + lateral * rng.uniform(-0.008, 0.008)
        base = _stem_point(g, cut[2] + rng.uniform(0.07, 0.13))
        leaves.append(plant.leaf_through(rng, base, target, rng.uniform(0.4, 0.55)))
        if rng.uniform() < 0.35:
            fruit = g.fruit_centres.mean(axis=0)
            fview = (fruit - cam) / np.linalg.norm(fruit - cam)
            side = rng.choice([-1.0, 1.0])
            target2 = fruit - fview * rng.uniform(0.06, 0.09) + lateral * side * 0.05
            base2 = _stem_point(g, cut[2] + rng.uniform(0.0, 0.05))
            leaves.append(plant.leaf_through(rng, base2, target2, rng.uniform(0.5, 0.65)))
    return leaves


def _leaf_truth(name: str, g: plant.LeafGeometry) -> LeafTruth:
    def v(p: NDArray[np.float64]) -> tuple[float, float, float]:
        return (float(p[0]), float(p[1]), float(p[2]))

    a, b = g.point(0.35 * g.length), g.point(0.65 * g.length)
    return LeafTruth(
        id=name,
        hinge=f"{name}/hinge",
        base=v(g.base),
        tip=v(g.point(g.length)),
        normal=v(g.normal),
        grasp_region=(v(a), v(b)),
        grasp_point=v(0.5 * (a + b)),
        hinge_range=plant.LEAF_RANGE,
    )


def _build(
    plans: list[_TrussPlan],
    leaves: list[list[plant.LeafGeometry]],
    stems: list[tuple[float, float]],
) -> tuple[mujoco.MjSpec, mujoco.MjModel, list[str]]:
    spec = _base_spec()
    stem_bodies = [plant.add_stem(spec, i, xy) for i, xy in enumerate(stems)]
    leaf_names: list[str] = []
    count = [0] * len(stems)
    for t, t_leaves in zip(plans, leaves, strict=True):
        plant.add_truss(spec, t.plant, t.index, stem_bodies[t.plant], t.geometry)
        for lg in t_leaves:
            k = count[t.plant]
            count[t.plant] += 1
            plant.add_leaf(spec, stem_bodies[t.plant], t.plant, k, lg)
            leaf_names.append(f"plant{t.plant}/leaf{k}")
    add_hold_welds(spec)
    model = spec.compile()
    spec.add_key(name="home", qpos=home_qpos(model).tolist(), ctrl=home_ctrl(model).tolist())
    model = spec.compile()
    return spec, model, leaf_names


@lru_cache(maxsize=4)
def _renderer_size() -> tuple[int, int]:
    return (640, 480)


def _measure_all(model: mujoco.MjModel, plans: list[_TrussPlan]) -> list[OcclusionMeasure]:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    renderer = CameraRenderer(model, CAMERA, *_renderer_size())
    rail = model.joint("base/rail").qposadr[0]
    results: list[OcclusionMeasure | None] = [None] * len(plans)
    for view_rail in sorted({t.view_rail for t in plans}):
        data.qpos[rail] = view_rail
        mujoco.mj_forward(model, data)
        idx = [k for k, t in enumerate(plans) if t.view_rail == view_rail]
        cuts = [plans[k].geometry.cut_point for k in idx]
        fruits = [
            [
                model.geom(f"plant{plans[k].plant}/truss{plans[k].index}/fruit{m}").id
                for m in range(len(plans[k].geometry.fruit_radii))
            ]
            for k in idx
        ]
        own = [model.body(f"plant{plans[k].plant}/truss{plans[k].index}").id for k in idx]
        for k, res in zip(idx, measure(renderer, data, cuts, fruits, own), strict=True):
            results[k] = res
    return [r for r in results if r is not None]


def generate(
    seed: int,
    difficulty: Difficulty | Sequence[Difficulty] | None = None,
    n_plants: int = 1,
    trusses_per_plant: int = 1,
    *,
    plant_spacing: float = 0.3,
    ripe_fraction: float = 1.0,
    max_attempts: int = 60,
) -> Scene:
    """Generate a row of plants with trusses of measured difficulty.

    Args:
        seed: Seed of every random choice.
        difficulty: One class for every truss, a list with one class per truss (plant
            by plant), or None for a seeded mix of all three.
        n_plants: Plants in the row, centred on the rail position 0 (1 .. 9).
        trusses_per_plant: Trusses per plant (1 .. 3), at different heights.
        plant_spacing: Distance between plants along the row in [m] (0.2 .. 0.6).
        ripe_fraction: Probability that a truss is ripe (red), else turning/unripe.
        max_attempts: Leaf layouts tried by the primary procedure; where none met the
            classes, as many again by the fallback, which regrows whole plants (see
            :class:`_Fallback`), before giving up.

    Returns:
        The compiled :class:`Scene`.

    Raises:
        SceneError: bad arguments, or no layout met the classes in ``max_attempts``.
    """
    if not 1 <= n_plants <= 9:
        raise SceneError(f"n_plants must be in 1 .. 9, got {n_plants}")
    if not 1 <= trusses_per_plant <= 3:
        raise SceneError(f"trusses_per_plant must be in 1 .. 3, got {trusses_per_plant}")
    if not 0.2 <= plant_spacing <= 0.6:
        raise SceneError(f"plant_spacing must be in 0.2 .. 0.6 m, got {plant_spacing}")
    if not 0.0 <= ripe_fraction <= 1.0:
        raise SceneError(f"ripe_fraction must be in 0 .. 1, got {ripe_fraction}")
    rng = np.random.default_rng(seed)
    n_trusses = n_plants * trusses_per_plant
    classes = _classes(rng, difficulty, n_trusses)
    stems = [
        (PLANT_X + float(rng.uniform(-0.02, 0.02)), (i - (n_plants - 1) / 2) * plant_spacing)
        for i in range(n_plants)
    ]
    plans: list[_TrussPlan] = []
    for i, (sx, sy) in enumerate(stems):
        view_rail = 0.0 if abs(sy) <= VIEW_HALF_WIDTH else float(sy)
        for j in range(trusses_per_plant):
            z = _truss_height(rng, j, trusses_per_plant)
            ripeness: plant.Ripeness = "ripe"
            if rng.uniform() >= ripe_fraction:
                ripeness = "turning" if rng.uniform() < 0.5 else "unripe"
            g = plant.sample_truss(rng, (sx, sy), z, ripeness, side=_side(trusses_per_plant, i, j))
            plans.append(_TrussPlan(i, j, classes[len(plans)], g, view_rail))
    tries = [0] * len(plans)
    leaves = [_sample_leaves(np.random.default_rng([seed, k, 0]), t) for k, t in enumerate(plans)]
    fallback = _Fallback(seed, stems, trusses_per_plant)
    attempts = 0
    # Phase 0 is the primary procedure; phase 1, the fallback, runs only where it found
    # no layout in max_attempts (so every scene the primary procedure makes stays the
    # same, byte for byte).
    for phase in (0, 1):
        for _ in range(max_attempts):
            attempts += 1
            spec, model, leaf_names = _build(plans, leaves, stems)
            owner = {}
            n = 0
            for k, t_leaves in enumerate(leaves):
                for _ in t_leaves:
                    owner[leaf_names[n]] = k
                    n += 1
            measures = _measure_all(model, plans)
            redo: set[int] = set()
            regrow: set[int] = set()
            for k, (t, m) in enumerate(zip(plans, measures, strict=True)):
                if m.blocked_ratio > MAX_BLOCKED:
                    regrow.add(k)
                elif not in_class(t.difficulty, m.cut_ratio, m.fruit_ratio):
                    redo.add(k)
                    redo.update(owner[name] for name in m.occluding_leaves if owner[name] != k)
            if not redo and not regrow:
                break
            if phase == 1:
                fallback.resample(plans, leaves, tries, measures, owner, redo, regrow)
                continue
            for k in sorted(regrow):
                tries[k] += 1
                t = plans[k]
                g = t.geometry
                sub = np.random.default_rng([seed, k, tries[k], 1])
                side = _side(trusses_per_plant, t.plant, t.index)
                # Something rigid (another truss, a stem) hides this one where it hangs:
                # regrow it at a new height within its slot on the stem, not the same one.
                z = _truss_height(sub, t.index, trusses_per_plant)
                new_g = plant.sample_truss(sub, stems[t.plant], z, g.ripeness, side=side)
                plans[k] = _TrussPlan(t.plant, t.index, t.difficulty, new_g, t.view_rail)
                redo.add(k)
            for k in sorted(redo):
                tries[k] += 1
                leaves[k] = _sample_leaves(np.random.default_rng([seed, k, tries[k]]), plans[k])
        else:
            continue
        break
    else:
        raise SceneError(
            f"seed {seed}: no leaf layout met the classes {classes} in {max_attempts} "
            f"attempts, nor in {max_attempts} more with whole plants regrown"
        )
    leaf_truths = []
    flat = [lg for t_leaves in leaves for lg in t_leaves]
    for name, lg in zip(leaf_names, flat, strict=True):
        leaf_truths.append(_leaf_truth(name, lg))
    order = sorted(range(len(leaf_truths)), key=lambda k: leaf_truths[k].id)
    trusses = []
    for t, m in zip(plans, measures, strict=True):
        g = t.geometry
        name = f"plant{t.plant}/truss{t.index}"
        trusses.append(
            TrussTruth(
                id=name,
                plant=f"plant{t.plant}",
                ripeness=g.ripeness,
                difficulty=t.difficulty,
                fruit_centres=tuple(tuple(float(x) for x in c) for c in g.fruit_centres),
                fruit_radii=tuple(float(r) for r in g.fruit_radii),
                fruit_geoms=tuple(f"{name}/fruit{k}" for k in range(len(g.fruit_radii))),
                cut_point=tuple(float(x) for x in g.cut_point),
                cut_axis=tuple(float(x) for x in g.direction),
                peduncle_geom=f"{name}/peduncle",
                weld=f"{name}/peduncle_weld",
                occluding_leaves=m.occluding_leaves,
                cut_occlusion=round(m.cut_ratio, 4),
                fruit_occlusion=round(m.fruit_ratio, 4),
                view_rail=t.view_rail,
            )
        )
    bin_drop = model.site("bin/drop")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    manifest = Manifest(
        seed=seed,
        trusses=tuple(trusses),
        leaves=tuple(leaf_truths[k] for k in order),
        bin_centre=tuple(float(x) for x in data.site_xpos[bin_drop.id]),
        camera=CAMERA,
        attempts=attempts,
    )
    return Scene(model=model, xml=spec.to_xml(), manifest=manifest)
