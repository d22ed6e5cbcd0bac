"""MP4 writer: H.264, yuv420p, real-time playback, written atomically.

Frames go to the ffmpeg executable that imageio-ffmpeg ships
(``imageio_ffmpeg.get_ffmpeg_exe()``) through a pipe, as raw RGB, and are
encoded with libx264 into ``yuv420p`` (the pixel format every player reads) in a
temporary file beside the target (see :mod:`lor_sim.io`).  Only a
successful :meth:`VideoWriter.close` renames it over the target; an exception
inside the ``with`` block, an ffmpeg failure or a writer closed without frames
removes it and leaves the target as it was.

Real time: a simulation with control period ``control_dt`` seconds that keeps
every ``stride``-th control step plays back in real time when the video's rate
is ``1 / (stride * control_dt)`` frames per second::

    stride = frame_stride(control_dt, fps=30)
    with VideoWriter(path, fps=playback_fps(control_dt, stride)) as video:
        for step in range(n_steps):
            ...
            if step % stride == 0:
                video.append(renderer.render(data))
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from collections.abc import Iterable
from fractions import Fraction
from pathlib import Path
from types import TracebackType
from typing import IO

import imageio_ffmpeg
import numpy as np

from lor_sim.io import commit, discard, make_temp_path
from lor_sim.render.overlay import require_rgb


def frame_stride(control_dt: float, fps: float) -> int:
    """How many control steps of ``control_dt`` seconds one frame at about ``fps`` spans.

    At least 1; the exact rate to encode is then :func:`playback_fps`.
    """
    if control_dt <= 0 or fps <= 0:
        raise ValueError(f"control_dt ({control_dt}) and fps ({fps}) must be positive")
    return max(1, round(1.0 / (control_dt * fps)))


def playback_fps(control_dt: float, stride: int) -> Fraction:
    """The frame rate at which frames taken every ``stride`` control steps play in real time."""
    if control_dt <= 0 or stride < 1:
        raise ValueError(f"control_dt ({control_dt}) must be positive and stride ({stride}) >= 1")
    period = Fraction(control_dt).limit_denominator(1_000_000) * stride
    return (1 / period).limit_denominator(1001)


def _even(n: int) -> int:
    return n + (n % 2)


class VideoWriter:
    """Writes RGB frames to an H.264/yuv420p MP4 at ``fps``; a context manager.

    Args:
        path: target ``.mp4`` file; its folder must exist.
        fps: frames per second (float or ``Fraction``), see :func:`playback_fps`.
        crf: x264 constant rate factor (0 lossless .. 51 worst; 18 looks clean).
        preset: x264 speed preset (``ultrafast`` .. ``veryslow``).
        timeout_s: how long :meth:`close` waits for ffmpeg to finish.

    Frames are ``(height, width, 3)`` uint8 RGB arrays, all of the size of the
    first.  yuv420p needs even sizes: an odd width or height is padded by
    repeating the last column or row, so the video is at most one pixel larger.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        fps: float | Fraction,
        *,
        crf: int = 18,
        preset: str = "veryfast",
        timeout_s: float = 120.0,
    ) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() != ".mp4":
            raise ValueError(f"video path must end in .mp4, got {str(self.path)!r}")
        if not self.path.parent.is_dir():
            raise FileNotFoundError(
                f"folder {str(self.path.parent)!r} for video {str(self.path)!r} does not exist"
            )
        if fps <= 0:
            raise ValueError(f"fps must be positive, got {fps}")
        if not 0 <= crf <= 51:
            raise ValueError(f"crf must be in 0..51, got {crf}")
        self.fps = Fraction(fps).limit_denominator(1001)
        self.crf = int(crf)
        self.preset = preset
        self.timeout_s = timeout_s
        self.frames_written = 0
        self.frame_size: tuple[int, int] | None = None
        """(height, width) of the input frames, set by the first frame."""
        self._temp: Path | None = None
        self._process: subprocess.Popen[bytes] | None = None
        self._log: IO[bytes] | None = None
        self._closed = False

    # -- frames -----------------------------------------------------------------

    def _check(self, frame: np.ndarray) -> np.ndarray:
        require_rgb(frame, f"frame {self.frames_written}")
        if self.frame_size is not None and frame.shape[:2] != self.frame_size:
            raise ValueError(
                f"frame {self.frames_written} is {frame.shape[1]}x{frame.shape[0]}, but the video "
                f"is {self.frame_size[1]}x{self.frame_size[0]} (width x height)"
            )
        height, width = frame.shape[:2]
        if self.frame_size is None:
            self.frame_size = (height, width)
        if height % 2 or width % 2:
            frame = np.pad(frame, ((0, height % 2), (0, width % 2), (0, 0)), mode="edge")
        return np.ascontiguousarray(frame)

    def _start(self, height: int, width: int) -> None:
        self._temp = make_temp_path(self.path)
        self._log = tempfile.TemporaryFile()
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(),
            "-hide_banner", "-nostdin", "-loglevel", "error", "-y",
            "-f", "rawvideo", "-pix_fmt", "rgb24",
            "-s", f"{_even(width)}x{_even(height)}",
            "-framerate", str(self.fps),
            "-i", "pipe:0",
            "-an", "-c:v", "libx264", "-preset", self.preset, "-crf", str(self.crf),
            "-pix_fmt", "yuv420p", "-movflags", "+faststart",
            str(self._temp),
        ]  # fmt: skip
        # A session of its own: Ctrl-C reaches Python (which aborts) and not ffmpeg.
        self._process = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._log,
            start_new_session=True,
        )  # fmt: skip

    def _ffmpeg_log(self) -> str:
        if self._log is None:
            return ""
        self._log.seek(0)
        return self._log.read().decode("utf-8", "replace").strip()

    def append(self, frame: np.ndarray) -> None:
        """Encode one frame."""
        if self._closed:
            raise RuntimeError(f"video {str(self.path)!r} is already closed")
        frame = self._check(frame)
        if self._process is None:
            self._start(*frame.shape[:2])
        assert self._process.stdin is not None
        try:
            self._process.stdin.write(memoryview(frame).cast("B"))
        except (BrokenPipeError, OSError) as err:
            self._process.wait()
            log = self._ffmpeg_log()
            self.abort()
            raise RuntimeError(
                f"ffmpeg stopped while writing frame {self.frames_written} of {str(self.path)!r} "
                f"(exit {self._process.returncode}): {log or err}"
            ) from err
        self.frames_written += 1

    def extend(self, frames: Iterable[np.ndarray]) -> None:
        """Encode each of ``frames``."""
        for frame in frames:
            self.append(frame)

    # -- lifecycle ---------------------------------------------------------------

    def close(self) -> Path:
        """Finish the file and rename it over the target; return the target path.

        Raises ``RuntimeError`` (leaving the target untouched and no temporary
        file) if no frame was written or ffmpeg failed.
        """
        if self._closed:
            return self.path
        if self._process is None or self.frames_written == 0:
            self.abort()
            raise RuntimeError(f"no frames were written; {str(self.path)!r} was not created")
        assert self._process.stdin is not None and self._temp is not None
        try:
            self._process.stdin.close()
            returncode = self._process.wait(timeout=self.timeout_s)
        except BaseException:
            self.abort()
            raise
        if returncode != 0:
            log = self._ffmpeg_log()
            self.abort()
            raise RuntimeError(
                f"ffmpeg failed (exit {returncode}) writing {str(self.path)!r}: {log}"
            )
        temp = self._temp
        self._release()
        commit(temp, self.path)
        return self.path

    def abort(self) -> None:
        """Stop ffmpeg and remove the temporary file; the target is left as it was."""
        if self._process is not None and self._process.poll() is None:
            self._process.kill()
            self._process.wait()
        if self._temp is not None:
            discard(self._temp)
        self._release()

    def _release(self) -> None:
        if self._process is not None and self._process.stdin is not None:
            try:
                self._process.stdin.close()
            except OSError:
                pass
        if self._log is not None:
            self._log.close()
        self._log = None
        self._temp = None
        self._closed = True

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def __del__(self) -> None:
        # A writer dropped without close() must not leave ffmpeg or a temp file behind.
        if not getattr(self, "_closed", True):
            self.abort()


def write_video(
    path: str | os.PathLike[str],
    frames: Iterable[np.ndarray],
    fps: float | Fraction,
    **options: object,
) -> Path:
    """Write ``frames`` to ``path`` as one MP4 (options as for :class:`VideoWriter`)."""
    with VideoWriter(path, fps, **options) as video:  # type: ignore[arg-type]
        video.extend(frames)
    return video.path
