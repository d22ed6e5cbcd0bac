"""The comparison video: the demonstrator and each learner on the robot, side by side.

Every tile is its own physics scene (:class:`lor_sim.sim.RecyclingScene`) and plays
the same starts: game ``g`` begins with the scene reseeded from ``SeedSequence([seed,
VIDEO_STREAM, g])`` and ``arrange(start)``, so every tile sees the same objects with
the same jitter.  By default the starts are the non-empty states where optimal
actions tie (:func:`lor_sim.lor.experts.tied_states`): where demonstrators of
different style differ, and so where the behaviour classes part.

Each tile is captioned like ``lor-sim demo``'s video (phase, game and step, state,
action, reward so far; :class:`lor_sim.experiments.episodes.film.FilmObserver`) and labelled
underneath with the method and its behaviour class (:func:`lor_sim.lor.registry.caption_of`);
one row per demonstrator, its own tile first.  Within a game the tiles play in real
time side by side; one that has cleared the table holds its last frame until every
tile has finished the game.  The grid is laid out by the filmstrip code
(:func:`lor_sim.render.filmstrip.make_filmstrip`) and encoded by
:class:`lor_sim.render.video.VideoWriter` (atomic: an error leaves no file).
"""

from __future__ import annotations

import math
import time

import numpy as np

from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, STATES
from lor_sim.lor.experts import expert_policy, tied_states

VIDEO_STREAM = 6
MAX_GAME_STEPS = 10
TILE_MINIMUM = (160, 120)
GRID_FPS = 12.5
"""Frames per second of the grid video (still real time: one frame every other control
period of ``lor-sim demo``'s 25): half the frames to render for several scenes."""
SHADOW_SIZE = 512
"""Shadow map of the tiles (``lor-sim demo`` uses 1024 for its one 640x480 view)."""


def default_starts() -> list[str]:
    """The non-empty states where optimal actions tie: ``(B, B)``, ``(c, c)``, ``(b, c)``."""
    return [STATES[x] for x in tied_states() if x != EMPTY_INDEX]


class _GameOffset:
    """Observer wrapper that numbers the one game :func:`play` plays as game ``offset + 1``."""

    def __init__(self, observer, offset: int):
        self.observer, self.offset = observer, offset

    def begin(self, game, step, state, action, reward_so_far):
        self.observer.begin(game + self.offset, step, state, action, reward_so_far)

    def control_step(self, physics):
        self.observer.control_step(physics)

    def end(self, state):
        self.observer.end(state)


def _tiles(data: dict) -> list[dict]:
    """One tile per demonstrator and per (demonstrator, method): its policy from run 0."""
    tiles = []
    for expert in data["experts"]:
        for row in (r for r in data["rows"] if r["expert"] == expert):
            demonstrator = row["method"] == "demonstrator"
            pi = (expert_policy(expert, suboptimal_prob=data["suboptimal_prob"]) if demonstrator
                  else np.array([ACTIONS.index(a) for a in row["policies"][0]]))  # play takes either
            tiles.append({"expert": expert, "method": row["method"], "caption": row["caption"], "pi": pi,
                          "phase": "demonstration" if demonstrator else "imitation"})
    return tiles


def _play_tile(tile, scene, renderer, stride, start, game, seed) -> tuple[list, dict]:
    """One game of one tile: its captioned frames (the last one after the game) and result."""
    from lor_sim.experiments.episodes.play import play
    from lor_sim.experiments.episodes.film import FilmObserver
    from lor_sim.render.overlay import Caption, draw_caption

    scene.seed(np.random.SeedSequence([seed, VIDEO_STREAM, game]))
    scene.arrange(start)
    frames: list = []
    film = FilmObserver(renderer, frames, stride, tile["phase"], {})
    episode = play(scene, tile["pi"], np.random.default_rng([seed, VIDEO_STREAM, game, 1]), games=1,
                   observers=(_GameOffset(film, game),), max_steps_per_game=MAX_GAME_STEPS)
    result = episode.games[0]
    reward = float(sum(s.r for s in episode.steps))
    t0 = time.perf_counter()
    last = renderer.render(scene.physics)
    film.timings.render += time.perf_counter() - t0
    label = scene.label if scene.label is not None else result["start"]
    frames.append(draw_caption(last, Caption(tile["phase"], game + 1, result["steps"], label, None, reward)))
    return frames, {"start": start, "steps": result["steps"], "cleared": result["cleared"],
                    "actions": [ACTIONS[s.a] for s in episode.steps], "render_s": film.timings.render}


def grid_video(
    path,
    data: dict,
    *,
    seed: int = 0,
    width: int = 320,
    height: int = 240,
    camera: str = "front",
    starts: list[str] | None = None,
    fps: float = GRID_FPS,
    progress: bool = True,
) -> dict:
    """Film the tiles of :func:`lor_sim.experiments.tables.table4.compare`'s result ``data`` (module
    docstring) to the MP4 ``path``; returns what was filmed, per tile and game, and timings."""
    from tqdm import tqdm

    from lor_sim.experiments.episodes.film import video_stride
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.filmstrip import filmstrip_layout, make_filmstrip
    from lor_sim.render.video import VideoWriter
    from lor_sim.sim import RecyclingScene

    t_start = time.perf_counter()
    starts = default_starts() if starts is None else list(starts)
    tiles = _tiles(data)
    columns = len(tiles) // len(data["experts"]) if len(data["experts"]) > 1 else math.ceil(math.sqrt(len(tiles)))
    layout = filmstrip_layout(len(tiles), (height, width), columns, tile_width=width)
    scenes = [RecyclingScene(seed=np.random.SeedSequence([seed, VIDEO_STREAM])) for _ in tiles]
    stride, fps = video_stride(scenes[0].control_timestep, fps)
    renderers = [OffscreenRenderer(s.physics, width, height, camera=camera, shadow_size=SHADOW_SIZE,
                                   minimum=TILE_MINIMUM) for s in scenes]
    labels = [t["caption"] for t in tiles]
    results = [[] for _ in tiles]
    compose_s, frames_out = 0.0, 0
    try:
        with VideoWriter(path, fps) as writer, tqdm(total=len(starts) * len(tiles), desc="comparison video",
                                                     unit="game", disable=not progress) as bar:
            for game, start in enumerate(starts):
                segments = []
                for i, tile in enumerate(tiles):
                    frames, result = _play_tile(tile, scenes[i], renderers[i], stride, start, game, seed)
                    segments.append(frames)
                    results[i].append(result)
                    bar.update()
                t0 = time.perf_counter()
                for k in range(max(len(f) for f in segments)):
                    writer.append(make_filmstrip([f[min(k, len(f) - 1)] for f in segments], labels, columns,
                                                 tile_width=width))
                    frames_out += 1
                compose_s += time.perf_counter() - t0
    finally:
        for renderer in renderers:
            renderer.close()
    render_s = sum(r["render_s"] for tile in results for r in tile)
    return {
        "path": str(path),
        "starts": starts,
        "tiles": [{"expert": t["expert"], "method": t["method"], "caption": t["caption"],
                   "games": [{k: v for k, v in r.items() if k != "render_s"} for r in res]}
                  for t, res in zip(tiles, results)],
        "columns": columns,
        "tile_size": [width, height],
        "size": [int(layout.shape[1]), int(layout.shape[0])],
        "fps": float(fps),
        "frames": frames_out,
        "timings": {"wall_s": time.perf_counter() - t_start, "render_s": render_s,
                    "compose_and_encode_s": compose_s},
    }
