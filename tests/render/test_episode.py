"""End to end with real frames: a short episode to a captioned MP4 and a filmstrip."""

from __future__ import annotations

import imageio.v2 as imageio
import numpy as np
import pytest

from lor_sim.render.filmstrip import filmstrip_layout, make_filmstrip, primitive_label, save_png
from lor_sim.render.overlay import Caption, banner_height, draw_caption
from lor_sim.render.video import VideoWriter, frame_stride, playback_fps

pytestmark = pytest.mark.render

CONTROL_DT = 0.02  # 2 physics steps of the tiny scene's 0.01 s per control step
PRIMITIVES = [("(c, b)", "GL"), ("(0, b)", "KR"), ("(0, 0)", None)]


def _episode(model, data, renderer, n_control_steps, stride, fail_at=None):
    """Yield (captioned frame, caption) every ``stride`` control steps."""
    import mujoco

    reward = 0.0
    for step in range(n_control_steps):
        for _ in range(2):
            mujoco.mj_step(model, data)
        if fail_at is not None and step == fail_at:
            raise RuntimeError("simulated controller failure")
        if step % stride:
            continue
        state, action = PRIMITIVES[min(step * len(PRIMITIVES) // n_control_steps, 2)]
        reward += 0.1
        caption = Caption("imitation", 1, step, state, action, reward)
        yield draw_caption(renderer.render(data), caption), caption


def test_short_episode_renders_to_a_real_time_mp4_with_captions(
    camera_module, tiny_model, tiny_data, tmp_path
):
    stride = frame_stride(CONTROL_DT, fps=25)
    fps = playback_fps(CONTROL_DT, stride)
    assert (stride, fps) == (2, 25)
    path = tmp_path / "imitation.mp4"
    kept = []
    with camera_module.OffscreenRenderer(tiny_model, camera="front") as renderer:
        with VideoWriter(path, fps=fps) as video:
            for frame, caption in _episode(tiny_model, tiny_data, renderer, 24, stride):
                video.append(frame)
                kept.append((frame, caption))
    assert [p.name for p in tmp_path.iterdir()] == ["imitation.mp4"]

    with imageio.get_reader(path, format="FFMPEG") as reader:
        meta = reader.get_meta_data()
        decoded = [image for image in reader]  # list(reader) trips on len(reader) == inf
    assert len(decoded) == 12 == len(kept)
    assert meta["size"] == (640, 480) and meta["fps"] == pytest.approx(25)
    assert meta["codec"] == "h264"
    # The captions are in the video: the banner is dark with bright text, and
    # the frames match what was drawn.
    band = banner_height(640)
    for image, (frame, _) in zip(decoded, kept):
        assert np.abs(image.astype(int) - frame).mean() < 4
        assert image[:band].mean() < image[band:].mean()
        assert (image[:band].max(axis=2) > 200).sum() > 300

    # One filmstrip tile per primitive (the first frame of each), Fig. 7 style.
    firsts = {}
    for frame, caption in kept:
        firsts.setdefault((caption.state, caption.action), frame)
    labels = [primitive_label(i + 1, s, a or "-") for i, (s, a) in enumerate(firsts)]
    strip = make_filmstrip(list(firsts.values()), labels, tile_width=320)
    png = save_png(tmp_path / "fig7.png", strip)
    assert png.exists()
    layout = filmstrip_layout(len(PRIMITIVES), (480, 640), tile_width=320)
    assert strip.shape == layout.shape and layout.columns == len(PRIMITIVES)


def test_failed_render_mid_episode_leaves_no_output(camera_module, tiny_model, tiny_data, tmp_path):
    path = tmp_path / "demo.mp4"
    with camera_module.OffscreenRenderer(tiny_model, camera="front") as renderer:
        with pytest.raises(RuntimeError, match="simulated"):
            with VideoWriter(path, fps=25) as video:
                for frame, _ in _episode(tiny_model, tiny_data, renderer, 24, 2, fail_at=9):
                    video.append(frame)
        assert video.frames_written == 5
    assert list(tmp_path.iterdir()) == []
