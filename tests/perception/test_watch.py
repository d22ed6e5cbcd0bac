"""The watcher on whole videos: a recorded demonstration watched back, and every failure mode."""

import json

import numpy as np
import pytest

from lor_sim.experiments.perception.watching import demonstration_from_watch, watch_video
from lor_sim.lor.demonstration import load_demonstration
from lor_sim.perception.action import ActionReading
from lor_sim.perception.geometry import CalibrationError
from lor_sim.perception.registration import Registration
from lor_sim.perception.state import StateReading
from lor_sim.perception.frames import VideoError, open_video, read_frames
from lor_sim.perception.watch import NoRobotError, NoTableError, WatchResult, watch_frames
from tests.perception.conftest import paint_top_rows


def _steps(demo):
    return list(zip(demo.x.tolist(), demo.a.tolist(), demo.y.tolist()))


@pytest.mark.render
def test_the_watched_video_gives_back_the_demonstration(demo_video, tmp_path):
    video, demo, info = demo_video
    out, report_path = tmp_path / "seen.json", tmp_path / "report.json"
    report = watch_video(str(video), kind="transitions", out=str(out), json_path=str(report_path), progress=False)
    seen = load_demonstration(out)
    assert _steps(seen) == _steps(demo)
    assert seen.world == "physics" and seen.extra["perception"] == "camera"
    assert len(seen.extra["confidences"]) == len(seen) and all(set(c) == {"x", "a", "y"} for c in seen.extra["confidences"])
    assert report["steps_found"] == len(demo) and report["unknown_states"] == report["unknown_actions"] == 0
    assert json.loads(report_path.read_text())["kind_written"] == "transitions"
    t = report["timings"]
    assert t["video_duration_s"] == pytest.approx(info["duration_s"], abs=0.05)
    assert t["frames_per_s"] > 0 and t["real_time_factor"] > 0


@pytest.mark.render
def test_the_video_is_real_time_and_ends_with_the_demonstration(demo_video):
    video, demo, info = demo_video
    meta = open_video(video)
    assert (meta.width, meta.height, meta.fps) == (640, 480, 25.0)
    assert meta.frames == info["frames"]
    frames = list(read_frames(video))
    assert len(frames) == info["frames"]
    _, calibration, table = _view()
    result = watch_frames(frames, calibration, table, meta.fps)
    assert len(result.motions) == len(demo)  # no motion after the cut
    assert result.states[-1].label == "(0, 0)"  # it ends at the empty table, at rest


@pytest.mark.render
def test_every_learner_reads_the_watched_file_unchanged(demo_video, tmp_path):
    from lor_sim.lor import methods as L

    video, _, _ = demo_video
    out = tmp_path / "seen.json"
    watch_video(str(video), kind="transitions", out=str(out), progress=False)
    demo = load_demonstration(out)
    assert L.learn_known_task("4.1.3", demo, 0).policy.shape == (16,)
    assert L.learn_goal(demo.as_kind("states"), 0).policy.shape == (16,)
    assert L.learn_birl(demo, 0, n_steps=200).policy.shape == (16,)
    for kind in ("states", "state-actions"):
        path = tmp_path / f"{kind}.json"
        watch_video(str(video), kind=kind, out=str(path), progress=False)
        assert load_demonstration(path).kind == kind


@pytest.mark.render
def test_painted_top_rows_and_a_second_watch_change_nothing(demo_video):
    video, demo, _ = demo_video
    _, calibration, table = _view()
    frames = list(read_frames(video))
    plain = watch_frames(frames, calibration, table, 25.0).to_dict()
    again = watch_frames([f.copy() for f in frames], calibration, table, 25.0).to_dict()
    painted = watch_frames([paint_top_rows(f) for f in frames], calibration, table, 25.0).to_dict()
    for report in (plain, again, painted):
        report.pop("seconds")
    assert plain == again
    assert [s["label"] for s in painted["states"]] == [s["label"] for s in plain["states"]]
    assert [a["label"] for a in painted["actions"]] == [a["label"] for a in plain["actions"]]


def _view():
    from lor_sim.experiments.perception.watching import scene_view

    return (None,) + scene_view("front", 640, 480)


# ------------------------------------------------------------------ unknowns are never filled in


def _result(states, actions):
    s = tuple(StateReading(label, 0.9 if label else 0.0, "" if label else "hidden") for label in states)
    a = tuple(ActionReading(label, 0.8 if label else 0.0, "" if label else "low confidence") for label in actions)
    return WatchResult(s, a, (), (), (), Registration(None, False, 0, 0, 0), 0, 25.0, {})


def test_unknown_steps_are_left_out_and_paths_cut():
    result = _result(["(c, b)", "(0, b)", None, "(0, 0)", "(B, 0)", "(0, 0)"], ["GL", "KR", "TL", "TL", None])
    demo, account = demonstration_from_watch(result, "transitions")
    assert _steps(demo) == [(11, 4, 3), (0, 0, 4)]  # (c, b) GL (0, b) and (0, 0) TL (B, 0)
    assert [d["step"] for d in account["dropped"]] == [1, 2, 4]
    assert account["dropped"][0]["unknown"] == ["y"] and account["dropped"][2]["unknown"] == ["a"]
    pairs, _ = demonstration_from_watch(result, "state-actions")
    assert len(pairs) == 3  # step 1 keeps its x and a; 2 has no x; 4 no a
    path, account = demonstration_from_watch(result, "states")
    assert path.kind == "states" and len(path) == 3  # the longest run: (0, 0), (B, 0), (0, 0)
    assert account["kept"] == [3, 6] and account["runs"] == [[0, 2], [3, 6]]
    none, account = demonstration_from_watch(_result(["(c, b)", None, "(0, 0)"], [None, None]), "transitions")
    assert none is None and len(account["dropped"]) == 2


# ------------------------------------------------------------------ bad input


def test_not_a_video(tmp_path):
    fake = tmp_path / "fake.mp4"
    fake.write_text("not a video")
    with pytest.raises(VideoError, match="not a video"):
        watch_video(str(fake), out=str(tmp_path / "o.json"), progress=False)
    with pytest.raises(VideoError, match="no such file"):
        watch_video(str(tmp_path / "missing.mp4"), out=str(tmp_path / "o.json"), progress=False)
    assert not (tmp_path / "o.json").exists()


@pytest.mark.render
def test_size_camera_table_and_robot_failures(demo_video, tmp_path):
    from lor_sim.render.video import write_video

    video, _, _ = demo_video
    out = tmp_path / "o.json"
    with pytest.raises(CalibrationError, match="640x480 but the calibration .* is for 320x240"):
        watch_video(str(video), out=str(out), width=320, height=240, progress=False)
    with pytest.raises(ValueError, match="unknown camera 'nowhere'"):
        watch_video(str(video), out=str(out), camera="nowhere", progress=False)
    black = tmp_path / "black.mp4"
    write_video(black, [np.zeros((480, 640, 3), np.uint8)] * 10, fps=25)
    with pytest.raises(NoTableError, match="no table"):
        watch_video(str(black), out=str(out), progress=False)
    still = tmp_path / "still.mp4"
    first = next(read_frames(video))
    write_video(still, [first] * 20, fps=25)
    with pytest.raises(NoRobotError, match="no demonstrator motion"):
        watch_video(str(still), out=str(out), progress=False)
    assert not out.exists()
