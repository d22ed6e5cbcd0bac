"""The demonstrator as a camera sees it: raw video of physics episodes (no captions, no overlays).

:class:`CameraObserver` watches :func:`lor_sim.experiments.episodes.play.play` like the
captioned :class:`~lor_sim.experiments.episodes.film.FilmObserver`, but hands on the bare frames of
one scene camera every ``stride`` control steps -- what a real camera beside the robot
would record.  Frames are rendered with :data:`CAMERA_RENDER`: shadows on (1024 map), no
multisampling and no reflections, which renders about three times faster on a CPU
rasteriser than the captioned demo video and looks like a plain camera.

:func:`record_camera_demonstration` is ``record-demo --world physics --video``: the expert
plays ``steps`` primitives without a camera, the demonstration is cut after its last visit
to the empty table, and the same seeded game is played again for exactly the kept steps
with the camera on (the physics is deterministic, and the second play is checked against
the first), so the video ends where the demonstration does.  Before the first primitive
the video holds ``LEAD_IN_S`` seconds of the table at rest (the arranged scene is still, so
those frames are one render repeated), which is where a watcher learns what the robot
looks like at home.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

CAMERA_RENDER = {"shadow_size": 1024, "multisamples": 0, "reflections": False}
"""How a perception camera renders (see the module docstring)."""
CAMERA_FPS = 25
"""Frame rate of ``record-demo --video`` (real time at the 20 ms control step: every 2nd)."""
LEAD_IN_S = 0.4
"""Seconds of the table at rest before the first primitive."""
VIDEO_CRF = 23
"""x264 quality of camera videos (ffmpeg's default)."""


@dataclass
class CameraTimings:
    render_s: float = 0.0
    encode_s: float = 0.0
    frames: int = 0


@dataclass
class CameraObserver:
    """Renders the camera every ``stride`` control steps and passes each frame to ``sink``."""

    renderer: object
    sink: Callable[[np.ndarray], None]
    stride: int
    timings: CameraTimings = field(default_factory=CameraTimings)
    _count: int = 0

    def lead_in(self, physics, frames: int) -> None:
        """``frames`` frames of the scene as it is (at rest): one render, repeated."""
        if frames < 1:
            return
        t0 = time.perf_counter()
        frame = self.renderer.render(physics)
        self.timings.render_s += time.perf_counter() - t0
        for _ in range(frames):
            self._emit(frame)

    def _emit(self, frame: np.ndarray) -> None:
        t0 = time.perf_counter()
        self.sink(frame)
        self.timings.encode_s += time.perf_counter() - t0
        self.timings.frames += 1

    def begin(self, *args) -> None:
        pass

    def control_step(self, physics) -> None:
        self._count += 1
        if self._count % self.stride:
            return
        t0 = time.perf_counter()
        frame = self.renderer.render(physics)
        self.timings.render_s += time.perf_counter() - t0
        self._emit(frame)

    def end(self, state) -> None:
        pass


def lead_in_frames(fps: float) -> int:
    return max(2, int(round(LEAD_IN_S * fps)))


def _same_steps(a, b) -> bool:
    return all(np.array_equal(u, v) for u, v in zip(a.transitions(), b.transitions()))


def record_camera_demonstration(expert: str, kind: str, seed: int, steps: int, suboptimal_prob: float, video,
                                camera: str = "front", width: int = 640, height: int = 480,
                                fps: float = CAMERA_FPS, crf: int = VIDEO_CRF, progress: bool = True,
                                world=None):
    """A physics demonstration and its raw camera video (module docstring); ``(demo, video_info)``.

    ``world`` (a physics :class:`~lor_sim.experiments.core.world.WorldSpec`, default the nominal
    robot) as for :func:`lor_sim.experiments.episodes.record.record_physics_demonstration`; the
    demonstration records it."""
    from tqdm import tqdm

    from lor_sim.experiments.episodes.play import episode_demonstration, play
    from lor_sim.experiments.episodes.record import ProgressObserver
    from lor_sim.lor.experts import expert_policy
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.experiments.episodes.film import video_stride
    from lor_sim.render.video import VideoWriter
    from lor_sim.experiments.core.world import WorldSpec

    world = WorldSpec("physics") if world is None else world
    policy = expert_policy(expert, suboptimal_prob=suboptimal_prob, task=world.table_game)

    def new_scene():
        return world.scene(np.random.SeedSequence([seed, 0]))

    first = play(new_scene(), policy, np.random.default_rng([seed, 1]), steps=steps)
    extra = {"suboptimal_prob": suboptimal_prob} if expert == "suboptimal" else {}
    extra.update({"jitter_m": world.placement_jitter, "randomize": world.randomize})
    demo = episode_demonstration(first, kind, expert, seed, dict(extra))
    kept = _raw_steps(first, len(demo) if kind != "states" else len(demo) - 1)
    scene = new_scene()
    stride, exact_fps = video_stride(scene.control_timestep, fps)
    with tqdm(total=kept, desc="filming", unit="primitive", disable=not progress) as bar, OffscreenRenderer(
        scene.physics, width, height, camera=camera, **CAMERA_RENDER
    ) as renderer, VideoWriter(video, exact_fps, crf=crf) as writer:
        observer = CameraObserver(renderer, writer.append, stride)
        observer.lead_in(scene.physics, lead_in_frames(exact_fps))
        second = play(scene, policy, np.random.default_rng([seed, 1]), steps=kept,
                      observers=(observer, ProgressObserver(bar)))
        if not _same_steps(_cut(first, kept), second):
            raise RuntimeError("the filmed replay of the demonstration diverged from the first play; "
                               "the physics is not deterministic on this machine")
    if first.faults:
        demo.extra["faults"] = first.faults
    info = {"path": str(video), "camera": camera, "size": [width, height], "fps": exact_fps,
            "frames": observer.timings.frames, "duration_s": observer.timings.frames / exact_fps,
            "render_s": observer.timings.render_s, "encode_s": observer.timings.encode_s, "crf": crf}
    demo.extra["video"] = {k: info[k] for k in ("path", "camera", "size", "fps", "frames")}
    return demo, info


def _raw_steps(episode, good: int) -> int:
    """How many primitives of ``episode`` (faulted ones included) hold its first ``good``
    fault-free ones."""
    count = 0
    for i, step in enumerate(episode.steps):
        count += step.fault is None
        if count == good:
            return i + 1
    return len(episode.steps)


def _cut(episode, n: int):
    from lor_sim.experiments.episodes.play import PhysicsEpisode

    return PhysicsEpisode(steps=episode.steps[:n], faults=episode.faults, game=episode.game)


__all__ = ["CAMERA_FPS", "CAMERA_RENDER", "CameraObserver", "lead_in_frames",
           "record_camera_demonstration"]
