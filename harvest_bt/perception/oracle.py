"""OraclePerceiver: the same answers from the scene's ground truth, the upper bound.

It reads the generator's manifest (and, when given the model and data, the live
simulation state and a segmentation render), so it is never a fair competitor: every
answer says ``upper_bound: true`` in its evidence and the class has
``upper_bound = True``. Use it to separate perception errors from the rest.

- trusses: the ripe trusses of the manifest whose fruit project into the image; their
  box is the projection of the fruit spheres, their position the fruit centres' mean
  (live from ``data`` when given);
- Q1: the cut-point region's occluded share, measured now by segmentation renders
  when the model and data are given (so a lifted leaf counts), else the manifest's
  measured value; occluded when it reaches :data:`OCCLUDED_RATIO`;
- Q2: the occluding leaf's grasp point (middle of its graspable midrib segment);
- Q3: the manifest's cut point and cut axis.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from harvest_bt.perception.answers import (
    CutPointAnswer,
    OcclusionAnswer,
    PointAnswer,
    TrussesAnswer,
    TrussRef,
)
from harvest_bt.perception.errors import PerceptionError
from harvest_bt.perception.observation import Observation

OCCLUDED_RATIO = 0.05
"""A cut point counts as occluded when at least this share of its region is hidden
(the scene classes: easy 0, moderate 0.1-0.7, hard > 0.9)."""

LABEL = "ground truth (upper bound, not a perceiver)"


class OraclePerceiver:
    """Answers from ground truth: the labelled upper bound.

    Args:
        manifest: The scene's ground-truth manifest (``harvest_bt.scene`` Manifest).
        model: The compiled model; with ``data``, answers follow the live state.
        data: The simulation data.
        occluded_ratio: Q1's threshold on the cut-point region's hidden share.
    """

    name = "oracle"
    upper_bound = True

    def __init__(
        self,
        manifest: Any,
        model: Any | None = None,
        data: Any | None = None,
        occluded_ratio: float = OCCLUDED_RATIO,
    ) -> None:
        if (model is None) != (data is None):
            raise ValueError("OraclePerceiver needs both model and data, or neither")
        self.manifest = manifest
        self.model = model
        self.data = data
        self.occluded_ratio = occluded_ratio
        self._renderer: Any = None

    def __repr__(self) -> str:
        live = "live" if self.model is not None else "manifest only"
        return f"OraclePerceiver(seed={self.manifest.seed}, {live}, upper bound)"

    def _evidence(self, **kw: Any) -> dict[str, Any]:
        return {"perceiver": self.name, "upper_bound": True, "label": LABEL, **kw}

    def _truth(self, truss: TrussRef, question: str) -> Any:
        for t in self.manifest.trusses:
            if t.id == truss.id:
                return t
        # A ref from another perceiver: the nearest truss by position.
        best = min(
            self.manifest.trusses,
            key=lambda t: np.linalg.norm(np.mean(t.fruit_centres, 0) - np.asarray(truss.position)),
        )
        d = float(np.linalg.norm(np.mean(best.fruit_centres, 0) - np.asarray(truss.position)))
        if d > 0.1:
            raise PerceptionError(
                self.name,
                question,
                f"truss '{truss.id}' matches no truss of the scene (nearest '{best.id}' is "
                f"{d * 1e3:.0f} mm away). Available: {self.manifest.truss_ids}",
            )
        return best

    def _fruit(self, t: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        radii = np.asarray(t.fruit_radii, float)
        if self.model is None:
            return np.asarray(t.fruit_centres, float), radii
        import mujoco

        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in t.fruit_geoms]
        return np.array([self.data.geom_xpos[i] for i in ids]), radii

    def _cut(self, t: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        cut, axis = np.asarray(t.cut_point, float), np.asarray(t.cut_axis, float)
        if self.model is None:
            return cut, axis
        import mujoco

        bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, t.id)
        # The truss body is rigid: carry the compile-time cut point with its pose.
        pos0, rot0 = self.model.body_pos[bid], np.eye(3)
        quat0 = self.model.body_quat[bid]
        mujoco.mju_quat2Mat(rot0.reshape(-1), quat0)
        rot = self.data.xmat[bid].reshape(3, 3)
        local = rot0.T @ (cut - pos0)
        return self.data.xpos[bid] + rot @ local, rot @ (rot0.T @ axis)

    @staticmethod
    def _box(obs: Observation, centres: NDArray[np.float64], radii: NDArray[np.float64]) -> Any:
        k = obs.intrinsics
        us, vs = [], []
        for c, r in zip(centres, radii, strict=True):
            u, v, z = obs.world_to_pixel(c)
            if z <= 0:
                continue
            rp = k.fx * r / z
            us += [u - rp, u + rp]
            vs += [v - rp, v + rp]
        if not us:
            return None
        box = (
            max(0, int(np.floor(min(us)))),
            max(0, int(np.floor(min(vs)))),
            min(k.width, int(np.ceil(max(us))) + 1),
            min(k.height, int(np.ceil(max(vs))) + 1),
        )
        return box if box[2] > box[0] and box[3] > box[1] else None

    def find_trusses(self, obs: Observation) -> TrussesAnswer:
        """The ripe trusses of the manifest in view, left to right."""
        t0 = time.perf_counter()
        refs = []
        for t in self.manifest.trusses:
            if t.ripeness != "ripe":
                continue
            centres, radii = self._fruit(t)
            box = self._box(obs, centres, radii)
            if box is not None:
                refs.append(TrussRef(t.id, box, tuple(float(x) for x in centres.mean(0))))
        refs.sort(key=lambda r: r.box[0])
        return TrussesAnswer(
            trusses=tuple(refs),
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=self._evidence(ids=[r.id for r in refs]),
        )

    def _measure(self, obs: Observation, t: Any) -> tuple[float, tuple[str, ...], str]:
        if self.model is None:
            return float(t.cut_occlusion), tuple(t.occluding_leaves), "manifest"
        import mujoco

        from harvest_bt.scene.occlusion import measure
        from harvest_bt.scene.render import CameraRenderer

        if self._renderer is None:
            k = obs.intrinsics
            self._renderer = CameraRenderer(self.model, self.manifest.camera, k.width, k.height)
        cut, _ = self._cut(t)
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in t.fruit_geoms]
        m = measure(self._renderer, self.data, [cut], [ids])[0]
        return m.cut_ratio, m.occluding_leaves, "segmentation render"

    def occlusion(self, obs: Observation, truss: TrussRef) -> OcclusionAnswer:
        """Q1 from the measured cut-point occlusion."""
        t0 = time.perf_counter()
        t = self._truth(truss, "occlusion")
        ratio, leaves, source = self._measure(obs, t)
        return OcclusionAnswer(
            occluded=ratio >= self.occluded_ratio,
            ratio=ratio,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=self._evidence(
                truss=t.id,
                occluding_leaves=list(leaves),
                source=source,
                threshold=self.occluded_ratio,
            ),
        )

    def leaf_grasp_point(self, obs: Observation, truss: TrussRef) -> PointAnswer:
        """Q2: the grasp point of the (first) occluding leaf."""
        t0 = time.perf_counter()
        t = self._truth(truss, "leaf_grasp_point")
        _, leaves, source = (
            self._measure(obs, t)
            if self.model is not None
            else (0.0, tuple(t.occluding_leaves), "manifest")
        )
        if not leaves:
            raise PerceptionError(
                self.name, "leaf_grasp_point", f"no leaf occludes '{t.id}' ({source})"
            )
        leaf = self.manifest.leaf(leaves[0])
        p = np.asarray(leaf.grasp_point, float)
        if self.model is not None:
            import mujoco

            bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, leaf.id)
            rot0 = np.zeros(9)
            mujoco.mju_quat2Mat(rot0, self.model.body_quat[bid])
            # Leaf bodies hang from the stem (static), so xpos/xmat are world poses.
            base = np.asarray(leaf.base, float)
            local = rot0.reshape(3, 3).T @ (p - base)
            p = self.data.xpos[bid] + self.data.xmat[bid].reshape(3, 3) @ local
        u, v, _ = obs.world_to_pixel(p)
        au, av, _ = obs.world_to_pixel(np.asarray(leaf.base, float))
        return PointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in p),
            leaf_id=leaf.id,
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=self._evidence(
                truss=t.id,
                leaf=leaf.id,
                occluding_leaves=list(leaves),
                attachment=(float(au), float(av)),
            ),
        )

    def cut_point(self, obs: Observation, truss: TrussRef) -> CutPointAnswer:
        """Q3: the manifest's cut point and axis (moved with the truss when live)."""
        t0 = time.perf_counter()
        t = self._truth(truss, "cut_point")
        cut, axis = self._cut(t)
        u, v, _ = obs.world_to_pixel(cut)
        return CutPointAnswer(
            pixel=(float(u), float(v)),
            point=tuple(float(x) for x in cut),
            axis=tuple(float(x) for x in axis),
            source="ground_truth",
            latency_ms=(time.perf_counter() - t0) * 1e3,
            evidence=self._evidence(truss=t.id),
        )
