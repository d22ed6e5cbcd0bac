"""Shared fixtures of the perception tests: one scene, one camera and a few rendered frames and
videos per test session (rendering is what costs).  Tests that render are marked ``render``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import NO_GL  # noqa: F401  (the skip rule lives there)


@pytest.fixture(scope="session")
def view():
    """A scene and what the watcher is given about its ``front`` camera and table."""
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.calibration import camera_calibration, table_description

    scene = RecyclingScene(seed=0)
    return scene, camera_calibration(scene.physics, "front"), table_description(scene.physics)


@pytest.fixture(scope="session")
def camera(view):
    from lor_sim.experiments.episodes.camera import CAMERA_RENDER
    from lor_sim.render.camera import OffscreenRenderer

    scene = view[0]
    renderer = OffscreenRenderer(scene.physics, 640, 480, camera="front", **CAMERA_RENDER)
    yield renderer
    renderer.close()


@pytest.fixture(scope="session")
def state_frames(view, camera):
    """Every state arranged and rendered once, nominal viewing: ``{label: frame}``."""
    from lor_sim.game.labels import STATES

    scene = view[0]
    frames = {}
    for label in STATES:
        scene.arrange(label)
        frames[label] = camera.render(scene.physics)
    return frames


@pytest.fixture(scope="session")
def demo_video(tmp_path_factory):
    """A short physics demonstration and its raw camera video (record-demo --video)."""
    from lor_sim.experiments.episodes.camera import record_camera_demonstration

    folder = tmp_path_factory.mktemp("demo_video")
    video = folder / "demo.mp4"
    demo, info = record_camera_demonstration("suboptimal", "transitions", 5, 6, 0.5, video, progress=False)
    path = folder / "demo.json"
    path.write_text(json.dumps(demo.to_dict()))
    return video, demo, info


def paint_top_rows(frame: np.ndarray, rows: int = 60) -> np.ndarray:
    """The frame with its top rows painted over (where a caption would be)."""
    out = frame.copy()
    out[:rows] = (255, 255, 255)
    return out
