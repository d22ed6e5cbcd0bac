"""Captions drawn over video frames with OpenCV (numpy and cv2 only, no MuJoCo).

A caption says what the robot is doing, as in the paper's Fig. 7: whether it is
demonstrating or imitating, which game and step, the abstract state in the
paper's notation (``(c, b)``), the action (``GL``) and the reward so far.  It is
drawn on a semi-transparent dark banner across the top of the frame, with a text
size that scales with the frame width (legible at 640x480).

Frames are ``(height, width, 3)`` uint8 RGB arrays.  OpenCV's Hershey fonts are
ASCII-only, so :func:`ascii_text` turns ``→`` into ``->`` and drops other
non-ASCII characters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import cv2
import numpy as np

PHASES: Final[tuple[str, ...]] = ("demonstration", "imitation")

PHASE_COLOURS: Final[dict[str, tuple[int, int, int]]] = {
    "demonstration": (255, 170, 40),  # amber (RGB)
    "imitation": (80, 220, 110),  # green (RGB)
}

FONT: Final[int] = cv2.FONT_HERSHEY_SIMPLEX
BANNER_ALPHA: Final[float] = 0.6
"""Opacity of the banner's black background."""


@dataclass(frozen=True)
class Caption:
    """What one frame shows.

    Attributes:
        phase: ``"demonstration"`` (the robot shows the task) or ``"imitation"``
            (it follows the task it learned).
        game: game number, from 1.
        step: step within the game, from 0.
        state: abstract state label, e.g. ``"(c, b)"`` (game.labels.STATES).
        action: action being executed, e.g. ``"GL"``, or ``None`` between actions.
        reward: reward accumulated so far in this game.
    """

    phase: str
    game: int
    step: int
    state: str
    action: str | None
    reward: float

    def __post_init__(self) -> None:
        if self.phase not in PHASES:
            raise ValueError(f"unknown phase {self.phase!r}; expected one of {PHASES}")
        if self.game < 0 or self.step < 0:
            raise ValueError(f"game and step must be >= 0, got game={self.game}, step={self.step}")

    def lines(self) -> tuple[str, str]:
        """The two text lines of the banner."""
        action = self.action if self.action is not None else "-"
        return (
            f"{self.phase.upper()}   game {self.game}   step {self.step}",
            f"state {self.state}   action {action}   reward {self.reward:+.2f}",
        )


def ascii_text(text: str) -> str:
    """``text`` as OpenCV can draw it: arrows as ``->``, other non-ASCII dropped."""
    text = text.replace("\u2192", "->").replace("\u2190", "<-")
    return text.encode("ascii", "ignore").decode("ascii")


def font_scale_for(width: int) -> float:
    """Hershey font scale for a frame ``width`` pixels wide (0.6 at 640)."""
    return max(0.35, 0.6 * width / 640)


def require_rgb(image: object, what: str = "frame") -> np.ndarray:
    """Return ``image`` if it is a (height, width, 3) uint8 array; else ValueError naming ``what``."""
    if (
        not isinstance(image, np.ndarray)
        or image.dtype != np.uint8
        or image.ndim != 3
        or image.shape[2] != 3
    ):
        raise ValueError(
            f"{what} must be a (height, width, 3) uint8 RGB array, got shape "
            f"{getattr(image, 'shape', None)} dtype {getattr(image, 'dtype', type(image).__name__)}"
        )
    return image


def _metrics(width: int) -> tuple[float, int, int, int]:
    """Font scale, stroke thickness, text height and line pitch for a frame width."""
    scale = font_scale_for(width)
    thickness = max(1, round(2 * scale))
    (_, text_h), baseline = cv2.getTextSize("Ag", FONT, scale, thickness)
    return scale, thickness, text_h, text_h + baseline + int(8 * scale)


def banner_height(width: int) -> int:
    """Height in pixels of the caption banner on a frame ``width`` pixels wide."""
    scale, _, _, line = _metrics(width)
    return 2 * line + int(10 * scale)


def draw_caption(frame: np.ndarray, caption: Caption) -> np.ndarray:
    """A copy of ``frame`` with ``caption`` on a banner across its top.

    The input frame is not modified.  The banner is :func:`banner_height` rows
    tall; its first line (phase, game, step) is in the phase's colour, the
    second (state, action, reward) in white.
    """
    require_rgb(frame)
    out = np.ascontiguousarray(frame).copy()
    height, width = out.shape[:2]
    band = min(banner_height(width), height)
    region = out[:band].astype(np.float32)
    out[:band] = (region * (1.0 - BANNER_ALPHA)).astype(np.uint8)

    scale, thickness, text_h, line = _metrics(width)
    x = int(10 * scale)
    colours = (PHASE_COLOURS[caption.phase], (255, 255, 255))
    for i, (text, colour) in enumerate(zip(caption.lines(), colours)):
        y = int(6 * scale) + i * line + text_h
        cv2.putText(out, ascii_text(text), (x, y), FONT, scale, colour, thickness, cv2.LINE_AA)
    return out


def draw_label(
    image: np.ndarray,
    text: str,
    origin: tuple[int, int],
    scale: float,
    colour: tuple[int, int, int] = (0, 0, 0),
) -> None:
    """Draw ``text`` in place with its baseline's left end at ``origin`` (x, y)."""
    thickness = max(1, round(2 * scale))
    cv2.putText(image, ascii_text(text), origin, FONT, scale, colour, thickness, cv2.LINE_AA)
