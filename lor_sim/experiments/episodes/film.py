"""Videos and filmstrips of physics episodes (the paper's Fig. 7).

:class:`FilmObserver` watches :func:`lor_sim.experiments.episodes.play.play`: every
``stride`` control steps it renders the named camera, draws the caption (phase, game and
step, the abstract state, the action, the reward so far) and appends the frame to an
MP4 that plays in real time; for the primitives of one chosen game it also keeps a
labelled frame, taken as the motion reaches its object, for the filmstrip (the restart
action at the empty table gets none).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field


from lor_sim.game.labels import EMPTY_TABLE
from lor_sim.render.filmstrip import primitive_label
from lor_sim.render.overlay import Caption, draw_caption

VIDEO_FPS = 25
"""Target frame rate; the exact real-time rate follows from the control step."""
KEYFRAME_FRACTION = 0.45
"""Where in a primitive's motion its filmstrip frame is taken (the contact phase)."""


@dataclass
class Timings:
    """Wall time spent rendering frames and encoding them, in seconds."""

    render: float = 0.0
    encode: float = 0.0
    frames: int = 0


@dataclass
class FilmObserver:
    """Renders captioned frames into a :class:`lor_sim.render.video.VideoWriter`.

    ``phase`` is ``"demonstration"`` or ``"imitation"``; ``filmstrip_game`` (0-based)
    picks the game whose primitives get a filmstrip tile (``None``: none).
    """

    renderer: object
    writer: object
    stride: int
    phase: str
    motion_steps: dict
    filmstrip_game: int | None = None
    raw: object = None
    """Optional callable given each uncaptioned frame that goes into the video (a camera's view)."""
    timings: Timings = field(default_factory=Timings)
    tiles: list = field(default_factory=list)
    tile_labels: list = field(default_factory=list)
    _count: int = 0
    _caption: Caption | None = None
    _in_primitive: int = 0
    _key_step: int | None = None
    _key_label: str = ""
    _number: int = 0

    def begin(self, game, step, state, action, reward_so_far):
        self._caption = Caption(self.phase, game + 1, step, state, action, reward_so_far)
        self._in_primitive = 0
        self._key_step = None
        if self.filmstrip_game is not None and game == self.filmstrip_game and state != EMPTY_TABLE:
            self._number += 1
            self._key_step = max(1, int(KEYFRAME_FRACTION * self.motion_steps[action]))
            self._key_label = primitive_label(self._number, state, action)

    def control_step(self, physics) -> None:
        self._count += 1
        self._in_primitive += 1
        keyframe = self._in_primitive == self._key_step
        if self._count % self.stride and not keyframe:
            return
        t0 = time.perf_counter()
        frame = self.renderer.render(physics)
        t1 = time.perf_counter()
        self.timings.render += t1 - t0
        if keyframe:
            self.tiles.append(frame)
            self.tile_labels.append(self._key_label)
        if self._count % self.stride == 0:
            if self.raw is not None:
                self.raw(frame)
            self.writer.append(draw_caption(frame, self._caption))
            self.timings.encode += time.perf_counter() - t1
            self.timings.frames += 1

    def end(self, state):
        if self._caption is not None and state is not None:
            c = self._caption
            self._caption = Caption(c.phase, c.game, c.step, state, c.action, c.reward)


def video_stride(control_timestep: float, fps: float = VIDEO_FPS) -> tuple[int, float]:
    """Control steps per frame for about ``fps`` frames per second, and the exact frame
    rate that plays them in real time."""
    from lor_sim.render.video import frame_stride, playback_fps

    stride = frame_stride(control_timestep, fps)
    return stride, float(playback_fps(control_timestep, stride))


__all__ = ["FilmObserver", "Timings", "VIDEO_FPS", "video_stride"]
