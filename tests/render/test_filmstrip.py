"""The Fig. 7-style filmstrip: one labelled tile per primitive."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from lor_sim.render.filmstrip import (
    BACKGROUND,
    filmstrip_layout,
    make_filmstrip,
    primitive_label,
    save_png,
)

COLOURS = [(200, 30, 30), (30, 200, 30), (30, 30, 200), (200, 200, 30), (30, 200, 200)]


def _frames(n: int) -> list[np.ndarray]:
    return [np.full((480, 640, 3), COLOURS[i % len(COLOURS)], np.uint8) for i in range(n)]


def _labels(n: int) -> list[str]:
    return [primitive_label(i + 1, "(c, b)", "GL") for i in range(n)]


@pytest.mark.parametrize("n, columns, grid", [(5, None, (2, 4)), (3, None, (1, 3)), (6, 2, (3, 2))])
def test_one_tile_per_frame_on_the_grid(n, columns, grid):
    image = make_filmstrip(_frames(n), _labels(n), columns=columns, tile_width=200, gap=6)
    layout = filmstrip_layout(n, (480, 640), columns, tile_width=200, gap=6)
    assert (layout.rows, layout.columns) == grid
    assert layout.frame_height == 150
    rows, cols = grid
    assert image.shape == (
        rows * (150 + layout.label_height) + (rows + 1) * 6,
        cols * 200 + (cols + 1) * 6,
        3,
    )
    for i in range(n):
        y, x = layout.frame_origin(i)
        tile = image[y : y + 150, x : x + 200]
        assert np.all(tile == COLOURS[i % len(COLOURS)]), f"tile {i} is not frame {i}"
        label = image[y + 150 : y + 150 + layout.label_height, x : x + 200]
        assert (label.max(axis=2) < 100).sum() > 50, f"tile {i} has no label text"
    # Cells past the last frame stay blank.
    for i in range(n, rows * cols):
        r, c = divmod(i, cols)
        y = 6 + r * (layout.cell_height + 6)
        x = 6 + c * (200 + 6)
        assert np.all(image[y : y + layout.cell_height, x : x + 200] == BACKGROUND)


def test_labels_differ_between_tiles():
    frames = _frames(2)
    frames[1] = frames[0].copy()
    image = make_filmstrip(frames, ["1. (c, b) -> GL", "2. (0, b) -> KR"], tile_width=200)
    layout = filmstrip_layout(2, (480, 640), tile_width=200)
    strips = []
    for i in range(2):
        y, x = layout.frame_origin(i)
        strips.append(image[y + 150 : y + 150 + layout.label_height, x : x + 200])
    assert not np.array_equal(strips[0], strips[1])


def test_primitive_label_is_the_paper_notation():
    assert primitive_label(1, "(c, b)", "GL") == "1. (c, b) \u2192 GL"


def test_mismatched_inputs_are_refused():
    with pytest.raises(ValueError, match="2 frames but 1 labels"):
        make_filmstrip(_frames(2), ["a"])
    with pytest.raises(ValueError, match="frame 1 has shape"):
        make_filmstrip([_frames(1)[0], np.zeros((10, 10, 3), np.uint8)], ["a", "b"])


def test_png_round_trip_is_atomic(tmp_path):
    image = make_filmstrip(_frames(4), _labels(4), tile_width=160)
    path = save_png(tmp_path / "fig7.png", image)
    assert [p.name for p in tmp_path.iterdir()] == ["fig7.png"]
    back = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    assert np.array_equal(back, image)
    # A bad image is refused before anything is written; the old PNG stays.
    before = path.read_bytes()
    with pytest.raises(ValueError):
        save_png(path, image.astype(np.float32))
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["fig7.png"]
