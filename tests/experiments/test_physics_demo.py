"""The physics demonstration / imitation pipeline, rendered for real (EGL on the CPU)."""

import json
import subprocess

import imageio.v3 as iio
import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.api import demo as run_demo
from lor_sim.experiments.commands.demo import expert_steps_to_clear
from lor_sim.game import STATES, state_index
from lor_sim.lor.demonstration import load_demonstration

pytestmark = pytest.mark.render


def demo_args(tmp_path, **over):
    args = dict(out=str(tmp_path), method="4.2.1", expert="optimal", games=1, seed=0, width=640,
                height=480, camera="front", progress=False)
    args.update(over)
    return args


def ffprobe(path):
    from imageio_ffmpeg import get_ffmpeg_exe

    result = subprocess.run([get_ffmpeg_exe(), "-hide_banner", "-i", str(path)], capture_output=True, text=True)
    return result.stderr


@pytest.mark.slow  # films a whole demo / a randomised replay: CI's slow run
def test_demo_writes_video_filmstrip_and_report(tmp_path):
    report = run_demo(**demo_args(tmp_path))
    data = json.loads((tmp_path / "demo.json").read_text())
    assert data["method"] == "4.2.1" and data["world"] == "physics"
    assert set(data["learnt_policy"]) == set(STATES) and data["learnt_policy_optimal"]
    assert {g["phase"] for g in data["games"]} == {"demonstration", "imitation"}
    for game in data["games"]:
        assert game["cleared"] and game["steps"] == game["expert_steps"]
    # The MP4: H.264 yuv420p at the real-time rate with the frames the report counts.
    frames = list(iio.imiter(tmp_path / "demo.mp4"))
    assert len(frames) == report["timings"]["frames"] > 0
    assert frames[0].shape == (480, 640, 3)
    meta = iio.immeta(tmp_path / "demo.mp4")
    assert abs(meta["fps"] - report["video_fps"]) < 1e-6
    probe = ffprobe(tmp_path / "demo.mp4")
    assert "h264" in probe and "yuv420p" in probe
    # Overlays: the caption banner at the top is darker than the scene under it.
    banner, scene = frames[5][:30].mean(), frames[5][60:200].mean()
    assert banner < scene - 20
    # The filmstrip: one tile per primitive of the first imitated game (restart excluded).
    strip = iio.imread(tmp_path / "demo_filmstrip.png")
    first = [g for g in data["games"] if g["phase"] == "imitation"][0]
    tile_w = 320 + 8
    columns = min(4, first["steps"])
    assert abs(strip.shape[1] - (columns * tile_w + 8)) <= 8
    assert not list(tmp_path.glob(".*tmp*"))  # no temp file left behind


def test_failed_demo_leaves_no_partial_output(tmp_path, monkeypatch):
    import lor_sim.experiments.commands.demo as demo_module

    def boom(*args, **kwargs):
        raise RuntimeError("learner crashed")

    monkeypatch.setattr(demo_module, "learn_policy", boom)
    with pytest.raises(RuntimeError, match="learner crashed"):
        run_demo(**demo_args(tmp_path))
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_physics_demonstration_file_feeds_every_learner(tmp_path):
    demo = tmp_path / "physics_demo.json"
    trajectory = tmp_path / "trajectory.npz"
    assert main(["record-demo", "--world", "physics", "--expert", "suboptimal", "--kind", "transition-rewards",
                 "--seed", "2", "--steps", "8", "--out", str(demo), "--trajectory", str(trajectory)]) == 0
    loaded = load_demonstration(demo)
    assert loaded.world == "physics" and loaded.y[-1] == state_index("(0, 0)")
    for method in ("4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1", "4.2.2"):
        out = tmp_path / f"{method}.json"
        args = ["learn", "--method", method, "--demo", str(demo), "--json", str(out)]
        if method == "4.2.2":
            args += ["--chain-steps", "2000"]
        assert main(args) == 0, method
    # The recording replays to the same discrete states, bit for bit.
    from lor_sim.experiments.episodes.replay import replay

    result = replay(trajectory)
    assert result.diverged_at is None and result.max_state_error == 0.0
    with np.load(trajectory, allow_pickle=False) as data:
        recorded = [STATES[i] for i in data["primitive_next_state"]]
        assert str(data["format"]) == "lor-trajectory" and len(str(data["model_sha256"])) == 64
    assert result.states == recorded


def test_replay_renders_a_recording(tmp_path):
    trajectory = tmp_path / "t.npz"
    assert main(["record-demo", "--world", "physics", "--seed", "1", "--steps", "2",
                 "--out", str(tmp_path / "d.json"), "--trajectory", str(trajectory)]) == 0
    video = tmp_path / "replay.mp4"
    assert main(["replay", str(trajectory), "--out", str(video)]) == 0
    with np.load(trajectory, allow_pickle=False) as data:
        steps = len(data["actions"])
    assert len(list(iio.imiter(video))) == steps // 2  # one frame every 2 control steps: 25 fps real time


def test_a_randomised_jittered_recording_replays_bit_for_bit(tmp_path):
    """Every game of the recording has its own masses, frictions, sizes and gains; replay applies
    each where its game began and reproduces every recorded state exactly."""
    from lor_sim.experiments.episodes.replay import replay
    from lor_sim.recording import load_trajectory

    trajectory, demo = tmp_path / "t.npz", tmp_path / "d.json"
    assert main(["record-demo", "--world", "physics", "--seed", "2", "--steps", "12", "--jitter", "0.02",
                 "--randomize", "--out", str(demo), "--trajectory", str(trajectory), "--no-progress"]) == 0
    loaded = load_trajectory(trajectory)
    assert loaded.meta["version"] == 2 and len(loaded.variations) >= 3
    assert loaded.variations[0][0] == 0 and all(t in set(loaded.jumps.tolist()) for t, _ in loaded.variations[1:])
    sizes = {tuple(v["size"]) for _, v in loaded.variations}
    assert len(sizes) == len(loaded.variations) and (1.0,) * 6 not in sizes
    result = replay(trajectory)
    assert result.diverged_at is None and result.max_state_error == 0.0
    data = json.loads(demo.read_text())
    assert data["jitter_m"] == 0.02 and data["randomize"] is True
    assert loaded.viewing is not None and loaded.viewing["cameras"]  # the scene's look goes with it


@pytest.mark.slow  # films a whole demo / a randomised replay: CI's slow run
def test_replay_films_a_randomised_recording_in_its_own_viewing_conditions(tmp_path):
    """The recorded viewing conditions (lights, the camera moved) are the ones replay renders in:
    its first frame is the recording scene's, not the nominal scene's."""
    from lor_sim.experiments.episodes.replay import replay
    from lor_sim.recording import load_trajectory
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.appearance import ViewingConditions

    trajectory = tmp_path / "t.npz"
    assert main(["record-demo", "--world", "physics", "--seed", "4", "--steps", "1", "--randomize",
                 "--out", str(tmp_path / "d.json"), "--trajectory", str(trajectory), "--no-progress"]) == 0
    viewing = ViewingConditions.from_dict(load_trajectory(trajectory).viewing)
    video = tmp_path / "replay.mp4"
    replay(trajectory, video=video)
    first = next(iter(iio.imiter(video))).astype(float)
    scene = RecyclingScene(seed=0)
    scene.set_state(load_trajectory(trajectory).observations[0])
    frames = {}
    for name, look in (("recorded", viewing), ("nominal", ViewingConditions())):
        scene.set_viewing(look)
        with OffscreenRenderer(scene.physics, 640, 480, camera="front") as renderer:
            frames[name] = renderer.render(scene.physics).astype(float)
    error = {k: float(np.mean(np.abs(f - first))) for k, f in frames.items()}
    assert error["recorded"] < 0.5 * error["nominal"], error


def test_a_malformed_viewing_field_is_named(tmp_path):
    from lor_sim.experiments.episodes.replay import replay
    from lor_sim.recording import TrajectoryError

    trajectory = tmp_path / "t.npz"
    assert main(["record-demo", "--world", "physics", "--seed", "4", "--steps", "1", "--randomize",
                 "--out", str(tmp_path / "d.json"), "--trajectory", str(trajectory), "--no-progress"]) == 0
    with np.load(trajectory, allow_pickle=False) as data:
        arrays = dict(data)
    for bad, says in (('{"format": "lor-viewing-conditions", "lights": [{"name": "no_such_light"}]}', "no_such_light"),
                      ("[1, 2", "not JSON")):
        broken = tmp_path / "broken.npz"
        np.savez(broken, **{**arrays, "viewing": np.array(bad)})
        with pytest.raises(TrajectoryError, match=says):
            replay(broken)


def test_replay_reports_where_it_diverges(tmp_path):
    trajectory = tmp_path / "t.npz"
    assert main(["record-demo", "--world", "physics", "--seed", "4", "--steps", "6",
                 "--out", str(tmp_path / "d.json"), "--trajectory", str(trajectory)]) == 0
    with np.load(trajectory, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["actions"][:, :] = 0.0  # the robot no longer moves: the recorded outcomes cannot happen
    tampered = tmp_path / "tampered.npz"
    np.savez(tampered, **arrays)
    from lor_sim.experiments.episodes.replay import replay

    result = replay(tampered)
    assert result.diverged_at is not None and "primitive 0" in result.diverged_at


def test_render_command_from_a_policy_file(tmp_path):
    policy = tmp_path / "policy.json"
    assert main(["learn", "--method", "4.2.1", "--demo", str(_symbolic_demo(tmp_path)), "--json", str(policy)]) == 0
    out = tmp_path / "robot.mp4"
    assert main(["render", "--policy", str(policy), "--games", "1", "--out", str(out)]) == 0
    assert len(list(iio.imiter(out))) > 10


def _symbolic_demo(tmp_path):
    path = tmp_path / "sym.json"
    main(["record-demo", "--kind", "states", "--seed", "0", "--out", str(path)])
    return path


def test_expert_steps_to_clear():
    assert expert_steps_to_clear("(B, c)") == 1
    assert expert_steps_to_clear("(c, b)") == 2
    assert expert_steps_to_clear("(0, b)") == 1


@pytest.mark.slow
def test_default_demo_learns_the_optimal_policy(tmp_path):
    report = run_demo(**demo_args(tmp_path, games=3))
    assert report["learnt_policy_optimal"] and report["timings"]["wall_s"] < 180
