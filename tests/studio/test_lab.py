"""The studio as a lab: a demonstration of many games, undone, cleared, saved, opened again,
replayed on the table and imitated from every start the person showed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.experiments.episodes.replay import replay
from lor_sim.lor.demonstration import GAMES_VERSION, load_demonstration, save_demonstration
from lor_sim.studio.session import StudioError, StudioSession

PLAN = (("(c, c)", ("GR", "GL", "TL")), ("(b, c)", ("GR", "KL", "TL")), ("(B, B)", ("TR", "TL")),
        ("(c, c)", ("GR", "GL", "TL")))
"""Four games, 11 primitives: the right box first in (c, c), the box before the small ball in (b, c),
the right large ball in (B, B) -- each a tie the person breaks their way -- and a restart after each."""


def play(session, plan=PLAN):
    for start, actions in plan:
        session.new_game(start)
        for action in actions:
            step = session.act(action)
            assert step["fault"] is None, step


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    out = tmp_path_factory.mktemp("lab")
    session = StudioSession(seed=3, out=out, speed=0)
    play(session)
    saved = session.save("transitions", name="four")
    return session, saved, out


def test_new_game_adds_a_game_and_the_file_keeps_them_game_by_game(lab):
    session, saved, _ = lab
    summary = session.demo.summary()
    played = [g for g in summary if g["steps"]]
    assert [(g["start"], g["steps"]) for g in played] == [(s, len(a)) for s, a in PLAN]
    assert summary[-1]["steps"] == 0 and summary[-1]["open"]  # the last restart began a game not yet played
    data = json.loads(open(saved["files"]["demonstration"]).read())
    assert data["version"] == GAMES_VERSION
    assert [(g["start"], [s["a"] for s in g["steps"]]) for g in data["games"]] == [(s, list(a)) for s, a in PLAN]
    assert data["recording"] == "four.npz"  # relative to the file
    demo = load_demonstration(saved["files"]["demonstration"])
    assert len(demo) == 11 and len(demo.game_spans()) == 4


def test_the_recording_of_every_game_replays_game_by_game(lab):
    _, saved, _ = lab
    result = replay(saved["files"]["recording"])
    assert result.diverged_at is None and result.primitives == 11
    assert [(g["start"], tuple(g["actions"])) for g in result.games] == list(PLAN)


def test_opened_again_in_a_new_studio_the_same_steps_game_by_game_and_a_new_game_adds(lab, tmp_path):
    session, saved, out = lab
    other = StudioSession(seed=9, out=out, speed=0)
    opened = other.open("four.json")  # a name in the output folder
    assert (opened["games"], opened["steps"], opened["replayable"]) == (4, 11, True)
    mine = [(s["x"], s["a"], s["y"]) for s in session.steps]
    assert [(s["x"], s["a"], s["y"]) for s in other.steps] == mine
    assert [g["start"] for g in other.demo.summary()] == [s for s, _ in PLAN]
    other.new_game("(0, b)")
    other.act("KR")
    again = other.save("transitions", name="five")
    demo = load_demonstration(again["files"]["demonstration"])
    assert len(demo.game_spans()) == 5 and len(demo) == 12
    assert demo.extra["opened_from"]["path"].endswith("four.json")
    result = replay(again["files"]["recording"])  # the opened recording went on with the new game
    assert result.diverged_at is None and result.primitives == 12
    assert [g["start"] for g in result.games][-1] == "(0, b)"


def test_replayed_on_the_table_every_primitive_ends_where_it_was_recorded(lab):
    _, _, out = lab
    other = StudioSession(seed=1, out=out, speed=0)
    other.open(out / "four.json")
    result = other.replay()
    assert result["primitives"] == result["of"] == 11 and result["reproduced"] == 11
    assert [r["a"] for r in result["steps"]] == [a for _, actions in PLAN for a in actions]


def test_imitated_from_every_start_the_imitator_takes_the_persons_way_the_emulator_the_goal(lab):
    _, _, out = lab
    other = StudioSession(seed=1, out=out, speed=0)
    other.open("four.json")
    for method in ("4.2.1", "4.2.2", "4.2.2:state-action"):
        other.learn(method)
    placed = []
    other.emit = lambda kind, /, **f: placed.append((f["start"], other.scene.world.data.qpos.copy())) \
        if kind == "imitation_started" else None
    result = other.imitate(["4.2.1", "4.2.2", "4.2.2:state-action"])
    for start in result["starts"]:  # every method from the same placement at each start
        at = [q for s, q in placed if s == start]
        assert len(at) == 3 and all(np.array_equal(at[0], q) for q in at[1:])
    assert result["starts"] == ["(c, c)", "(b, c)", "(B, B)"]
    assert [(r["start"], r["method"]) for r in result["runs"]] == [
        (s, m) for s in result["starts"] for m in ("4.2.1", "4.2.2", "4.2.2:state-action")]
    methods = result["methods"]
    assert result["tied"] == ["(B, B)", "(c, c)", "(b, c)"] and result["unseen_ties"] == ["(B, B)"]
    assert methods["4.2.2:state-action"]["copied_tied"] == 3  # every tie the person's way
    assert methods["4.2.2"]["copied_seen_ties"] == methods["4.2.2"]["seen_ties"] == 2
    assert methods["4.2.1"]["copied_tied"] == 0
    assert all(m["cleared"] == m["starts"] == 3 for m in methods.values())  # the same goal from every start
    assert "4.2.2:state-action copied your way" in result["words"]
    assert "(B, B) your choice leaves no trace in the states" in result["words"]
    assert {d["state"] for d in result["differ"]} >= {"(c, c)", "(b, c)", "(B, B)"}
    first = [r for r in result["runs"] if r["start"] == "(c, c)"]
    assert [r["steps"][0]["a"] for r in first] == ["GL", "GR", "GR"]


def test_undo_takes_the_last_primitive_away_and_the_recording_still_replays(tmp_path):
    session = StudioSession(seed=2, out=tmp_path, speed=0, randomize=True)
    session.new_game("(c, b)")
    session.act("GL")
    data = session.scene.world.data
    before = data.qpos.copy(), data.qvel.copy()
    session.act("TL")  # a mistake
    undone = session.undo()
    assert undone["undone"]["a"] == "TL" and undone["state"] == "(0, b)"
    assert np.array_equal(data.qpos, before[0]) and np.array_equal(data.qvel, before[1])  # set back where it began
    session.act("KR")
    with pytest.raises(StudioError, match="no primitive to undo"):
        session.new_game("(c, c)") and session.undo()
    saved = session.save("transitions", name="undone")
    result = replay(saved["files"]["recording"])
    assert result.diverged_at is None and [a for g in result.games for a in g["actions"]] == ["GL", "KR"]


def test_clear_begins_an_empty_demonstration(tmp_path):
    session = StudioSession(seed=2, out=tmp_path, speed=0)
    session.new_game("(0, b)")
    session.act("KR")
    assert session.clear() == {"thrown": 1}
    with pytest.raises(StudioError, match="no primitive yet"):
        session.save("transitions")
    session.new_game("(0, c)")
    session.act("GR")
    assert [s["x"] for s in session.steps] == ["(0, c)"]


def test_a_states_demonstration_opened_is_learnt_from_but_not_added_to(tmp_path):
    from lor_sim.lor.experts import record_demonstration

    save_demonstration(record_demonstration("optimal", "states", seed=0, steps=30), tmp_path / "expert.json")
    session = StudioSession(seed=0, out=tmp_path, speed=0)
    assert [f["name"] for f in session.files()] == ["expert.json"]
    opened = session.open("expert.json")
    assert opened["kind"] == "states" and not opened["replayable"]
    assert session.learn("4.2.1")["demonstration_steps"] > 0
    with pytest.raises(StudioError, match="Clear to demonstrate"):
        session.act("GL")
    with pytest.raises(StudioError, match="open a demonstration with a recording"):
        session.replay()


def test_a_file_of_another_table_is_refused_and_nothing_changes(tmp_path):
    from lor_sim.game.spec import Game
    from lor_sim.lor.experts import record_demonstration

    save_demonstration(record_demonstration("optimal", "transitions", seed=0, steps=20, task=Game(slots=3)),
                       tmp_path / "three.json")
    session = StudioSession(seed=0, out=tmp_path, speed=0)
    session.new_game("(0, b)")
    session.act("KR")
    with pytest.raises(StudioError, match="the studio's robot plays"):
        session.open("three.json")
    assert len(session.steps) == 1 and session.files() == []


def test_the_view_changes_camera_and_refuses_an_unknown_one(tmp_path):
    session = StudioSession(seed=0, out=tmp_path, speed=0)
    assert session.camera("top") == {"camera": "top"}
    with pytest.raises(StudioError, match="unknown camera 'ceiling'"):
        session.camera("ceiling")


@pytest.mark.render
def test_the_watched_film_is_kept_frame_by_frame_with_what_the_watcher_read_in_each(tmp_path):
    import cv2

    session = StudioSession(seed=0, out=tmp_path, speed=0)
    play(session, (("(c, b)", ("GL", "KR")), ("(b, b)", ("KL", "KR"))))
    result = session.watch()
    frames = session.watch_frames
    assert len(frames) == result["frames_kept"] == len(result["frame_reading"]) > 20
    assert cv2.imdecode(np.frombuffer(frames[0], np.uint8), cv2.IMREAD_COLOR).shape == (480, 640, 3)
    reading = result["frame_reading"]
    assert reading[0] == ["state", 0] and sum(r[0] == "action" for r in reading) > 0
    assert max(k for what, k in reading if what == "action") == result["actions"] - 1
    assert [r["done_x"] for r in result["rows"]][:4] == ["(c, b)", "(0, b)", "(0, 0)", "(b, b)"]


def test_studio_open_of_a_malformed_file_is_one_error_line_before_anything_listens(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "lor-demonstration", "version": 2, "kind": "transitions", "steps": []}))
    done = subprocess.run([sys.executable, "-m", "lor_sim.cli", "studio", "--open", str(bad), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert done.returncode == 2 and errors == [f"error: {bad}: missing field 'games' (a version 2 file holds its "
                                               "steps in 'games')"], done.stderr
    assert "lor-sim studio: open" not in done.stdout and not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_short_soak_of_the_studio_two_tabs_a_script_and_a_fuzzer():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
    from soak_studio import soak_studio

    result = soak_studio(primitives=40, fuzz=400, batch=20, seed=1, progress=False)
    assert result["ok"], result
    assert result["fuzzed"]["refused"] + result["fuzzed"]["closed_over_the_limit"] == 400
    assert [f["replayed"] for f in result["files"]] == [True, True]
