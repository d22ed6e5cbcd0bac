"""Action recognition on rendered primitives with known ground truth (pixels only)."""

import pytest

from lor_sim.perception.action import ActionReading, recognise_action
from lor_sim.perception.geometry import CalibrationError
from tests.perception.conftest import paint_top_rows

pytestmark = pytest.mark.render

CASES = {"TL": "(B, 0)", "TR": "(0, c)", "KL": "(b, 0)", "KR": "(0, B)", "GL": "(c, 0)", "GR": "(0, b)"}
"""Each primitive from a state where it does something or nothing (the recogniser must not care)."""
STRIDE = 2  # 25 frames/s at the 20 ms control step


@pytest.fixture(scope="module")
def primitive_frames(view, camera):
    """``{action: (rest frame before, frames of the motion)}`` at 25 frames/s."""
    scene = view[0]
    out = {}
    for action, state in CASES.items():
        scene.arrange(state)
        before = camera.render(scene.physics)
        frames, count = [], [0]
        steps = scene.world.motions[action].steps

        def film(physics):
            count[0] += 1
            if count[0] <= steps and count[0] % STRIDE == 0:
                frames.append(camera.render(physics))

        scene.execute(action, film)
        out[action] = (before, frames)
    return out


def test_each_primitive_is_recognised_at_25_frames_per_second(view, primitive_frames):
    _, calibration, table = view
    for action, (before, frames) in primitive_frames.items():
        reading = recognise_action(frames, before, calibration, table, fps=25.0)
        assert reading.label == action, (action, reading.reason, reading.features)
        assert reading.confidence >= 0.5


def test_and_from_a_fifth_of_the_frames(view, primitive_frames):
    _, calibration, table = view
    for action, (before, frames) in primitive_frames.items():
        reading = recognise_action(frames[::5], before, calibration, table, fps=5.0)
        assert reading.label == action, (action, reading.reason, reading.features)


def test_painted_top_rows_change_nothing(view, primitive_frames):
    """No caption is read: the frames' top rows painted over give the same readings."""
    _, calibration, table = view
    for action in ("TR", "KL", "GR"):
        before, frames = primitive_frames[action]
        plain = recognise_action(frames, before, calibration, table, fps=25.0)
        painted = recognise_action([paint_top_rows(f) for f in frames], paint_top_rows(before), calibration, table,
                                   fps=25.0)
        assert painted.label == plain.label == action


def test_features_say_where_the_hand_went(view, primitive_frames):
    _, calibration, table = view
    readings = {a: recognise_action(f, b, calibration, table, fps=25.0) for a, (b, f) in primitive_frames.items()}
    touch, kick, grasp = readings["TL"].features, readings["KL"].features, readings["GL"].features
    assert touch["tip_height"] > 0.06 > kick["tip_height"]  # a touch stops above the objects
    assert grasp["tip_height"] < 0.05
    assert kick["offset"] < -0.04 < grasp["offset"]  # a kick comes down beside the slot
    assert grasp["width"] > kick["width"] + 0.03  # an open gripper
    assert grasp["duration_s"] > 2 * touch["duration_s"] * 0.8  # carried to the container
    assert readings["GR"].features["over_container"] > 0.05


def test_no_hand_seen_is_unknown(view, primitive_frames):
    _, calibration, table = view
    before, _ = primitive_frames["TL"]
    reading = recognise_action([before] * 10, before, calibration, table, fps=25.0)
    assert isinstance(reading, ActionReading) and reading.label is None
    assert "never seen" in reading.reason


def test_deterministic_and_size_checked(view, primitive_frames):
    _, calibration, table = view
    before, frames = primitive_frames["KR"]
    a = recognise_action(frames, before, calibration, table, fps=25.0)
    b = recognise_action([f.copy() for f in frames], before.copy(), calibration, table, fps=25.0)
    assert a.to_dict(True) == b.to_dict(True)
    with pytest.raises(CalibrationError):
        recognise_action([f[::2, ::2] for f in frames], before, calibration, table, fps=25.0)
