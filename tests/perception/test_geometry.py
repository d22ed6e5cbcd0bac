"""The camera calibration and table description as data: projection, back-projection, files."""

import dataclasses
import math

import cv2
import numpy as np
import pytest

from lor_sim.perception.geometry import CalibrationError, CameraCalibration, ObjectModel, TableDescription, \
    TablePart, pinhole_calibration


def _camera(width=640, height=480):
    # Looking down +x from (-1, 0, 1), tilted 30 degrees down; OpenCV axes: right = -y, down, forward.
    pitch = math.radians(30)
    forward = np.array([math.cos(pitch), 0.0, -math.sin(pitch)])
    right = np.array([0.0, -1.0, 0.0])
    down = np.cross(forward, right)
    return pinhole_calibration(45.0, width, height, [-1.0, 0.0, 1.0], np.column_stack([right, down, forward]), "test")


def _table():
    return TableDescription(
        slots={"left": [0.4, 0.12, 0.406], "right": [0.4, -0.12, 0.4]}, slot_radius=0.072, plane_z=0.4,
        table_thickness=0.04, table_xy_min=[0.2, -0.3], table_xy_max=[0.6, 0.3], surface_rgb=(0.16, 0.42, 0.28),
        table_rgbs=((0.45, 0.3, 0.18),), container_centre=[0.3, -0.43, 0.3], container_half_extents=[0.1, 0.08, 0.07],
        objects=(ObjectModel("B", "large ball", "sphere", 0.045, (0.85, 0.15, 0.12)),
                 ObjectModel("c", "box", "box", 0.025, (0.95, 0.7, 0.15))),
        hand_rgb=(0.25, 0.26, 0.28))


def test_intrinsics_follow_fovy_and_size():
    cal = _camera()
    f = 240 / math.tan(math.radians(22.5))
    assert cal.K[0, 0] == pytest.approx(f) and cal.K[1, 1] == pytest.approx(f)
    assert cal.K[0, 2] == pytest.approx(319.5) and cal.K[1, 2] == pytest.approx(239.5)
    assert np.allclose(cal.centre, [-1, 0, 1])


def test_projection_is_opencvs_and_back_projection_inverts_it():
    cal = _camera()
    points = np.array([[0.4, 0.1, 0.4], [0.6, -0.2, 0.45], [0.2, 0.0, 0.5]])
    pixels = cal.project(points)
    expected, _ = cv2.projectPoints(points.reshape(-1, 1, 3), cal.rvec, cal.tvec, cal.K, cal.dist)
    assert np.allclose(pixels, expected.reshape(-1, 2))
    for p, q in zip(points, pixels):
        assert np.allclose(cal.on_plane([q], 2, p[2])[0], p, atol=1e-9)
        assert np.allclose(cal.on_plane([q], 0, p[0])[0], p, atol=1e-9)
    # The optical axis hits the image centre; right in the world (-y) is right in the image.
    assert np.allclose(cal.project([[0.0, 0.0, 1.0 - math.tan(math.radians(30))]]), [[319.5, 239.5]], atol=1e-6)
    assert cal.project([[0.4, -0.2, 0.4]])[0, 0] > cal.project([[0.4, 0.2, 0.4]])[0, 0]


def test_a_ray_parallel_to_the_plane_or_behind_the_camera_meets_nothing():
    cal = _camera()
    above_horizon = cal.on_plane([[320.0, 0.0]], 2, 5.0)  # the plane above the camera, seen looking down
    assert np.all(np.isnan(above_horizon))


def test_scaled_calibration_sees_the_same_points_at_the_smaller_size():
    cal = _camera()
    small = cal.scaled(160, 120)
    points = np.array([[0.4, 0.1, 0.4], [0.5, -0.1, 0.42]])
    assert np.allclose((small.project(points) + 0.5) * 4 - 0.5, cal.project(points), atol=1e-9)
    assert small.size == (160, 120)


def test_frame_size_must_fit():
    cal = _camera()
    cal.check_frame((480, 640, 3))
    with pytest.raises(CalibrationError, match="320x240 but the calibration of camera 'test' is for 640x480"):
        cal.check_frame((240, 320, 3))


def test_files_round_trip_and_malformed_ones_are_named():
    cal = _camera()
    again = CameraCalibration.from_dict(cal.to_dict())
    assert np.allclose(again.K, cal.K) and np.allclose(again.rvec, cal.rvec) and again.size == cal.size
    table = _table()
    back = TableDescription.from_dict(table.to_dict())
    assert back.to_dict() == table.to_dict()
    with pytest.raises(CalibrationError, match="cal.json: not a camera calibration"):
        CameraCalibration.from_dict({"K": 1}, "cal.json")
    bad = cal.to_dict()
    del bad["tvec"]
    with pytest.raises(CalibrationError, match="missing field 'tvec'"):
        CameraCalibration.from_dict(bad)
    bad = cal.to_dict() | {"K": [[0, 0, 0], [0, 0, 0], [0, 0, 1]]}
    with pytest.raises(CalibrationError, match="positive focal lengths"):
        CameraCalibration.from_dict(bad)
    wrong = table.to_dict() | {"slot_radius": 0.2}
    with pytest.raises(CalibrationError, match="below half the slot spacing"):
        TableDescription.from_dict(wrong, "table.json")
    with pytest.raises(CalibrationError, match="shape must be one of"):
        ObjectModel("x", "cone", "cone", 0.02, (1, 0, 0))


def test_table_corners_and_slab():
    table = _table()
    assert table.table_corners().shape == (4, 3)
    slab = table.slab_corners()
    assert slab[:, 2].max() == pytest.approx(0.406) and slab[:, 2].min() == pytest.approx(0.36)
    assert table.surface_rgb in table.table_rgbs
    assert table.object("c").name == "box"
    with pytest.raises(KeyError):
        table.object("b")


def test_table_parts_are_boxes_and_an_old_description_has_the_slab():
    table = _table()
    assert table.parts == () and len(table.solid_parts()) == 1
    slab = table.solid_parts()[0]
    assert np.allclose(np.sort(slab.corners(), axis=0), np.sort(table.slab_corners(), axis=0))
    turn = cv2.Rodrigues(np.array([0.0, 0.0, math.pi / 4]))[0]
    leg = TablePart([0.23, 0.27, 0.18], turn, [0.02, 0.02, 0.18])
    corners = leg.corners()
    assert corners.shape == (8, 3) and np.allclose(corners.mean(axis=0), leg.centre)
    assert np.allclose(np.ptp(corners[:, 2]), 0.36) and np.allclose(np.ptp(corners[:, 0]), 0.04 * math.sqrt(2))
    points = leg.edge_points(0.01)
    local = np.abs((points - leg.centre) @ turn)  # in the box's own axes
    assert np.all(local <= leg.half_size + 1e-12)
    on_faces = np.isclose(local, leg.half_size, atol=1e-12).sum(axis=1)
    assert np.all(on_faces >= 2)  # on an edge: at the box's limits along two axes at least
    assert len(points) >= 4 * 37 + 8 * 5  # 4 edges of 0.36 m and 8 of 0.04 m, at most 1 cm apart
    with_parts = dataclasses.replace(table, parts=(leg,), robot_rgbs=((0.95, 0.45, 0.1),))
    back = TableDescription.from_dict(with_parts.to_dict())
    assert back.to_dict() == with_parts.to_dict() and len(back.parts) == 1
    old = with_parts.to_dict()
    del old["parts"], old["robot_rgbs"]
    assert TableDescription.from_dict(old).parts == ()
    with pytest.raises(CalibrationError, match="half sizes must be positive"):
        TablePart([0, 0, 0], np.eye(3), [0.1, 0.0, 0.1])
    with pytest.raises(CalibrationError, match="rotation matrix"):
        TablePart([0, 0, 0], 2 * np.eye(3), [0.1, 0.1, 0.1])
    with pytest.raises(CalibrationError, match="parts must be a list"):
        TableDescription.from_dict(with_parts.to_dict() | {"parts": "legs"})
