"""The sweep's degradations are pure, seeded and fit the calibration."""

import numpy as np
import pytest

from lor_sim.perception.degrade import Degradation, add_noise, blur, occlude, resize
from tests.perception.test_geometry import _camera


def _frame():
    rng = np.random.default_rng(0)
    return rng.integers(0, 256, (480, 640, 3), dtype=np.uint8)


def test_each_degradation_does_what_it_says():
    frame = _frame()
    assert resize(frame, 160, 120).shape == (120, 160, 3)
    assert add_noise(frame, 0.0, np.random.default_rng(1)) is frame
    noisy = add_noise(frame, 10.0, np.random.default_rng(1))
    assert 5 < np.abs(noisy.astype(int) - frame).mean() < 12
    smooth = blur(frame, 3.0)
    assert smooth.std() < frame.std() / 2
    hidden = occlude(frame, (0.5, 0.5, 1.0, 1.0))
    assert np.all(hidden[240:, 320:] == 90) and np.array_equal(hidden[:240], frame[:240])
    assert frame.sum() == _frame().sum()  # nothing changed in place


def test_same_seed_same_frames_and_strides():
    d = Degradation(width=320, height=240, noise=8.0, blur=1.0, occluder=(0, 0.8, 1, 1), frame_stride=3)
    frames = [_frame() for _ in range(7)]
    a = list(d.frames(frames, np.random.default_rng(5)))
    b = list(d.frames(frames, np.random.default_rng(5)))
    assert len(a) == 3 and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert a[0].shape == (240, 320, 3)
    assert d.fps(25.0) == pytest.approx(25 / 3)
    cal = d.calibration(_camera())
    cal.check_frame(a[0].shape)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="both width and height"):
        Degradation(width=320)
    with pytest.raises(ValueError, match="too small"):
        Degradation(width=8, height=6)
    with pytest.raises(ValueError):
        Degradation(frame_stride=0)
