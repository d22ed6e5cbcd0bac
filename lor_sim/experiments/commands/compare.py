"""``lor-sim compare`` and ``lor-sim demo --compare``: Table 4 computed, written and filmed."""

from __future__ import annotations

import time
from pathlib import Path

from lor_sim.experiments.reports.table4 import finding, table4_markdown
from lor_sim.experiments.tables import table4
from lor_sim.io import atomic_write_json, check_writable, prepare_folder
from lor_sim.lor.registry import METHODS

DEMO_EXPERTS = ("optimal-right-first",)
"""The demonstrator of ``demo --compare``: its style differs from the lowest-index ties
that an emulator falls back on, so what each class copies shows on screen."""
DEMO_METHODS = tuple(m.id for m in METHODS if m.task == "unknown")
"""Emulation, true imitation with a state reward, and with a state-action reward."""


def compare(*, video: str | None = None, tile_width: int = 320, tile_height: int = 240, camera: str = "front",
            progress: bool = True, **settings) -> dict:
    """Table 4 (:func:`lor_sim.experiments.tables.table4.compare` with ``settings``), with its
    ``finding`` and ``markdown`` and, with ``video``, the grid video's report
    (:func:`lor_sim.experiments.episodes.grid.grid_video`: tiles of ``tile_width`` x
    ``tile_height`` from ``camera``)."""
    if video is not None:
        if not str(video).lower().endswith(".mp4"):
            raise ValueError(f"video path must end in .mp4, got {str(video)!r}")
        check_writable(video)
    t0 = time.perf_counter()
    data = table4.compare(progress=progress, **settings)
    data["finding"] = finding(data)
    data["markdown"] = table4_markdown(data)
    if video is not None:
        from lor_sim.experiments.episodes.grid import grid_video

        data["video"] = grid_video(video, data, seed=data["seed"], width=tile_width, height=tile_height,
                                   camera=camera, progress=progress)
    data["wall_s"] = time.perf_counter() - t0
    return data


def compare_demo(*, out: str = "renders", seed: int = 0, width: int = 320, height: int = 240,
                 camera: str = "front", progress: bool = True) -> dict:
    """``lor-sim demo --compare``: the default comparison on the robot, with its grid video.

    The demonstrator (:data:`DEMO_EXPERTS`) demonstrates on the robot, the methods of
    :data:`DEMO_METHODS` learn from it, Table 4 is measured on the robot (one run, 10
    held-out games) and the grid video ``OUT/compare.mp4`` shows the demonstrator and
    the learners on the tie states side by side; the result goes to ``OUT/compare.json``.
    """
    folder = Path(out)
    prepare_folder(folder)
    video, report = folder / "compare.mp4", folder / "compare.json"
    for path in (video, report):
        check_writable(path)
    data = compare(experts=DEMO_EXPERTS, methods=DEMO_METHODS, world="physics", seed=seed, seeds=1,
                   held_out=10, video=str(video), tile_width=width, tile_height=height, camera=camera,
                   progress=progress)
    data["report"] = str(report)
    atomic_write_json(report, data)
    return data
