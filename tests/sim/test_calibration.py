"""The scene's cameras as OpenCV calibrations, checked against MuJoCo's own rendering."""

import numpy as np
import pytest

from lor_sim.sim.calibration import camera_calibration, camera_names, table_description


def test_table_description_reads_the_scene(scene):
    table = table_description(scene.physics)
    assert table.plane_z == pytest.approx(0.40)
    assert np.allclose(table.slots["left"][:2], [0.40, 0.12]) and np.allclose(table.slots["right"][:2], [0.40, -0.12])
    assert {o.symbol: o.shape for o in table.objects} == {"B": "sphere", "c": "box", "b": "sphere"}
    assert {o.symbol: o.half_height for o in table.objects} == pytest.approx({"B": 0.045, "c": 0.025, "b": 0.02})
    assert table.surface_rgb == pytest.approx((0.16, 0.42, 0.28))
    assert table.table_thickness == pytest.approx(0.04)
    assert len(table.table_rgbs) >= 3
    # The drawing: every visible box of the table (top, four legs, rails, felt panels), and the top's
    # bounds are the footprint the description gives.
    assert len(table.parts) >= 10
    top = max(table.parts, key=lambda p: np.prod(p.half_size[:2]))
    corners = top.corners()
    assert np.allclose(corners[:, :2].min(axis=0), table.table_xy_min) and np.allclose(corners[:, :2].max(axis=0), table.table_xy_max)
    assert sum(1 for p in table.parts if p.half_size[2] > 0.1) == 4  # the legs
    assert (0.95, 0.45, 0.1) in table.robot_rgbs and table.surface_rgb not in table.robot_rgbs


def test_unknown_camera_names_the_scene_cameras(scene):
    with pytest.raises(ValueError, match="unknown camera 'nowhere'; the scene's cameras are: front"):
        camera_calibration(scene.physics, "nowhere")
    assert set(camera_names(scene.physics)) >= {"front", "top", "side", "behind"}


@pytest.mark.render
@pytest.mark.parametrize("camera", ["front", "top", "side"])
def test_projection_matches_mujocos_segmentation(scene, camera):
    """Object centres project within a pixel of where MuJoCo draws them (intrinsics from fovy
    and size, extrinsics from the pose, MuJoCo's -z / +y camera axes turned into OpenCV's)."""
    import mujoco

    import lor_sim.render.camera  # noqa: F401  (GL backend first)

    scene.arrange("(B, b)")
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    calibration = camera_calibration(scene.physics, camera, 640, 480)
    renderer = mujoco.Renderer(model, 480, 640)
    try:
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, camera=camera)
        seg = renderer.render()
    finally:
        renderer.close()
    for body in ("large_ball_0", "small_ball_1"):
        geom = model.body(body).geomadr[0]
        ys, xs = np.nonzero((seg[..., 0] == geom) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM))
        projected = calibration.project(scene.physics.named.data.xpos[body])[0]
        assert np.hypot(xs.mean() - projected[0], ys.mean() - projected[1]) < 1.0
