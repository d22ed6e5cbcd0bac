"""Colour: white balance against the known table colour, and pixels named by nearest colour.

Frames are ``(H, W, 3)`` uint8 RGB.  OpenCV's HSV (hue 0..179, saturation and value
0..255) is computed straight from RGB (``cv2.COLOR_RGB2HSV``), so no BGR copy is made.

*Chroma*: a pixel's hue and saturation as a point ``S * (cos 2H, sin 2H)`` in the unit
disc; brightness drops out, so a shadowed and a lit part of the same material lie close
together, and the distance between two chroma points says how different two colours are
whatever the light level.  Neutral colours (white, grey, black) all lie near the centre.

*White balance*: the playing surface's colour is known (the table description), so the
frame's per-channel gains are those that bring the surface's observed median colour to its
nominal colour -- the colour constancy a camera gets from a grey card, with the felt as card.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

MIN_VALUE = 40
"""HSV value below which a pixel's chroma is too noisy to name a colour (0..255)."""


def hsv_of(rgb: Sequence[float]) -> np.ndarray:
    """OpenCV HSV (float, H in 0..180) of one RGB colour given in [0, 1]."""
    pixel = np.clip(np.round(np.asarray(rgb, dtype=float) * 255), 0, 255).astype(np.uint8).reshape(1, 1, 3)
    return cv2.cvtColor(pixel, cv2.COLOR_RGB2HSV).reshape(3).astype(float)


def chroma_of_hsv(hsv: np.ndarray) -> np.ndarray:
    """Chroma points ``(..., 2)`` of HSV values ``(..., 3)`` (module docstring)."""
    hsv = np.asarray(hsv, dtype=np.float32)
    angle = hsv[..., 0] * np.float32(np.pi / 90.0)
    s = hsv[..., 1] / np.float32(255.0)
    return np.stack([s * np.cos(angle), s * np.sin(angle)], axis=-1)


def chroma_of(rgb: Sequence[float]) -> np.ndarray:
    return chroma_of_hsv(hsv_of(rgb))


def white_balance_gains(frame: np.ndarray, surface_mask: np.ndarray, surface_rgb: Sequence[float],
                        min_pixels: int = 50) -> np.ndarray | None:
    """Per-channel gains ``(3,)`` that bring the surface's median colour to ``surface_rgb``.

    The gains keep the frame's overall brightness (their mean is 1).  ``None`` when fewer
    than ``min_pixels`` surface pixels are given or the surface is too dark to measure.
    """
    pixels = frame[surface_mask]
    if len(pixels) < min_pixels:
        return None
    observed = np.median(pixels, axis=0).astype(float)
    nominal = np.asarray(surface_rgb, dtype=float) * 255
    if np.any(observed < 8) or np.any(nominal < 8):
        return None
    gains = nominal / observed
    return gains / gains.mean()


def apply_gains(frame: np.ndarray, gains: np.ndarray | None) -> np.ndarray:
    """``frame`` with its channels scaled by ``gains`` (saturating at 255); itself if ``None``."""
    if gains is None:
        return frame
    return np.clip(frame * np.asarray(gains, dtype=np.float32), 0, 255).astype(np.uint8)


def nearest_colour(hsv: np.ndarray, references: np.ndarray, max_distance: float) -> tuple[np.ndarray, np.ndarray]:
    """For HSV pixels ``(N, 3)``: index of the nearest reference chroma ``(K, 2)`` and the distance.

    Index ``-1`` where the pixel is darker than :data:`MIN_VALUE` or no reference lies
    within ``max_distance``.
    """
    c = chroma_of_hsv(hsv)
    distances = np.linalg.norm(c[:, None, :] - references[None, :, :], axis=2)
    index = np.argmin(distances, axis=1)
    best = distances[np.arange(len(index)), index]
    index[(best > max_distance) | (hsv[:, 2] < MIN_VALUE)] = -1
    return index, best
