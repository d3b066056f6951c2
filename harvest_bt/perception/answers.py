"""Answers a perceiver gives: frozen dataclasses with latency and evidence.

Every answer carries ``latency_ms`` (wall time spent answering, rendering excluded),
``evidence`` (a small JSON-able dict of what the perceiver looked at: pixel counts,
boxes, regions, thresholds) and ``images`` (named arrays such as masks or the VLM
composite, for the recorder; left out of :meth:`to_json`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

Box = tuple[int, int, int, int]
Pixel = tuple[float, float]
Vec3 = tuple[float, float, float]


def jsonable(value: Any) -> Any:
    """Turn numpy scalars/arrays, tuples and dataclasses into plain JSON values.

    Non-finite floats become None so the output is strict JSON.
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating | float):
        f = float(value)
        return f if math.isfinite(f) else None
    if hasattr(value, "to_json"):
        return value.to_json()
    return value


@dataclass(frozen=True)
class TrussRef:
    """A ripe truss as a perceiver found it.

    Attributes:
        id: Truss id; ``plant{i}/truss{j}`` where the perceiver knows it (oracle),
            else a perceiver-made id such as ``truss0``.
        box: Image box (u0, v0, u1, v1) in [px], u1/v1 exclusive.
        position: World position of the truss centre in [m].
    """

    id: str
    box: Box
    position: Vec3

    def to_json(self) -> dict[str, Any]:
        """JSON-able dict of the reference."""
        return {"id": self.id, "box": jsonable(self.box), "position": jsonable(self.position)}


@dataclass(frozen=True, kw_only=True)
class Answer:
    """Fields every answer carries.

    Attributes:
        latency_ms: Wall time spent answering in [ms], rendering excluded.
        evidence: What the perceiver looked at (small, JSON-able).
        images: Named arrays (masks, composites) for the recorder; not in to_json().
    """

    latency_ms: float
    evidence: dict[str, Any] = field(default_factory=dict)
    images: dict[str, NDArray[Any]] = field(default_factory=dict, repr=False, compare=False)

    def to_json(self) -> dict[str, Any]:
        """JSON-able dict of the answer, without the attached images."""
        return {f.name: jsonable(getattr(self, f.name)) for f in fields(self) if f.name != "images"}


@dataclass(frozen=True, kw_only=True)
class TrussesAnswer(Answer):
    """Ripe trusses in view.

    Attributes:
        trusses: The trusses found, ordered left to right in the image.
    """

    trusses: tuple[TrussRef, ...]


@dataclass(frozen=True, kw_only=True)
class OcclusionAnswer(Answer):
    """Whether the truss's cut-point region is hidden by a leaf (Q1).

    Attributes:
        occluded: True when the cut point is hidden.
        ratio: Hidden share of the expected cut-point (peduncle) region, 0..1.
    """

    occluded: bool
    ratio: float


@dataclass(frozen=True, kw_only=True)
class PointAnswer(Answer):
    """Where to grasp the occluding leaf (Q2).

    Attributes:
        pixel: (u, v) in [px] on the occluding leaf.
        point: World point in [m].
        leaf_id: Id of the leaf grasped where the perceiver knows it, else None.
    """

    pixel: Pixel
    point: Vec3
    leaf_id: str | None = None


@dataclass(frozen=True, kw_only=True)
class CutPointAnswer(Answer):
    """Where to cut the peduncle (Q3).

    Attributes:
        pixel: (u, v) in [px] of the cut point.
        point: World point in [m].
        axis: Unit direction of the peduncle at the cut point (world), None if unknown.
        source: How it was found (``peduncle_kink``, ``peduncle_near_stem``,
            ``peduncle``, ``peduncle_prior``, ``rachis_prior``, ``stem_prior``,
            ``fallback_offset``, ``ground_truth``, ``vlm``). The colour perceiver's
            evidence also says ``peduncle_seen`` (False for ``stem_prior`` and
            ``fallback_offset``: the peduncle is hidden and the point a guess from the
            stem and the seen fruit) and ``expected_error_m``, the typical 3D error
            of that kind of answer in [m].
    """

    pixel: Pixel
    point: Vec3
    axis: Vec3 | None = None
    source: str = ""
