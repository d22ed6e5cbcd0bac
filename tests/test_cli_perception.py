"""The perception commands' bad input: one ``error:`` line, exit status 2, nothing written; and a
randomised video watched end to end, step by step against what was played."""

import pytest

from lor_sim.cli import main


def _fails(capsys, args, *needles, written=()):
    assert main([str(a) for a in args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err, err
    for path in written:
        assert not path.exists()


def test_watch_refuses_what_is_not_a_video(tmp_path, capsys):
    fake = tmp_path / "fake.mp4"
    fake.write_text("hello")
    out = tmp_path / "seen.json"
    _fails(capsys, ["watch", fake, "--out", out, "--no-progress"], "not a video", written=[out])
    _fails(capsys, ["watch", tmp_path / "missing.mp4", "--out", out], "no such file", written=[out])
    _fails(capsys, ["watch", fake, "--out", tmp_path / "no" / "seen.json"], "does not exist")
    _fails(capsys, ["watch", fake, "--kind", "transition-rewards", "--out", out], "invalid choice")


def test_video_options_belong_to_the_physics(tmp_path, capsys):
    out, video = tmp_path / "d.json", tmp_path / "d.mp4"
    _fails(capsys, ["record-demo", "--video", video, "--out", out], "--world physics", written=[out, video])
    _fails(capsys, ["record-demo", "--world", "physics", "--video", tmp_path / "d.avi", "--out", out], ".mp4",
           written=[out])
    _fails(capsys, ["record-demo", "--world", "physics", "--video", video, "--camera", "nowhere", "--out", out],
           "unknown camera 'nowhere'", written=[out, video])
    _fails(capsys, ["reproduce", "table1", "--perception", "camera"], "--world physics")


def test_perception_eval_and_sweep_refuse_an_unknown_camera(tmp_path, capsys):
    _fails(capsys, ["perception-eval", "--episodes", "1", "--camera", "nowhere", "--out", tmp_path / "e"],
           "unknown camera 'nowhere'")
    _fails(capsys, ["perception-sweep", "--camera", "nowhere", "--out", tmp_path / "s"], "unknown camera 'nowhere'")
    _fails(capsys, ["perception-sweep", "--axes", "colour", "--out", tmp_path / "s"], "invalid choice")
    _fails(capsys, ["perception-eval", "--fps", "0", "--out", tmp_path / "e"], "positive")


# ------------------------------------------------------------------ a randomised video, watched


@pytest.fixture(scope="module")
def randomised_video(tmp_path_factory):
    """A short physics demonstration in a randomised world (lights, colours, the camera moved,
    physical parameters) with objects put 15 mm off their slots, and its ``front`` video."""
    from lor_sim import api

    folder = tmp_path_factory.mktemp("randomised")
    video, truth = folder / "front.mp4", folder / "truth.json"
    api.record_demo(world="physics", expert="suboptimal", kind="transitions", seed=3, steps=5, out=truth,
                    video=video, camera="front", randomize=True, jitter=0.015, progress=False)
    return video, truth


@pytest.mark.render
def test_a_randomised_video_is_watched_as_it_was_played(randomised_video, tmp_path):
    from lor_sim import api
    from lor_sim.game.labels import ACTIONS, STATES
    from lor_sim.lor.demonstration import load_demonstration

    video, truth = randomised_video
    report = api.watch(video, out=tmp_path / "seen.json", progress=False)
    done, seen = load_demonstration(truth), load_demonstration(tmp_path / "seen.json")
    assert len(done) >= 3, "too short a demonstration to show anything"
    # step by step, every state and action as it was played: none unknown, none wrong
    assert report["states_seen"] == [STATES[x] for x in done.x] + [STATES[done.y[-1]]]
    assert report["actions_seen"] == [ACTIONS[a] for a in done.a]
    assert [seen.x.tolist(), seen.a.tolist(), seen.y.tolist()] == [done.x.tolist(), done.a.tolist(), done.y.tolist()]
    assert report["watch"]["registration"]["corrected"]


@pytest.mark.render
def test_watch_refuses_a_video_read_with_another_cameras_calibration(randomised_video, tmp_path, capsys):
    video, _ = randomised_video
    out, report = tmp_path / "seen.json", tmp_path / "report.json"
    _fails(capsys, ["watch", video, "--camera", "top", "--out", out, "--json", report, "--no-progress"],
           "no table of 2 to 6 slots registers with the calibration of camera 'top'",
           "seems to be from camera 'front' at 2 slots (--camera front)", written=[out, report])
    _fails(capsys, ["watch", video, "--camera", "top", "--slots", "2", "--out", out, "--no-progress"],
           "table cannot be registered with the calibration of camera 'top'", "seems to be from camera 'front'",
           written=[out])


@pytest.mark.render
def test_watch_never_hints_at_a_calibration_it_has_not_read_and_never_writes_an_empty_table(randomised_video,
                                                                                           tmp_path, capsys):
    """A two-slot film read as a three-slot table: refused, with a hint only to the calibration that
    registers the table and finds an object on it (front, two slots); read with the calibration the
    first frame half fits (top, three slots), the film shows no object at all: refused, not written as
    a demonstration of the empty table."""
    video, _ = randomised_video
    out = tmp_path / "seen.json"
    _fails(capsys, ["watch", video, "--slots", "3", "--out", out, "--no-progress"],
           "seems to be from camera 'front' at 2 slots (--camera front --slots 2)", written=[out])
    assert main(["watch", str(video), "--slots", "3", "--camera", "top", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and not out.exists(), err
    assert "no object was seen on the table with the calibration of camera 'top' at 3 slots" in err
    assert err.endswith("seems to be from camera 'front' at 2 slots (--camera front --slots 2); nothing written")


@pytest.mark.render
@pytest.mark.slow
@pytest.mark.parametrize("slots, steps", [(3, 6), (4, 4)])
def test_a_video_of_a_wider_table_is_watched_as_it_was_played_its_size_read_from_the_film(slots, steps, tmp_path):
    """The camera's video of a demonstration on the table of 3 (or 4) slots (the rail's primitives,
    the far-side camera), watched with that table's calibration, and without ``--slots`` (the size
    read from the film): the demonstration either writes is the game of that size, step for step the
    one played."""
    from lor_sim import api
    from lor_sim.lor.demonstration import load_demonstration

    video, truth = tmp_path / "wide.mp4", tmp_path / "truth.json"
    api.record_demo(world="physics", slots=slots, expert="optimal", kind="transitions", seed=5, steps=steps, out=truth,
                    video=video, camera="front", progress=False)
    done = load_demonstration(truth)
    assert done.game.slots == slots and len(done) >= 3
    for given in (slots, None):
        out = tmp_path / f"seen_{given}.json"
        report = api.watch(video, slots=given, out=out, progress=False)
        seen = load_demonstration(out)
        assert seen.game.slots == slots
        assert report["actions_seen"] == [done.game.actions[a] for a in done.a]
        assert [seen.x.tolist(), seen.a.tolist(), seen.y.tolist()] == [done.x.tolist(), done.a.tolist(),
                                                                       done.y.tolist()]


def test_a_film_with_nothing_of_the_table_in_it_is_refused_naming_what_was_tried(tmp_path, capsys):
    import imageio.v2 as imageio
    import numpy as np

    video, out = tmp_path / "noise.mp4", tmp_path / "seen.json"
    rng = np.random.default_rng(0)
    with imageio.get_writer(video, fps=10) as writer:
        for _ in range(10):
            writer.append_data(rng.integers(0, 255, (480, 640, 3), dtype=np.uint8))
    _fails(capsys, ["watch", video, "--out", out, "--no-progress"],
           "no table of 2 to 6 slots registers with the calibration of camera 'front'",
           "tried the cameras behind, top, side at 2 to 6 slots", written=[out])
