"""What a perceiver is given: one RGB-D frame with the camera's calibration."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a camera.

    Attributes:
        fx: Focal length along u in [px].
        fy: Focal length along v in [px].
        cx: Principal point u in [px].
        cy: Principal point v in [px].
        width: Image width in [px].
        height: Image height in [px].
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def matrix(self) -> NDArray[np.float64]:
        """The 3x3 camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Observation:
    """One head-camera frame as a perceiver sees it.

    The camera frame follows the computer-vision convention: +z forward along the
    optical axis, +x right, +y down in the image.

    Attributes:
        rgb: Colour image, uint8, shape (height, width, 3).
        depth: Depth along the optical axis in [m], float32, shape (height, width);
            0 where the sensor returned nothing.
        intrinsics: Pinhole intrinsics of the colour/depth camera (aligned).
        cam_to_world: 4x4 pose of the camera (CV convention) in the world frame, as
            calibrated (it may carry a small calibration error).
        sim_time: Simulated time of the frame in [s].
    """

    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]
    intrinsics: Intrinsics
    cam_to_world: NDArray[np.float64]
    sim_time: float = 0.0

    def pixel_to_world(self, u: float, v: float, depth: float | None = None) -> NDArray[np.float64]:
        """Back-project a pixel to a world point by the pinhole model.

        Args:
            u: Column in [px].
            v: Row in [px].
            depth: Depth in [m]; read from the depth image at (u, v) when None.

        Returns:
            The world point (3,) in [m].
        """
        if depth is None:
            depth = float(self.depth[int(round(v)), int(round(u))])
        k = self.intrinsics
        p_cam = np.array([(u - k.cx) * depth / k.fx, (v - k.cy) * depth / k.fy, depth, 1.0])
        return (self.cam_to_world @ p_cam)[:3]

    @cached_property
    def world_to_cam(self) -> NDArray[np.float64]:
        """The 4x4 inverse of ``cam_to_world`` (computed once per frame)."""
        return np.linalg.inv(self.cam_to_world)

    def world_to_pixel(self, point: NDArray[np.float64]) -> tuple[float, float, float]:
        """Project a world point to (u, v, depth) in [px, px, m]."""
        x, y, z = (float(c) for c in np.asarray(point, dtype=float).reshape(3))
        p = self.world_to_cam @ np.array([x, y, z, 1.0])
        k = self.intrinsics
        return (k.fx * p[0] / p[2] + k.cx, k.fy * p[1] / p[2] + k.cy, float(p[2]))
