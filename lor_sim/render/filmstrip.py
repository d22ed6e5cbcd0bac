"""Fig. 7-style filmstrip: one labelled frame per primitive of a game.

The paper's Fig. 7 ("Robot following the learned task") shows the robot in a
row of snapshots.  :func:`make_filmstrip` lays such snapshots out on a white
grid, ``columns`` tiles per row, each tile a frame scaled to ``tile_width``
pixels with its label printed underneath (e.g. ``"1. (c, b) -> GL"``, see
:func:`primitive_label`).  :func:`save_png` writes the result atomically.

Images are ``(height, width, 3)`` uint8 RGB arrays (numpy and cv2 only).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from lor_sim.io import atomic_write_bytes
from lor_sim.render.overlay import FONT, ascii_text, draw_label, require_rgb

BACKGROUND = (255, 255, 255)
DEFAULT_COLUMNS = 4


def primitive_label(number: int, state: str, action: str) -> str:
    """The label of a filmstrip tile.

    ``primitive_label(1, "(c, b)", "GL") == "1. (c, b) → GL"`` (drawn as ``->``).
    """
    return f"{number}. {state} \u2192 {action}"


@dataclass(frozen=True)
class FilmstripLayout:
    """Geometry of a filmstrip, in pixels.

    The image is ``gap`` pixels of margin around a grid of ``rows`` x ``columns``
    cells, ``gap`` apart; each cell is a ``frame_height`` x ``tile_width`` frame
    above a ``label_height`` label strip.  Tiles fill rows left to right.
    """

    n_tiles: int
    rows: int
    columns: int
    tile_width: int
    frame_height: int
    label_height: int
    gap: int

    @property
    def cell_height(self) -> int:
        return self.frame_height + self.label_height

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(height, width, 3)`` of the whole image."""
        height = self.rows * self.cell_height + (self.rows + 1) * self.gap
        width = self.columns * self.tile_width + (self.columns + 1) * self.gap
        return (height, width, 3)

    def frame_origin(self, index: int) -> tuple[int, int]:
        """``(y, x)`` of the top-left pixel of tile ``index``'s frame."""
        if not 0 <= index < self.n_tiles:
            raise IndexError(f"tile {index} out of range for {self.n_tiles} tiles")
        row, col = divmod(index, self.columns)
        y = self.gap + row * (self.cell_height + self.gap)
        x = self.gap + col * (self.tile_width + self.gap)
        return (y, x)


def _label_scale(tile_width: int) -> float:
    return max(0.4, 0.7 * tile_width / 320)


def _text_width(text: str, scale: float) -> int:
    return cv2.getTextSize(text, FONT, scale, max(1, round(2 * scale)))[0][0]


def filmstrip_layout(
    n_tiles: int,
    frame_shape: Sequence[int],
    columns: int | None = None,
    tile_width: int = 320,
    gap: int = 8,
) -> FilmstripLayout:
    """The layout :func:`make_filmstrip` uses for ``n_tiles`` frames of ``frame_shape``."""
    if n_tiles < 1:
        raise ValueError("a filmstrip needs at least one frame")
    if tile_width < 16 or gap < 0:
        raise ValueError(f"tile_width ({tile_width}) must be >= 16 and gap ({gap}) >= 0")
    columns = min(n_tiles, DEFAULT_COLUMNS) if columns is None else columns
    if columns < 1:
        raise ValueError(f"columns must be >= 1, got {columns}")
    height, width = int(frame_shape[0]), int(frame_shape[1])
    scale = _label_scale(tile_width)
    (_, text_h), baseline = cv2.getTextSize("Ag", FONT, scale, max(1, round(2 * scale)))
    return FilmstripLayout(
        n_tiles=n_tiles,
        rows=math.ceil(n_tiles / columns),
        columns=columns,
        tile_width=tile_width,
        frame_height=max(1, round(tile_width * height / width)),
        label_height=text_h + baseline + 12,
        gap=gap,
    )


def make_filmstrip(
    frames: Sequence[np.ndarray],
    labels: Sequence[str],
    columns: int | None = None,
    tile_width: int = 320,
    gap: int = 8,
) -> np.ndarray:
    """A grid image of ``frames``, each labelled with the matching entry of ``labels``.

    All frames must have the same size; they are scaled to ``tile_width``
    pixels wide.  ``columns`` defaults to ``min(len(frames), 4)``.  The image's
    geometry is :func:`filmstrip_layout` of the same arguments.
    """
    if len(frames) != len(labels):
        raise ValueError(f"{len(frames)} frames but {len(labels)} labels")
    if len(frames) == 0:
        raise ValueError("a filmstrip needs at least one frame")
    first = frames[0]
    for i, frame in enumerate(frames):
        require_rgb(frame, f"frame {i}")
        if frame.shape != first.shape:
            raise ValueError(f"frame {i} has shape {frame.shape}, frame 0 has {first.shape}")
    layout = filmstrip_layout(len(frames), first.shape, columns, tile_width, gap)
    image = np.full(layout.shape, BACKGROUND, dtype=np.uint8)
    scale = _label_scale(tile_width)
    for i, (frame, label) in enumerate(zip(frames, labels)):
        y, x = layout.frame_origin(i)
        size = (layout.tile_width, layout.frame_height)
        tile = cv2.resize(frame, size, interpolation=cv2.INTER_AREA)
        image[y : y + layout.frame_height, x : x + layout.tile_width] = tile
        text = ascii_text(label)
        fit = scale  # shrink the font until a long label fits the tile
        while fit > 0.3 and _text_width(text, fit) > tile_width - 8:
            fit *= 0.9
        baseline_y = y + layout.frame_height + layout.label_height - 8
        draw_label(image, text, (x + 4, baseline_y), fit)
    return image


def save_png(path: str | os.PathLike[str], image: np.ndarray) -> Path:
    """Write an RGB ``image`` to ``path`` as PNG, atomically; return the path."""
    target = Path(path)
    if target.suffix.lower() != ".png":
        raise ValueError(f"PNG path must end in .png, got {str(target)!r}")
    require_rgb(image, "image")
    ok, encoded = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError(f"OpenCV could not encode a {image.shape} image as PNG")
    return atomic_write_bytes(target, encoded.tobytes())
