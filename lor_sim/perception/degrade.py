"""What a worse camera sees: the degradations of ``perception-sweep`` (paper §6, partial observability).

Each degradation is a pure function of a frame (``(H, W, 3)`` uint8 RGB), returning a new
frame; noise draws from the ``numpy.random.Generator`` it is given.  A :class:`Degradation`
bundles the four kinds the sweep applies together -- a smaller image, sensor noise, blur,
an occluder -- plus keeping only every ``frame_stride``-th frame, and says how the
calibration changes with it (:meth:`Degradation.calibration`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator

import cv2
import numpy as np

from lor_sim.perception.geometry import CameraCalibration


def resize(frame: np.ndarray, width: int, height: int) -> np.ndarray:
    """The frame resampled to ``width`` x ``height`` (area averaging when shrinking)."""
    if frame.shape[1] == width and frame.shape[0] == height:
        return frame
    return cv2.resize(frame, (width, height), interpolation=cv2.INTER_AREA)


def add_noise(frame: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Gaussian sensor noise of standard deviation ``sigma`` (0..255 units), clipped."""
    if sigma <= 0:
        return frame
    noisy = frame.astype(np.float32) + rng.normal(0.0, sigma, frame.shape).astype(np.float32)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def blur(frame: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur of ``sigma`` pixels (a defocused or moving camera)."""
    if sigma <= 0:
        return frame
    return cv2.GaussianBlur(frame, (0, 0), sigma)


def occlude(frame: np.ndarray, box: tuple[float, float, float, float], grey: int = 90) -> np.ndarray:
    """A grey rectangle over ``box`` = (x0, y0, x1, y1), given as shares of the frame's size."""
    x0, y0, x1, y1 = box
    if x1 <= x0 or y1 <= y0:
        return frame
    h, w = frame.shape[:2]
    out = frame.copy()
    out[int(round(y0 * h)):int(round(y1 * h)), int(round(x0 * w)):int(round(x1 * w))] = grey
    return out


@dataclasses.dataclass(frozen=True)
class Degradation:
    """One setting of the sweep: size, noise, blur, occluder box, frame stride (identity by default)."""

    width: int | None = None
    height: int | None = None
    noise: float = 0.0
    blur: float = 0.0
    occluder: tuple[float, float, float, float] | None = None
    frame_stride: int = 1

    def __post_init__(self):
        if (self.width is None) != (self.height is None):
            raise ValueError("give both width and height, or neither")
        if self.width is not None and (self.width < 16 or self.height < 12):
            raise ValueError(f"frames of {self.width}x{self.height} are too small to watch")
        if self.noise < 0 or self.blur < 0 or self.frame_stride < 1:
            raise ValueError("noise and blur must be 0 or more and frame_stride at least 1")
        if self.occluder is not None:
            object.__setattr__(self, "occluder", tuple(float(v) for v in self.occluder))

    def calibration(self, calibration: CameraCalibration) -> CameraCalibration:
        """The calibration that fits the degraded frames."""
        if self.width is None:
            return calibration
        return calibration.scaled(self.width, self.height)

    def fps(self, fps: float) -> float:
        return fps / self.frame_stride

    def apply(self, frame: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """One degraded frame: occluder, blur, resize, then noise (as a camera adds it last)."""
        out = frame
        if self.occluder is not None:
            out = occlude(out, self.occluder)
        out = blur(out, self.blur)
        if self.width is not None:
            out = resize(out, self.width, self.height)
        return add_noise(out, self.noise, rng)

    def frames(self, frames: Iterable[np.ndarray], rng: np.random.Generator) -> Iterator[np.ndarray]:
        """Every ``frame_stride``-th frame, degraded."""
        for i, frame in enumerate(frames):
            if i % self.frame_stride == 0:
                yield self.apply(frame, rng)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


__all__ = ["Degradation", "add_noise", "blur", "occlude", "resize"]
