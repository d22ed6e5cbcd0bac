"""The comparison grid video, rendered for real (EGL on the CPU): one physics scene per
tile, the same starts and seeds, each tile captioned with its method and behaviour."""

import imageio.v3 as iio
import numpy as np
import pytest

from lor_sim.experiments.commands.compare import compare
from lor_sim.experiments.episodes.grid import default_starts, grid_video
from lor_sim.render.filmstrip import filmstrip_layout

pytestmark = pytest.mark.render

TILE = (160, 120)


@pytest.fixture(scope="module")
def filmed(tmp_path_factory):
    data = compare(experts=["optimal-right-first"], methods=["4.2.1", "4.2.2:state-action"], seeds=1, held_out=3,
                   workers=1, progress=False)
    path = tmp_path_factory.mktemp("video") / "grid.mp4"
    report = grid_video(path, data, seed=0, width=TILE[0], height=TILE[1], starts=["(B, B)"], progress=False)
    return data, report, path


def test_default_starts_are_the_non_empty_ties():
    assert default_starts() == ["(B, B)", "(c, c)", "(b, c)"]


def test_each_tile_plays_its_policy_on_the_robot(filmed):
    _, report, _ = filmed
    games = {t["method"]: t["games"][0] for t in report["tiles"]}
    assert {m: g["actions"] for m, g in games.items()} == {
        "demonstrator": ["TR"], "4.2.1": ["TL"], "4.2.2:state-action": ["TR"]}
    assert all(g["cleared"] and g["start"] == "(B, B)" for g in games.values())
    captions = [t["caption"] for t in report["tiles"]]
    assert captions == ["demonstrator: optimal-right-first", "4.2.1: emulation",
                        "4.2.2 r(x, a): true imitation at the action level"]


def test_the_video_is_the_grid_the_report_describes(filmed):
    _, report, path = filmed
    frames = list(iio.imiter(path))
    assert len(frames) == report["frames"] > 10
    layout = filmstrip_layout(3, (TILE[1], TILE[0]), report["columns"], tile_width=TILE[0])
    height, width = layout.shape[:2]
    assert frames[0].shape == (height + height % 2, width + width % 2, 3) and report["size"] == [width, height]
    assert abs(iio.immeta(path)["fps"] - report["fps"]) < 1e-6
    assert not list(path.parent.glob(".*tmp*"))


def test_same_seed_same_scene_in_every_tile(filmed):
    """Two tiles with the same policy, each on its own scene, film the same pixels (the
    scenes are reseeded alike for the game); below the caption they are identical."""
    from lor_sim.experiments.episodes.grid import SHADOW_SIZE, TILE_MINIMUM, VIDEO_STREAM, _play_tile, _tiles
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.overlay import banner_height
    from lor_sim.sim import RecyclingScene

    data, _, _ = filmed
    tiles = _tiles(data)
    films = []
    for i in (0, 2):  # the demonstrator and 4.2.2 r(x, a): both touch right in (B, B)
        scene = RecyclingScene(seed=np.random.SeedSequence([0, VIDEO_STREAM]))
        with OffscreenRenderer(scene.physics, *TILE, shadow_size=SHADOW_SIZE, minimum=TILE_MINIMUM) as renderer:
            frames, _ = _play_tile(tiles[i], scene, renderer, 4, "(B, B)", 0, 0)
        films.append(np.array(frames)[:, banner_height(TILE[0]):])
    np.testing.assert_array_equal(films[0], films[1])


def test_the_emulator_tile_parts_from_the_demonstrator_while_it_moves(filmed):
    """In the video the emulator touches the other ball: its tile differs from the
    demonstrator's far more than the demonstrator's twin (4.2.2 r(x, a)) does, whose
    difference is the codec's alone."""
    _, report, path = filmed
    layout = filmstrip_layout(3, (TILE[1], TILE[0]), report["columns"], tile_width=TILE[0])
    frames = list(iio.imiter(path))

    def tile(frame, i, top=40):
        y, x = layout.frame_origin(i)
        return frame[y + top:y + TILE[1], x:x + TILE[0]].astype(float)

    twin = max(np.abs(tile(f, 0) - tile(f, 2)).mean() for f in frames)
    emulator = max(np.abs(tile(f, 0) - tile(f, 1)).mean() for f in frames)
    assert emulator > twin + 4.0
    # Labels under the tiles: dark text on the white strip.
    y, x = layout.frame_origin(1)
    strip = frames[0][y + layout.frame_height:y + layout.cell_height, x:x + TILE[0]]
    assert strip.min() < 100 and np.median(strip) > 200


def test_a_tile_below_the_minimum_is_refused(filmed, tmp_path):
    data, _, _ = filmed
    with pytest.raises(ValueError, match="below the minimum 160x120"):
        grid_video(tmp_path / "small.mp4", data, width=80, height=60, starts=["(B, B)"], progress=False)
    assert not list(tmp_path.iterdir())
