"""OffscreenRenderer: real EGL (or OSMesa) frames of a named camera."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.render


def test_frame_from_named_camera_is_an_rgb_image(camera_module, tiny_model, tiny_data):
    with camera_module.OffscreenRenderer(tiny_model, 640, 480, camera="front") as renderer:
        frame = renderer.render(tiny_data)
    assert frame.shape == (480, 640, 3)
    assert frame.dtype == np.uint8
    assert frame.std() > 5, "frame is (nearly) constant"


def test_frames_are_copies_that_later_renders_leave_alone(camera_module, tiny_model, tiny_data):
    import mujoco

    with camera_module.OffscreenRenderer(tiny_model, camera="front") as renderer:
        first = renderer.render(tiny_data)
        kept = first.copy()
        tiny_data.qpos[:3] = [0.4, -0.3, 0.3]  # move the small ball into view elsewhere
        mujoco.mj_forward(tiny_model, tiny_data)
        second = renderer.render(tiny_data)
    assert np.array_equal(first, kept), "a later render changed a frame already returned"
    assert not np.array_equal(first, second)


def test_cameras_see_different_views(camera_module, tiny_model, tiny_data):
    with camera_module.OffscreenRenderer(tiny_model, camera="front") as front:
        a = front.render(tiny_data)
    with camera_module.OffscreenRenderer(tiny_model, camera="top") as top:
        b = top.render(tiny_data)
    assert np.abs(a.astype(int) - b).mean() > 5


def test_unknown_camera_names_it_and_the_available_ones(camera_module, tiny_model):
    with pytest.raises(ValueError) as err:
        camera_module.OffscreenRenderer(tiny_model, camera="side")
    message = str(err.value)
    assert "'side'" in message and "'front'" in message and "'top'" in message


def test_too_small_frames_are_refused(camera_module, tiny_model):
    with pytest.raises(ValueError, match="640x480"):
        camera_module.OffscreenRenderer(tiny_model, 320, 240)


def test_shadows_on_and_off_both_render_and_differ(camera_module, tiny_model, tiny_data):
    frames = {}
    for shadows in (True, False):
        with camera_module.OffscreenRenderer(tiny_model, shadows=shadows) as renderer:
            frames[shadows] = renderer.render(tiny_data)
        assert frames[shadows].std() > 5
    # Shadows only darken: the shadowed frame is darker somewhere, nowhere much brighter.
    diff = frames[False].astype(int) - frames[True].astype(int)
    assert (diff > 20).sum() > 100


def test_larger_frames_enlarge_the_offscreen_buffer(camera_module, tiny_model, tiny_data):
    assert (tiny_model.vis.global_.offwidth, tiny_model.vis.global_.offheight) == (640, 480)
    with camera_module.OffscreenRenderer(tiny_model, 1024, 768) as renderer:
        frame = renderer.render(tiny_data)
    assert frame.shape == (768, 1024, 3)
    assert tiny_model.vis.global_.offwidth >= 1024 and tiny_model.vis.global_.offheight >= 768


def test_dm_control_physics_is_accepted(camera_module, tiny_xml):
    from dm_control import mujoco as dm_mujoco

    physics = dm_mujoco.Physics.from_xml_string(tiny_xml)
    with camera_module.OffscreenRenderer(physics, camera="front") as renderer:
        frame = renderer.render(physics)
    assert frame.shape == (480, 640, 3) and frame.std() > 5


def test_render_after_close_says_so(camera_module, tiny_model, tiny_data):
    renderer = camera_module.OffscreenRenderer(tiny_model)
    renderer.close()
    renderer.close()
    with pytest.raises(RuntimeError, match="closed"):
        renderer.render(tiny_data)


def _python(code: str, env: dict[str, str]) -> str:
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def test_package_import_leaves_mujoco_unimported_and_camera_picks_egl_first():
    from lor_sim.render.backend import available_backends

    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = _python(
        "import sys, os\n"
        "import lor_sim.render, lor_sim.render.overlay, lor_sim.render.video, "
        "lor_sim.render.filmstrip, lor_sim.io, lor_sim.render.backend\n"
        "print('mujoco' in sys.modules)\n"
        "import lor_sim.render.camera as c\n"
        "print(c.GL_BACKEND, os.environ['MUJOCO_GL'])\n",
        env,
    )
    imported, backend = out.splitlines()
    assert imported == "False"
    expected = available_backends()[0]
    assert backend == f"{expected} {expected}"


def test_mujoco_imported_first_fails_with_advice_not_a_glad_error():
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = _python(
        "import mujoco\n"
        "import lor_sim.render.camera as c\n"
        "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><camera name=\"front\"/>"
        "</worldbody></mujoco>')\n"
        "try:\n"
        "    c.OffscreenRenderer(m)\n"
        "except RuntimeError as err:\n"
        "    print(err)\n",
        env,
    )
    assert "mujoco was imported with MUJOCO_GL=''" in out and "before mujoco" in out


def test_shadow_size_is_set_on_the_model(camera_module, tiny_model, tiny_data):
    with camera_module.OffscreenRenderer(tiny_model, shadow_size=1024) as renderer:
        frame = renderer.render(tiny_data)
    assert tiny_model.vis.quality.shadowsize == 1024 and frame.std() > 5


def test_a_chosen_backend_whose_library_does_not_load_is_named_with_the_ones_that_do(monkeypatch):
    from lor_sim.render import backend

    monkeypatch.setattr(backend, "_loadable", lambda *names: names == ("EGL",))
    with pytest.raises(backend.GLBackendUnavailable) as err:
        backend.require_loadable("osmesa")
    message = str(err.value)
    assert "MUJOCO_GL=osmesa" in message and "libOSMesa" in message and "load here: egl" in message
    backend.require_loadable("egl")  # loads: nothing raised
    backend.require_loadable("glfw")  # not an offscreen library we check: left to MuJoCo
    monkeypatch.setattr(backend, "_loadable", lambda *names: False)
    with pytest.raises(backend.GLBackendUnavailable, match="apt-get install"):
        backend.require_loadable("egl")


def test_demo_with_a_backend_that_does_not_load_is_one_error_line(tmp_path):
    from lor_sim.render.backend import available_backends

    if "osmesa" in available_backends():
        pytest.skip("OSMesa loads here, so MUJOCO_GL=osmesa is a working choice, not an error")
    env = {**os.environ, "MUJOCO_GL": "osmesa"}
    env.pop("PYOPENGL_PLATFORM", None)
    result = subprocess.run([sys.executable, "-m", "lor_sim.cli", "demo", "--games", "1", "--no-progress",
                             "--out", str(tmp_path / "out")], capture_output=True, text=True, env=env, timeout=300)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in result.stderr
    assert "osmesa" in lines[0] and ", ".join(available_backends()) in lines[0]
    assert not (tmp_path / "out").exists()
