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


def _filmed_under(view, camera, conditions, label):
    """``label`` arranged and filmed under ``conditions``; the frame and the moved camera's true
    calibration (read from the simulator, for the test only)."""
    from lor_sim.sim.appearance import applied
    from lor_sim.sim.calibration import camera_calibration

    scene = view[0]
    scene.arrange(label)
    with applied(scene.physics.model.ptr, conditions, scene.physics.data.ptr):
        return camera.render(scene.physics), camera_calibration(scene.physics, "front")


def test_moved_camera_is_registered_on_the_table(view, camera):
    """The camera turned and shifted (viewing conditions), the calibration not: registration
    finds the pose and the states read right."""
    from lor_sim.sim.appearance import CameraChange, ViewingConditions

    _, calibration, table = view
    moved = ViewingConditions(cameras=(CameraChange("front", (0.015, -0.02, 0.01), (1.8, -1.5, 2.0)),))
    frame, truth = _filmed_under(view, camera, moved, "(c, b)")
    probe = np.vstack([table.slots["left"], table.slots["right"]])
    registration = register_table(frame, calibration, table)
    assert registration.corrected, registration.reason
    before = np.abs(calibration.project(probe) - truth.project(probe)).max()
    after = np.abs(registration.calibration.project(probe) - truth.project(probe)).max()
    assert before > 15 and after < 3, (before, after)
    assert recognise_state(frame, registration.calibration, table).label == "(c, b)"


@pytest.mark.parametrize("draw", [0, 1, 2])
def test_registration_finds_cameras_bumped_by_drawn_viewing_conditions(view, camera, draw):
    """Lights, colours and the camera pose drawn as the evaluation draws them: the slots land
    within 3 px of where the moved camera really sees them, from one frame of the table."""
    from lor_sim.sim.appearance import sample_conditions

    scene, calibration, table = view
    conditions = sample_conditions(scene.physics.model.ptr, np.random.default_rng([11, draw]))
    frame, truth = _filmed_under(view, camera, conditions, "(B, c)")
    probe = np.vstack([table.slots["left"], table.slots["right"]])
    registration = register_table(frame, calibration, table)
    assert registration.corrected, registration.reason
    after = np.linalg.norm(registration.calibration.project(probe) - truth.project(probe), axis=1).max()
    assert after < 3.0, (draw, after, registration.to_dict())
    assert registration.inlier_fraction > 0.7


def test_the_arms_paint_is_named_the_robots_not_the_tables(view, state_frames):
    """The orange links are near the wood in hue; named after the robot's paint, they are
    neither table outline for the registration nor table under a slot."""
    import mujoco

    from lor_sim.perception.pixels import name_colours, table_view

    scene, calibration, table = view
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    accent = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, "arm_accent")
    geoms = [g for g in range(model.ngeom) if model.geom_matid[g] == accent]
    assert geoms
    segmenter = mujoco.Renderer(model, 480, 640)
    segmenter.enable_segmentation_rendering()
    try:
        scene.arrange("(0, 0)")
        segmenter.update_scene(data, camera="front")
        seg = segmenter.render()
    finally:
        segmenter.close()
    painted = np.isin(seg[..., 0], geoms) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM)
    tv = table_view(calibration, table)
    x0, y0, x1, y1 = tv.roi
    named = name_colours(state_frames["(0, 0)"], calibration, table).named
    inside = painted[y0:y1, x0:x1]
    assert inside.sum() > 200, "no orange link in the region examined: the test shows nothing"
    names = named[inside]
    assert np.mean(names >= tv.robot_from) > 0.9
    assert np.mean((names >= tv.n_objects) & (names < tv.robot_from)) < 0.1  # edges blurred into the wood


def test_no_table_in_view_is_unknown_with_the_reason(view):
    _, calibration, table = view
    for frame in (np.zeros((480, 640, 3), np.uint8),
                  np.random.default_rng(0).integers(0, 256, (480, 640, 3), dtype=np.uint8)):
        reading = recognise_state(frame, calibration, table)
        assert reading.label is None and reading.reason.startswith("no table in view")


@pytest.mark.slow  # a long chain / many arm poses: CI's slow run
def test_an_object_hidden_by_the_arm_is_unknown_not_empty(view, camera):
    """The arm held through the grasp's poses in front of a box in the left slot: the reading
    is right or unknown, never wrong, and unknown where most of the box is hidden (MuJoCo's
    segmentation says how much)."""
    import mujoco

    scene, calibration, table = view
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    scene.seed(0)
    scene.arrange("(c, b)")
    saved = scene.get_state()
    box = next(model.body(f"box_{i}").geomadr[0] for i in (0, 1) if scene.physics.named.data.xpos[f"box_{i}"][2] > 0)
    segmenter = mujoco.Renderer(model, 480, 640)
    segmenter.enable_segmentation_rendering()

    def box_pixels():
        segmenter.update_scene(data, camera="front")
        seg = segmenter.render()
        return int(((seg[..., 0] == box) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM)).sum())

    whole = box_pixels()
    joints = [model.jnt_qposadr[model.joint(f"joint{i}").id] for i in range(1, 6)]
    grasp = scene.world.motions["GL"].ctrl
    seen = []
    try:
        for row in grasp[::3]:
            data.qpos[joints] = row[:5]
            mujoco.mj_forward(model, data)
            seen.append((1 - box_pixels() / whole, recognise_state(camera.render(scene.physics), calibration, table)))
    finally:
        segmenter.close()
        scene.set_state(saved)
    assert all(r.label in ("(c, b)", None) for _, r in seen), [(round(h, 2), r.label) for h, r in seen]
    mostly_hidden = [r for hidden, r in seen if hidden > 0.6]
    assert mostly_hidden, "no pose hid the box: the test shows nothing"
    assert all(r.label is None and r.reason for r in mostly_hidden)


def test_a_frame_of_another_size_is_an_error(view, state_frames):
    _, calibration, table = view
    with pytest.raises(CalibrationError, match="is 320x240"):
        recognise_state(state_frames["(0, 0)"][::2, ::2], calibration, table)
