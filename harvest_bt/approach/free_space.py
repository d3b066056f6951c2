"""Free space as the camera saw it: a voxel set of the back-projected depth image.

The approach corridor of a tool pose is judged against this grid by ray casting,
never against the simulator's geometry: a voxel is occupied when a depth pixel landed
in it. Space behind what the camera saw is unknown and counts as free (the corridors
come from the camera's side of the plant).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from harvest_bt.approach.errors import ApproachError
from harvest_bt.perception.observation import Observation

Array = NDArray[np.float64]

#: Offset that makes voxel indices non-negative before they are packed in one int64.
_BIAS = 1 << 20


def _pack(ijk: NDArray[np.int64]) -> NDArray[np.int64]:
    ijk = ijk + _BIAS
    return (ijk[:, 0] << 42) | (ijk[:, 1] << 21) | ijk[:, 2]


@dataclass(frozen=True)
class Corridor:
    """Shape of the approach corridor checked before a tool pose is accepted.

    Attributes:
        length: How far back from the target the corridor reaches [m].
        radius: Radius of the tool's swept cylinder [m].
        skip: The corridor starts this far from the target (the part being grasped
            or cut is itself in the grid) [m].
        rays: Rays on the cylinder's rim (plus one on its axis).
    """

    length: float = 0.25
    radius: float = 0.025
    skip: float = 0.03
    rays: int = 8

    def __post_init__(self) -> None:
        if not 0 <= self.skip < self.length:
            raise ApproachError(
                f"Corridor needs 0 <= skip < length [m], got {self.skip}, {self.length}"
            )
        if self.radius < 0 or self.rays < 0:
            raise ApproachError(
                f"Corridor radius and rays must be >= 0, got {self.radius}, {self.rays}"
            )


class DepthOccupancy:
    """Occupied voxels of one depth image, world frame.

    Args:
        obs: The RGB-D frame (depth and calibration only).
        voxel: Voxel edge [m].
        max_depth: Depths beyond this are dropped [m].
        stride: Use every ``stride``-th pixel in u and v.
    """

    def __init__(
        self, obs: Observation, voxel: float = 0.01, max_depth: float = 2.0, stride: int = 2
    ) -> None:
        if not voxel > 0:
            raise ApproachError(f"voxel must be > 0 [m], got {voxel}")
        d = obs.depth[::stride, ::stride].astype(float)
        vs, us = np.mgrid[0 : obs.depth.shape[0] : stride, 0 : obs.depth.shape[1] : stride]
        ok = np.isfinite(d) & (d > 0) & (d < max_depth)
        k = obs.intrinsics
        z = d[ok]
        p_cam = np.column_stack([(us[ok] - k.cx) * z / k.fx, (vs[ok] - k.cy) * z / k.fy, z])
        self.points: Array = p_cam @ obs.cam_to_world[:3, :3].T + obs.cam_to_world[:3, 3]
        self.voxel = float(voxel)
        self._keys = np.unique(_pack(np.floor(self.points / self.voxel).astype(np.int64)))

    def __len__(self) -> int:
        return len(self._keys)

    def occupied(self, points: Array) -> NDArray[np.bool_]:
        """Whether each world point falls in an occupied voxel."""
        keys = _pack(np.floor(np.asarray(points, dtype=float) / self.voxel).astype(np.int64))
        idx = np.clip(np.searchsorted(self._keys, keys), 0, len(self._keys) - 1)
        return self._keys[idx] == keys if len(self._keys) else np.zeros(len(keys), dtype=bool)

    def corridor_hits(self, target: Array, direction: Array, corridor: Corridor) -> int:
        """Occupied samples along the rays of the tool's approach corridor.

        The tool arrives at ``target`` moving along ``direction`` (tool +z), so the
        corridor runs from ``target - direction * corridor.length`` to
        ``target - direction * corridor.skip``.

        Args:
            target: Tool target [m], world.
            direction: Unit approach direction, world.
            corridor: The corridor's shape.
        """
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        helper = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        e1 = np.cross(d, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(d, e1)
        angles = 2 * np.pi * np.arange(corridor.rays) / max(1, corridor.rays)
        offsets = [np.zeros(3)] + [
            corridor.radius * (np.cos(a) * e1 + np.sin(a) * e2) for a in angles
        ]
        s = np.arange(corridor.skip, corridor.length, 0.5 * self.voxel)
        samples = np.concatenate(
            [np.asarray(target) - np.outer(s, d) + off for off in offsets], axis=0
        )
        return int(self.occupied(samples).sum())
