"""Captions drawn with OpenCV (no GL needed)."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.render.overlay import Caption, ascii_text, banner_height, draw_caption


def _frame(height: int = 480, width: int = 640) -> np.ndarray:
    rng = np.random.default_rng(0)
    base = np.linspace(60, 200, width, dtype=np.float32)[None, :, None]
    noise = rng.integers(0, 20, (height, width, 3))
    return (base + noise).astype(np.uint8)


CAPTION = Caption(phase="demonstration", game=2, step=7, state="(c, b)", action="GL", reward=0.5)


def test_caption_marks_the_banner_and_nothing_else():
    frame = _frame()
    before = frame.copy()
    out = draw_caption(frame, CAPTION)
    band = banner_height(640)
    assert np.array_equal(frame, before), "draw_caption changed its input"
    assert out.shape == frame.shape and out.dtype == np.uint8
    assert np.array_equal(out[band:], frame[band:])
    assert out[:band].mean() < frame[:band].mean() - 30, "no dark banner"
    # Text: bright (white and amber) pixels on the dark banner.
    assert (out[:band].max(axis=2) > 200).sum() > 500


def test_different_captions_draw_different_text():
    frame = _frame()
    others = [
        Caption("imitation", 2, 7, "(c, b)", "GL", 0.5),
        Caption("demonstration", 3, 7, "(c, b)", "GL", 0.5),
        Caption("demonstration", 2, 8, "(c, b)", "GL", 0.5),
        Caption("demonstration", 2, 7, "(b, 0)", "GL", 0.5),
        Caption("demonstration", 2, 7, "(c, b)", "KR", 0.5),
        Caption("demonstration", 2, 7, "(c, b)", None, 0.5),
        Caption("demonstration", 2, 7, "(c, b)", "GL", 1.5),
    ]
    reference = draw_caption(frame, CAPTION)
    drawn = [draw_caption(frame, caption) for caption in others]
    for caption, image in zip(others, drawn):
        assert not np.array_equal(image, reference), caption
    assert draw_caption(frame, CAPTION).tobytes() == reference.tobytes()


def test_caption_lines_use_the_paper_notation():
    assert CAPTION.lines() == (
        "DEMONSTRATION   game 2   step 7",
        "state (c, b)   action GL   reward +0.50",
    )
    idle = Caption("imitation", 1, 0, "(0, 0)", None, 0.0)
    assert idle.lines()[1].startswith("state (0, 0)   action -")


def test_banner_scales_with_larger_frames():
    out = draw_caption(_frame(720, 1280), CAPTION)
    assert out.shape == (720, 1280, 3)
    assert banner_height(1280) > banner_height(640)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"phase": "learning"}, "phase"), ({"game": -1}, "game"), ({"step": -2}, "step")],
)
def test_bad_captions_are_refused(kwargs, match):
    fields = dict(phase="imitation", game=1, step=0, state="(0, 0)", action=None, reward=0.0)
    fields.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Caption(**fields)


def test_bad_frames_are_refused():
    with pytest.raises(ValueError, match="uint8"):
        draw_caption(np.zeros((480, 640, 3), np.float32), CAPTION)
    with pytest.raises(ValueError, match="uint8"):
        draw_caption(np.zeros((480, 640), np.uint8), CAPTION)


def test_ascii_text_keeps_arrows_readable():
    assert ascii_text("1. (c, b) \u2192 GL") == "1. (c, b) -> GL"
