"""Seeded noise model of the head RGB-D camera.

- Depth: Gaussian noise growing with the square of the distance, as an active-stereo
  camera's (sigma = ``depth_k * z**2``; 1.5 mm at 0.5 m with the default), plus
  dropouts (depth 0) beyond ``max_range`` or below ``min_range`` and on a small random
  fraction of pixels.
- Colour: per-frame lighting jitter (a global gain and per-channel white-balance gain)
  and per-pixel Gaussian noise, clipped to uint8.
- Calibration: a fixed extrinsic error, drawn once per noise model, applied to the
  reported camera pose (at most ``max_translation`` and ``max_rotation_deg``).

``NoiseModel.off()`` gives a model that changes nothing (for tests).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from primitives.exceptions import HarvestBTError


class NoiseError(HarvestBTError):
    """A noise parameter is out of its valid range."""


_BANK: dict[str, NDArray[np.float32]] = {}


def _gaussian_window(
    rng: np.random.Generator, shape: tuple[int, ...], sigma: float
) -> NDArray[np.int16]:
    """Per-pixel N(0, sigma^2) noise rounded to levels: a random window of a fixed bank.

    Drawing ~1 M fresh normals per frame costs ~15 ms; a random offset into a bank
    (drawn once, seed 0) twice the image size costs nothing and stays seeded by ``rng``.
    """
    n = int(np.prod(shape))
    key = f"normal/{sigma}"
    bank = _BANK.get(key)
    if bank is None or bank.size < 2 * n:
        normal = np.random.default_rng(0).standard_normal(2 * n, dtype=np.float32)
        bank = np.round(normal * np.float32(sigma)).astype(np.int16)
        _BANK[key] = bank
    start = int(rng.integers(0, bank.size - n))
    return bank[start : start + n].reshape(shape)


@dataclass(frozen=True)
class NoiseModel:
    """Parameters of the camera noise.

    Attributes:
        enabled: False turns every effect off.
        depth_k: Depth noise coefficient in [1/m]: sigma = depth_k * z^2.
        dropout: Fraction of depth pixels randomly returned as 0.
        min_range: Nearest valid depth in [m].
        max_range: Farthest valid depth in [m].
        color_sigma: Per-pixel colour noise in [uint8 levels].
        gain_sigma: Standard deviation of the per-frame brightness gain.
        white_balance_sigma: Standard deviation of the per-channel gain.
        max_translation: Bound of the extrinsic translation error in [m].
        max_rotation_deg: Bound of the extrinsic rotation error in [deg].
    """

    enabled: bool = True
    depth_k: float = 0.006
    dropout: float = 0.002
    min_range: float = 0.1
    max_range: float = 3.0
    color_sigma: float = 2.5
    gain_sigma: float = 0.04
    white_balance_sigma: float = 0.015
    max_translation: float = 0.002
    max_rotation_deg: float = 0.1
    _checked: bool = field(default=True, repr=False)

    def __post_init__(self) -> None:
        for name in ("depth_k", "dropout", "color_sigma", "gain_sigma", "white_balance_sigma"):
            if getattr(self, name) < 0:
                raise NoiseError(f"NoiseModel.{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.dropout < 1.0:
            raise NoiseError(f"NoiseModel.dropout must be in [0, 1), got {self.dropout}")
        if not 0.0 < self.min_range < self.max_range:
            raise NoiseError(
                f"NoiseModel needs 0 < min_range < max_range, got {self.min_range}, "
                f"{self.max_range}"
            )
        if self.max_translation < 0 or self.max_rotation_deg < 0:
            raise NoiseError("NoiseModel calibration error bounds must be >= 0")

    @classmethod
    def off(cls) -> NoiseModel:
        """A noise model that leaves images and pose untouched."""
        return cls(enabled=False)

    def depth_sigma(self, z: NDArray[np.float32] | float) -> NDArray[np.float32] | float:
        """Depth noise standard deviation in [m] at depth ``z`` [m]."""
        return self.depth_k * np.square(z)

    def apply_depth(
        self, depth: NDArray[np.float32], rng: np.random.Generator
    ) -> NDArray[np.float32]:
        """A noisy copy of a depth image in [m] (0 = no return)."""
        if not self.enabled:
            return depth.copy()
        noisy = depth + rng.standard_normal(depth.shape, dtype=np.float32) * self.depth_sigma(
            depth
        ).astype(np.float32)
        invalid = (depth < self.min_range) | (depth > self.max_range)
        invalid |= rng.random(depth.shape, dtype=np.float32) < self.dropout
        noisy[invalid] = 0.0
        return noisy.astype(np.float32)

    def apply_color(self, rgb: NDArray[np.uint8], rng: np.random.Generator) -> NDArray[np.uint8]:
        """A noisy copy of a colour image with lighting jitter."""
        if not self.enabled:
            return rgb.copy()
        gain = 1.0 + self.gain_sigma * rng.standard_normal()
        wb = 1.0 + self.white_balance_sigma * rng.standard_normal(3)
        levels = np.arange(256, dtype=np.float32)[:, None] * np.float32(gain) * wb[None, :]
        lut = np.clip(levels + 0.5, 0, 255).astype(np.int16)  # (256, 3)
        out = np.empty(rgb.shape, dtype=np.int16)
        for c in range(3):
            out[..., c] = lut[rgb[..., c], c]
        out += _gaussian_window(rng, rgb.shape, float(self.color_sigma))
        np.clip(out, 0, 255, out=out)
        return out.astype(np.uint8)

    def calibration_error(self, rng: np.random.Generator) -> NDArray[np.float64]:
        """A 4x4 rigid error to right-multiply onto the true cam_to_world pose."""
        err = np.eye(4)
        if not self.enabled:
            return err
        t = rng.standard_normal(3)
        t *= self.max_translation * rng.uniform(0.3, 1.0) / np.linalg.norm(t)
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        angle = np.deg2rad(self.max_rotation_deg) * rng.uniform(0.3, 1.0)
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        err[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
        err[:3, 3] = t
        return err
