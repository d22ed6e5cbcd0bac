"""The perception commands' bad input: one ``error:`` line, exit status 2, nothing written."""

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
