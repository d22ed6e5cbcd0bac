"""VideoWriter: real H.264 MP4 files, decoded back; atomic on failure and on SIGKILL."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import textwrap
import time
from fractions import Fraction

import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np
import pytest

from lor_sim.io import leftover_temp_files
from lor_sim.render.video import VideoWriter, frame_stride, playback_fps, write_video


def _frames(n: int, height: int = 480, width: int = 640) -> list[np.ndarray]:
    """Frames that differ from each other: a bright square moving over a gradient."""
    frames = []
    base = np.zeros((height, width, 3), np.uint8)
    base[..., 0] = np.linspace(0, 255, width, dtype=np.uint8)[None, :]
    base[..., 2] = np.linspace(0, 255, height, dtype=np.uint8)[:, None]
    for i in range(n):
        frame = base.copy()
        x = 20 + 15 * i
        frame[100:180, x : x + 80] = (255, 255, 255)
        frames.append(frame)
    return frames


def _probe(path) -> str:
    """ffmpeg's description of the file's streams (its stderr for ``-i``)."""
    result = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
        capture_output=True, text=True, timeout=30,
    )  # fmt: skip
    return result.stderr


def _decode(path) -> tuple[list[np.ndarray], dict]:
    with imageio.get_reader(path, format="FFMPEG") as reader:
        meta = reader.get_meta_data()
        frames = [frame for frame in reader]
    return frames, meta


def _only_file_is(folder, name) -> None:
    assert sorted(p.name for p in folder.iterdir()) == [name]


@pytest.mark.parametrize("fps", [25, 10])
def test_round_trip_has_the_frames_size_fps_and_codec(tmp_path, fps):
    path = tmp_path / "demo.mp4"
    frames = _frames(12)
    with VideoWriter(path, fps=fps) as video:
        for frame in frames:
            video.append(frame)
    assert video.frames_written == 12
    _only_file_is(tmp_path, "demo.mp4")
    decoded, meta = _decode(path)
    assert len(decoded) == 12
    assert meta["size"] == (640, 480)
    assert meta["fps"] == pytest.approx(fps)
    assert meta["codec"] == "h264"
    stream = _probe(path)
    assert re.search(r"Video: h264 .*yuv420p", stream), stream
    # The pictures survive encoding: each decoded frame is closest to its own source.
    for i, image in enumerate(decoded):
        errors = [np.abs(image.astype(int) - src).mean() for src in frames]
        assert int(np.argmin(errors)) == i and errors[i] < 4


def test_fractional_real_time_rate_is_kept(tmp_path):
    control_dt = 0.01
    stride = frame_stride(control_dt, fps=30)
    fps = playback_fps(control_dt, stride)
    assert (stride, fps) == (3, Fraction(100, 3))
    path = write_video(tmp_path / "rt.mp4", _frames(10), fps)
    decoded, meta = _decode(path)
    assert len(decoded) == 10
    assert meta["fps"] == pytest.approx(100 / 3, rel=1e-3)
    assert meta["duration"] == pytest.approx(10 * 3 * control_dt, abs=0.05)


def test_odd_sizes_are_padded_to_even(tmp_path):
    path = write_video(tmp_path / "odd.mp4", _frames(4, 481, 641), fps=20)
    decoded, meta = _decode(path)
    assert meta["size"] == (642, 482) and len(decoded) == 4


def test_frame_checks(tmp_path):
    with VideoWriter(tmp_path / "bad.mp4", fps=10) as video:
        with pytest.raises(ValueError, match="uint8"):
            video.append(np.zeros((480, 640, 3), np.float64))
        with pytest.raises(ValueError, match=r"\(height, width, 3\)"):
            video.append(np.zeros((480, 640, 4), np.uint8))
        video.append(_frames(1)[0])
        with pytest.raises(ValueError, match="640x480"):
            video.append(np.zeros((240, 320, 3), np.uint8))
    decoded, _ = _decode(tmp_path / "bad.mp4")
    assert len(decoded) == 1
    with pytest.raises(ValueError, match=".mp4"):
        VideoWriter(tmp_path / "x.avi", fps=10)


def test_exception_mid_render_leaves_no_file(tmp_path):
    path = tmp_path / "demo.mp4"
    with pytest.raises(KeyError):
        with VideoWriter(path, fps=25) as video:
            for i, frame in enumerate(_frames(8)):
                video.append(frame)
                if i == 4:
                    raise KeyError("simulated failure")
    assert list(tmp_path.iterdir()) == []


def test_failed_render_keeps_the_previous_video(tmp_path):
    path = tmp_path / "demo.mp4"
    write_video(path, _frames(3), fps=10)
    before = path.read_bytes()
    with pytest.raises(RuntimeError):
        with VideoWriter(path, fps=10) as video:
            video.append(_frames(1)[0])
            raise RuntimeError("simulated failure")
    assert path.read_bytes() == before
    _only_file_is(tmp_path, "demo.mp4")


def test_closing_without_frames_writes_nothing(tmp_path):
    with pytest.raises(RuntimeError, match="no frames"):
        with VideoWriter(tmp_path / "empty.mp4", fps=10):
            pass
    assert list(tmp_path.iterdir()) == []


KILLED_WRITER = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    from lor_sim.render.video import VideoWriter

    frame = np.full((480, 640, 3), 128, np.uint8)
    with VideoWriter(sys.argv[1], fps=25) as video:
        for i in range(10_000):
            frame[:, i % 640] = 255
            video.append(frame)
            if i == 5:
                print("writing", flush=True)
            time.sleep(0.01)
    """
)


def test_sigkill_mid_write_leaves_no_target(tmp_path):
    path = tmp_path / "killed.mp4"
    writer = subprocess.Popen(
        [sys.executable, "-c", KILLED_WRITER, str(path)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert writer.stdout.readline().strip() == "writing"
        assert leftover_temp_files(path), "the writer should be writing a temporary file"
        writer.send_signal(signal.SIGKILL)
        writer.wait(timeout=10)
    finally:
        if writer.poll() is None:
            writer.kill()
    assert writer.returncode == -signal.SIGKILL
    assert not path.exists()
    # What a hard kill may leave: only the writer's temporary file, named to be
    # recognised (hidden, with ".tmp-", same extension).  ffmpeg sees its input
    # close and finishes it; give it a moment, then clean up as a caller would.
    leftovers = leftover_temp_files(path)
    assert all(p.name.startswith(".killed.mp4.tmp-") and p.suffix == ".mp4" for p in leftovers)
    assert {p.name for p in tmp_path.iterdir()} == {p.name for p in leftovers}
    time.sleep(0.5)
    for p in leftovers:
        p.unlink()


def test_frame_stride_and_playback_fps():
    assert frame_stride(0.04, 25) == 1
    assert frame_stride(0.002, 25) == 20
    assert playback_fps(0.002, 20) == 25
    assert frame_stride(0.1, 30) == 1  # never 0: slow control plays at 10 fps
    assert playback_fps(0.1, 1) == 10
    with pytest.raises(ValueError, match="control_dt"):
        frame_stride(0.0, 30)


def test_ffmpeg_failure_is_reported_and_leaves_no_file(tmp_path):
    with pytest.raises(RuntimeError, match="ffmpeg") as err:
        with VideoWriter(tmp_path / "bad.mp4", fps=10, preset="no-such-preset") as video:
            video.extend(_frames(3))
    assert "preset" in str(err.value).lower()
    assert list(tmp_path.iterdir()) == []
