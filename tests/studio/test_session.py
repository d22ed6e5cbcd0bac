"""The studio without the web: a person's demonstration on the robot, saved, learnt from, imitated, watched."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.game.spec import PAPER_GAME
from lor_sim.io import leftover_temp_files
from lor_sim.lor.demonstration import KINDS, load_demonstration
from lor_sim.lor.experts import optimal_policy
from lor_sim.lor.registry import METHOD_IDS, method
from lor_sim.studio.session import StudioError, StudioSession

PERSON = ("GL", "KR", "TL")
"""From (c, b): grasp the box, kick the small ball, then act on the empty table (a new game)."""


@pytest.fixture(scope="module")
def demonstrated(tmp_path_factory):
    events = []
    session = StudioSession(seed=0, out=tmp_path_factory.mktemp("studio"), speed=0,
                            emit=lambda message_type, /, **fields: events.append((message_type, fields)))
    session.new_game("(c, b)")
    for action in PERSON:
        session.act(action)
    return session, events


def test_the_persons_primitives_run_physically_and_the_states_follow_the_game(demonstrated):
    session, events = demonstrated
    game = session.game
    steps = session.steps
    assert [s["a"] for s in steps] == list(PERSON)
    assert [s["x"] for s in steps] == ["(c, b)", "(0, b)", "(0, 0)"]
    assert all(s["fault"] is None for s in steps)
    for s in steps:
        x, a = game.state_index(s["x"]), game.action_index(s["a"])
        want = game.outcome(x, a)
        if want is not None:  # from the empty table a new game starts at random
            assert s["y"] == game.states[want]
        else:
            assert game.state_index(s["y"]) in game.non_empty_states
        assert s["r"] == game.reward_vector()[x]
    kinds = [k for k, _ in events]
    assert kinds.count("primitive_started") == kinds.count("primitive_done") == len(PERSON)
    assert kinds.index("primitive_started") < kinds.index("primitive_done")


def test_saving_writes_the_demonstration_the_robot_did_in_each_kind(demonstrated):
    from lor_sim.experiments.episodes.replay import replay

    session, _ = demonstrated
    for kind in KINDS:
        saved = session.save(kind, name=f"person-{kind}")
        demo = load_demonstration(saved["files"]["demonstration"])
        assert (demo.kind, demo.expert, demo.world, demo.seed) == (kind, "person", "physics", 0)
        if kind == "states":
            assert [PAPER_GAME.states[i] for i in demo.x] == [s["x"] for s in session.steps] + [session.steps[-1]["y"]]
        else:
            assert [PAPER_GAME.states[i] for i in demo.x] == [s["x"] for s in session.steps]
            assert [PAPER_GAME.actions[i] for i in demo.a] == list(PERSON)
    assert not leftover_temp_files(session.out)
    with pytest.raises(StudioError, match="exists already: choose another name"):
        session.save("states", name="person-states")
    automatic = [session.save("transitions")["files"]["demonstration"] for _ in range(2)]
    assert [p.rsplit("/", 1)[-1] for p in automatic] == ["person-0-001.json", "person-0-002.json"]
    result = replay(saved["files"]["recording"])  # the recording is the robot's, primitive by primitive
    assert result.diverged_at is None and result.primitives == len(PERSON)
    assert result.states == [s["y"] for s in session.steps]


def test_every_method_learns_from_the_persons_demonstration(demonstrated):
    session, _ = demonstrated
    for mid in METHOD_IDS:
        result = session.learn(mid)
        assert result["behaviour"] == method(mid).behaviour
        assert [row["state"] for row in result["policy"]] == list(PAPER_GAME.states)
        assert all(row["action"] in PAPER_GAME.actions for row in result["policy"])
    person_did = {row["state"]: row["person"] for row in session.learnt["4.2.1"]["result"]["policy"]}
    assert person_did["(c, b)"] == ["GL"] and person_did["(B, B)"] == []
    tuned = session.learn("4.2.2", alpha=5.0, reward="state-action")
    assert (tuned["alpha"], tuned["reward"]) == (5.0, "state-action")


def test_emulator_and_imitator_play_from_the_same_physical_start(demonstrated):
    session, _ = demonstrated
    starts = []
    emit = session.emit
    session.emit = lambda message_type, /, **f: (starts.append(session.scene.get_state())
                                                  if message_type == "imitation_started"
                                                  else None, emit(message_type, **f))
    try:
        result = session.imitate(["4.2.1", "4.2.2"], start="(c, b)")
    finally:
        session.emit = emit
    assert [run["method"] for run in result["runs"]] == ["4.2.1", "4.2.2"]
    assert len(starts) == 2 and np.array_equal(starts[0], starts[1])
    emulator = result["runs"][0]
    assert emulator["cleared"] and [s["a"] for s in emulator["steps"]] == ["GL", "KR"]
    assert emulator["same_as_person"] == emulator["person_states_visited"] == 2
    games, left = session.games, session.scene.label
    session.act("TL")  # the imitation closed the open game: a key begins a new one from the table as it stands
    assert session.games > games and session.steps[-1]["x"] == left and session.steps[-1]["game"] == games + 1


def test_nothing_to_learn_or_save_before_a_demonstration(tmp_path):
    session = StudioSession(seed=1, out=tmp_path, speed=0)
    session.new_game()
    with pytest.raises(StudioError, match="no primitive yet"):
        session.save("transitions")
    with pytest.raises(StudioError, match="no primitive yet"):
        session.learn("4.2.2")
    with pytest.raises(StudioError, match="learn a method first"):
        session.imitate()
    with pytest.raises(KeyError):
        session.new_game("(x, x)")
    assert list(tmp_path.iterdir()) == []


def test_the_first_key_demonstrates_from_the_table_as_the_studio_set_it(tmp_path):
    session = StudioSession(seed=5, out=tmp_path, speed=0)
    start = session.scene.label
    action = session.game.actions[int(optimal_policy()[session.game.state_index(start)])]
    step = session.act(action)
    assert (session.start, step["x"], session.games) == (start, start, 1)
    assert len(session.demonstration()) == 1


def test_same_seed_same_studio_physics_included(tmp_path):
    def run():
        session = StudioSession(seed=4, out=tmp_path, speed=0, randomize=True)
        session.new_game()
        for action in ("GR", "KL", "TL"):
            session.act(action)
        return session.steps, session.demo.recording()

    (a, rec_a), (b, rec_b) = run(), run()
    assert [(s["x"], s["a"], s["y"]) for s in a] == [(s["x"], s["a"], s["y"]) for s in b]
    assert np.array_equal(np.asarray(rec_a.observations), np.asarray(rec_b.observations))


def test_the_physics_keeps_to_the_wall_clock(tmp_path):
    session = StudioSession(seed=0, out=tmp_path, speed=1.0)
    session.new_game("(0, b)")
    step = session.act("KR")
    pace = session.pacer.stats
    assert step["y"] == "(0, 0)"
    assert pace.wall_s >= 0.98 * pace.sim_s  # never ahead of real time
    assert pace.sim_s > 1.0


@pytest.mark.render
def test_the_watcher_reads_the_persons_demonstration_from_the_camera(demonstrated):
    session, _ = demonstrated
    session.clear()  # the watcher reads the whole demonstration: one game here
    session.new_game("(B, c)")
    session.act("GR")
    session.act("TL")
    result = session.watch()
    rows = result["rows"]
    assert [r["done_x"] for r in rows] == ["(B, c)", "(B, 0)", "(0, 0)"]
    assert result["states_right"] == 3 and result["actions_right"] == 2, rows


def test_the_studio_at_three_slots_demonstrates_saves_learns_and_imitates(tmp_path):
    from lor_sim.game.spec import Game

    session = StudioSession(seed=2, out=tmp_path, speed=0, slots=3)
    game = session.game
    assert game == Game(slots=3) and game.actions[:3] == ("T1", "T2", "T3")
    session.new_game("(c, b, 0)")
    for action in ("G1", "K2"):
        session.act(action)
    assert [(s["x"], s["y"]) for s in session.steps] == [("(c, b, 0)", "(0, b, 0)"), ("(0, b, 0)", "(0, 0, 0)")]
    demo = load_demonstration(session.save("transitions", name="three")["files"]["demonstration"])
    assert demo.game == game and len(demo) == 2
    learnt = session.learn("4.2.1")
    assert len(learnt["policy"]) == game.n_states == 64
    run = session.imitate(["4.2.1"], start="(c, b, 0)")["runs"][0]
    assert run["cleared"] and [s["a"] for s in run["steps"]] == ["G1", "K2"]
