"""Seeded noise model of the head RGB-D camera.

- Depth: Gaussian noise growing with the square of the distance, as an active-stereo
  camera's (sigma = ``depth_k * z**2``; 1.5 mm at 0.5 m with the default), plus
  dropouts (depth 0) beyond ``max_range`` or below ``min_range`` and on a small random
  fraction of pixels.
- Colour: per-frame lighting jitter (a global gain and per-channel white-balance gain)
  and per-pixel Gaussian noise, clipped to uint8.
- Calibration: a fixed extrinsic error, drawn once per noise model, applied to the
  reported camera pose (at most ``max_translation`` and ``max_rotation_deg``).

Per-pixel noise is a seeded random window of a bank of normal samples drawn once per
process and image size (fresh draws cost ~3 ms a frame; the banks of 640x480 hold
~6 MB): within a frame the samples are independent N(0, 1), and frames differ by
their window. Both images take ~0.5 ms at 640x480 (float32 / uint8 with OpenCV, no
float64 or int16 image temporaries).

``NoiseModel.off()`` gives a model that changes nothing (for tests).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from primitives.exceptions import HarvestBTError


class NoiseError(HarvestBTError):
    """A noise parameter is out of its valid range."""


#: Noise banks drawn once per process (fixed seeds), keyed by what they hold and the
#: image size: an image's noise is a window of its bank at a seeded random offset.
_BANKS: dict[tuple[str, int, float], tuple[NDArray, ...]] = {}


def _bank(kind: str, n: int, sigma: float = 1.0) -> tuple[NDArray, ...]:
    """Arrays of ``2 n`` noise samples for images of ``n`` values (cached).

    Drawing ~1 M fresh normals per frame costs ~3 ms per channel set; a window of a bank
    drawn once costs nothing and stays seeded by the frame's generator. The bank has a
    fixed size per image size, so a frame's noise does not depend on which images the
    process rendered before.

    Kinds: ``"normal"``: one float32 N(0, 1) array; ``"levels"``: N(0, sigma^2) rounded
    to integer levels, as two uint8 arrays (the positive part, the negative part's
    magnitude), so that saturating uint8 add-then-subtract gives ``clip(x + noise)``.
    """
    key = (kind, n, sigma)
    bank = _BANKS.get(key)
    if bank is None:
        # Seeds of their own per kind: depth and colour noise are not the same samples.
        bank_seed = 0 if kind == "normal" else 1
        normal = np.random.default_rng(bank_seed).standard_normal(2 * n, dtype=np.float32)
        if kind == "normal":
            bank = (normal,)
        else:
            # In place, float32 throughout (the same levels as rounding, clipping to
            # +-255 and splitting an int16 array, in a third of the time).
            levels = normal * np.float32(sigma)
            np.rint(levels, out=levels)
            np.clip(levels, -255, 255, out=levels)
            plus = np.maximum(levels, 0).astype(np.uint8)
            np.negative(levels, out=levels)
            np.maximum(levels, 0, out=levels)
            bank = (plus, levels.astype(np.uint8))
        _BANKS[key] = bank
    return bank


def _window(
    rng: np.random.Generator, bank: tuple[NDArray, ...], shape: tuple[int, ...]
) -> tuple[NDArray, ...]:
    """The same seeded random window of every array of a bank, reshaped to ``shape``."""
    n = int(np.prod(shape))
    start = int(rng.integers(0, bank[0].size - n))
    return tuple(b[start : start + n].reshape(shape) for b in bank)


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
        """A noisy copy of a depth image in [m] (0 = no return).

        Per pixel ``z + depth_k z^2 e`` with ``e`` ~ N(0, 1) (a seeded window of the
        normal bank); pixels outside [min_range, max_range] and a Binomial(n, dropout)
        number of random pixels read 0. About 0.5 ms at 640x480, float32 throughout.
        """
        if not self.enabled:
            return depth.copy()
        depth = np.ascontiguousarray(depth, dtype=np.float32)
        (normal,) = _window(rng, _bank("normal", depth.size), depth.shape)
        noisy = np.multiply(depth, depth)
        noisy *= np.float32(self.depth_k)
        noisy *= normal
        noisy += depth
        valid = cv2.inRange(depth, self.min_range, self.max_range)
        noisy = cv2.bitwise_and(noisy, noisy, mask=valid)
        drops = int(rng.binomial(depth.size, self.dropout))
        if drops:
            noisy.reshape(-1)[rng.integers(0, depth.size, drops)] = 0.0
        return noisy

    def apply_color(self, rgb: NDArray[np.uint8], rng: np.random.Generator) -> NDArray[np.uint8]:
        """A noisy copy of a colour image with lighting jitter.

        The frame's brightness gain and white balance scale each channel in one pass
        (``cv2.transform`` with a diagonal matrix, rounded and saturated); per-pixel
        N(0, color_sigma^2) noise in integer levels (a seeded window of the level bank)
        is added with uint8 saturation. About 0.3 ms at 640x480.
        """
        if not self.enabled:
            return rgb.copy()
        gain = 1.0 + self.gain_sigma * rng.standard_normal()
        wb = 1.0 + self.white_balance_sigma * rng.standard_normal(3)
        scale = np.diag(gain * wb).astype(np.float32)
        out = cv2.transform(np.ascontiguousarray(rgb), scale)
        plus, minus = _window(rng, _bank("levels", rgb.size, float(self.color_sigma)), rgb.shape)
        cv2.add(out, plus, dst=out)
        cv2.subtract(out, minus, dst=out)
        return out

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
