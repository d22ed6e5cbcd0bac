"""Reading a video as the watcher sees it: ``(H, W, 3)`` uint8 RGB frames, one at a time.

OpenCV's FFmpeg reader decodes (``cv2.VideoCapture``); its BGR frames are turned into RGB
here, once, at the boundary.  :func:`open_video` checks that the file exists, opens as a
video and yields a first frame, so "not a video" is one clear :class:`VideoError` before
any work is done.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
"""FFmpeg's own log lines (``moov atom not found`` for a file that is not a video) stay quiet: what
went wrong is said once, by :class:`VideoError`.  Read when the first video is opened; a caller who
wants FFmpeg's log sets the variable first."""


class VideoError(ValueError):
    """The file is missing, not a video, or has no frames."""


@dataclasses.dataclass(frozen=True)
class VideoInfo:
    """What the container says about a video (``frames`` is the container's count)."""

    path: str
    width: int
    height: int
    fps: float
    frames: int

    @property
    def duration_s(self) -> float:
        return self.frames / self.fps if self.fps > 0 else 0.0

    def to_dict(self) -> dict:
        return {"path": self.path, "width": self.width, "height": self.height, "fps": self.fps,
                "frames": self.frames, "duration_s": round(self.duration_s, 3)}


def open_video(path: str | os.PathLike) -> VideoInfo:
    """The video's size, rate and frame count; :class:`VideoError` if it cannot be read."""
    path = Path(path)
    if not path.exists():
        raise VideoError(f"{path}: no such file")
    if path.is_dir():
        raise VideoError(f"{path}: is a folder, not a video")
    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            raise VideoError(f"{path}: not a video (OpenCV's FFmpeg reader cannot open it)")
        ok, frame = capture.read()
        if not ok or frame is None:
            raise VideoError(f"{path}: not a video, or a video without frames")
        fps = float(capture.get(cv2.CAP_PROP_FPS) or 0.0)
        count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
        if fps <= 0 or not np.isfinite(fps):
            raise VideoError(f"{path}: the video gives no frame rate")
        return VideoInfo(str(path), int(frame.shape[1]), int(frame.shape[0]), fps, count)
    finally:
        capture.release()


def read_frames(path: str | os.PathLike) -> Iterator[np.ndarray]:
    """Every frame of the video in order, as RGB (call :func:`open_video` first to check it)."""
    capture = cv2.VideoCapture(str(path))
    if not capture.isOpened():
        raise VideoError(f"{path}: not a video (OpenCV's FFmpeg reader cannot open it)")
    try:
        while True:
            ok, frame = capture.read()
            if not ok:
                return
            yield cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)
    finally:
        capture.release()


__all__ = ["VideoError", "VideoInfo", "open_video", "read_frames"]
