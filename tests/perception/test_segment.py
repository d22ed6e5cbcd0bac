"""Segmentation on synthetic signals: away scores frame by frame -> the motions (no rendering)."""

import numpy as np
import pytest

from lor_sim.perception import segment as S

FPS = 10.0  # MIN_MOTION_S = 0.3 s is 3 frames
AWAY, HOME = 0.2, 0.0


def _signal(*runs: tuple[float, int]) -> list[float]:
    """``(score, frames)`` runs laid end to end."""
    return [score for score, frames in runs for _ in range(frames)]


def _spans(scores, fps=FPS):
    return [(m.start, m.end) for m in S.motion_spans(scores, fps)]


def test_the_minimum_is_three_frames_here():
    assert S.MotionSegmenter(FPS).min_frames == 3 == round(S.MIN_MOTION_S * FPS)
    assert S.MotionSegmenter(1.0).min_frames == 1  # never less than one frame


def test_a_blip_shorter_than_the_minimum_is_rest():
    assert _spans(_signal((HOME, 5), (AWAY, 2), (HOME, 10))) == []
    assert _spans(_signal((HOME, 5), (AWAY, 3), (HOME, 10))) == [(5, 8)]  # exactly the minimum is a motion


def test_the_segmenter_says_start_end_and_blip_where_they_happen():
    segmenter = S.MotionSegmenter(FPS)
    events = [segmenter.step(x) for x in _signal((HOME, 2), (AWAY, 1), (HOME, 2), (AWAY, 4), (HOME, 1))]
    assert events == [None, None, "start", "blip", None, "start", None, None, None, "end"]
    assert (segmenter.span().start, segmenter.span().end, segmenter.span().frames) == (5, 9, 4)


def test_the_level_itself_is_rest():
    assert _spans([S.AWAY_LEVEL] * 20) == []
    assert _spans(_signal((HOME, 2), (np.nextafter(S.AWAY_LEVEL, 1), 5), (HOME, 2))) == [(2, 7)]


def test_two_motions_separated_by_rest():
    scores = _signal((HOME, 4), (AWAY, 6), (HOME, 5), (AWAY, 8), (HOME, 3))
    assert _spans(scores) == [(4, 10), (15, 23)]


def test_a_blip_inside_the_rest_between_two_motions_changes_nothing():
    with_blip = _signal((HOME, 4), (AWAY, 6), (HOME, 2), (AWAY, 1), (HOME, 2), (AWAY, 8), (HOME, 3))
    assert _spans(with_blip) == [(4, 10), (15, 23)]


def test_a_signal_that_ends_inside_a_motion_keeps_it_up_to_its_last_frame():
    assert _spans(_signal((HOME, 4), (AWAY, 6), (HOME, 5), (AWAY, 4))) == [(4, 10), (15, 19)]
    segmenter = S.MotionSegmenter(FPS)
    for x in _signal((HOME, 4), (AWAY, 4)):
        segmenter.step(x)
    assert segmenter.away and segmenter.unfinished() == S.MotionSpan(4, 8)


def test_still_changing_at_the_end_but_for_less_than_the_minimum_is_rest():
    assert _spans(_signal((HOME, 4), (AWAY, 6), (HOME, 5), (AWAY, 2))) == [(4, 10)]
    segmenter = S.MotionSegmenter(FPS)
    for x in _signal((HOME, 4), (AWAY, 2)):
        segmenter.step(x)
    assert segmenter.away and segmenter.unfinished() is None


def test_no_motion_at_all():
    assert _spans([]) == [] and _spans([HOME] * 30) == []
    assert S.MotionSegmenter(FPS).unfinished() is None


# ------------------------------------------------------------------ the scores from pixels


def test_changed_share_counts_pixels_beyond_the_level_inside_the_region():
    a = np.full((10, 20, 3), 100, np.uint8)
    b = a.copy()
    b[:, :5, 1] = 100 + S.CHANGE_LEVEL + 1  # a quarter of the columns, one channel, past the level
    b[:, 5:10] = 100 + S.CHANGE_LEVEL  # at the level: the same pixel
    everywhere = np.ones((10, 20), bool)
    assert S.changed_share(a, b, everywhere) == pytest.approx(0.25)
    left = np.zeros((10, 20), bool)
    left[:, :10] = True
    assert S.changed_share(a, b, left) == pytest.approx(0.5)
    assert S.changed_share(a, b, np.zeros((10, 20), bool)) == 0.0
    assert S.away_score(b, a, everywhere, level=S.CHANGE_LEVEL + 1) == 0.0


def test_the_change_level_follows_the_noise_of_a_noisy_video():
    rng = np.random.default_rng(0)
    scene = rng.integers(60, 200, (120, 160, 3)).astype(np.int16)
    clean = scene.astype(np.uint8)
    assert S.change_level(clean, clean.copy()) == S.CHANGE_LEVEL
    noisy = [np.clip(scene + rng.normal(0, 12, scene.shape), 0, 255).astype(np.uint8) for _ in range(2)]
    level = S.change_level(*noisy)
    assert 70 <= level <= 100  # five times the noise of a difference of two frames: 5 * 12 * sqrt(2) = 85
    assert S.changed_share(*noisy, np.ones((120, 160), bool), level) < 0.01  # noise alone is not a motion
