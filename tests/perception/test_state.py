"""State recognition on rendered frames with known ground truth."""

import numpy as np
import pytest

from lor_sim.perception.geometry import CalibrationError
from lor_sim.perception.registration import register_table
from lor_sim.perception.state import recognise_state
from tests.perception.conftest import paint_top_rows

pytestmark = pytest.mark.render


def test_every_state_is_read_from_one_frame(view, state_frames):
    _, calibration, table = view
    for label, frame in state_frames.items():
        reading = recognise_state(frame, calibration, table)
        assert reading.label == label, (label, reading.reason)
        assert reading.confidence >= 0.5
        assert len(reading.slots) == 2


def test_no_caption_is_read_frames_with_painted_top_rows_read_the_same(view, state_frames):
    _, calibration, table = view
    for label in ("(c, b)", "(B, 0)", "(0, 0)", "(b, c)"):
        painted = paint_top_rows(state_frames[label])
        assert recognise_state(painted, calibration, table).label == label


def test_reading_is_deterministic(view, state_frames):
    _, calibration, table = view
    a = recognise_state(state_frames["(c, B)"], calibration, table)
    b = recognise_state(state_frames["(c, B)"].copy(), calibration, table)
    assert a.to_dict() == b.to_dict()


def test_the_evidence_places_each_object_in_its_slot(view, state_frames):
    _, calibration, table = view
    reading = recognise_state(state_frames["(B, b)"], calibration, table)
    by_kind = {d.symbol: d for d in reading.detections}
    assert by_kind["B"].slot == "left" and by_kind["b"].slot == "right"
    for d in reading.detections:
        assert d.slot_distance < 0.02  # placed within 2 cm of the slot centre (jitter is 6 mm)
        assert 0.6 < d.area_ratio < 1.4


def test_moved_camera_is_registered_on_the_table(view, camera):
    """The camera turned and shifted (viewing conditions), the calibration not: registration
    finds the pose and the states read right."""
    from lor_sim.sim.appearance import CameraChange, ViewingConditions, applied
    from lor_sim.sim.calibration import camera_calibration

    scene, calibration, table = view
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    moved = ViewingConditions(cameras=(CameraChange("front", (0.015, -0.02, 0.01), (1.8, -1.5, 2.0)),))
    scene.arrange("(c, b)")
    with applied(model, moved, data):
        frame = camera.render(scene.physics)
        truth = camera_calibration(scene.physics, "front")
    probe = np.vstack([table.slots["left"], table.slots["right"]])
    registration = register_table(frame, calibration, table)
    assert registration.corrected, registration.reason
    before = np.abs(calibration.project(probe) - truth.project(probe)).max()
    after = np.abs(registration.calibration.project(probe) - truth.project(probe)).max()
    assert before > 15 and after < 5, (before, after)
    assert recognise_state(frame, registration.calibration, table).label == "(c, b)"


def test_no_table_in_view_is_unknown_with_the_reason(view):
    _, calibration, table = view
    for frame in (np.zeros((480, 640, 3), np.uint8),
                  np.random.default_rng(0).integers(0, 256, (480, 640, 3), dtype=np.uint8)):
        reading = recognise_state(frame, calibration, table)
        assert reading.label is None and reading.reason.startswith("no table in view")


def test_an_object_hidden_by_the_arm_is_unknown_not_empty(view, state_frames, camera):
    """The arm's white forearm held across the left slot, a box behind it: never '(0, b)'."""
    import mujoco

    scene, calibration, table = view
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    scene.arrange("(c, b)")
    saved = scene.get_state()
    grasp = scene.world.motions["GL"].ctrl
    readings = []
    for row in grasp[int(0.2 * len(grasp)):int(0.55 * len(grasp)):4]:
        data.qpos[[model.jnt_qposadr[model.joint(f"joint{i}").id] for i in range(1, 6)]] = row[:5]
        mujoco.mj_forward(model, data)
        readings.append(recognise_state(camera.render(scene.physics), calibration, table))
    scene.set_state(saved)
    assert all(r.label in ("(c, b)", None) for r in readings), [r.label for r in readings]
    assert any(r.label is None for r in readings)  # some poses hide the box: said so
    hidden = [r for r in readings if r.label is None]
    assert all(r.reason for r in hidden)


def test_a_frame_of_another_size_is_an_error(view, state_frames):
    _, calibration, table = view
    with pytest.raises(CalibrationError, match="is 320x240"):
        recognise_state(state_frames["(0, 0)"][::2, ::2], calibration, table)
