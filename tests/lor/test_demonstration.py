import json

import numpy as np
import pytest

from lor_sim.game import EMPTY_INDEX, STATES, outcome
from lor_sim.lor.demonstration import (
    KINDS,
    DemonstrationError,
    demonstration_from_dict,
    load_demonstration,
    save_demonstration,
)
from lor_sim.lor.experts import expert_policy, optimal_policy, record_demonstration


STEP = {"x": "(c, b)", "a": "GL", "r": -1, "y": "(0, b)"}


def games_doc(**over):
    base = {k: v for k, v in doc().items() if k != "steps"}
    return {**base, "version": 2, **over}


def doc(kind="transition-rewards", steps=None, **over):
    base = {
        "format": "lor-demonstration",
        "version": 1,
        "kind": kind,
        "expert": "optimal",
        "world": "symbolic",
        "seed": 0,
        "steps": steps if steps is not None else [{"x": "(c, b)", "a": "GL", "r": -1, "y": "(0, b)"}],
    }
    base.update(over)
    return base


@pytest.mark.parametrize("kind", KINDS)
def test_round_trip_every_kind(tmp_path, kind):
    demo = record_demonstration("suboptimal", kind, seed=4, steps=40)
    path = tmp_path / "demo.json"
    save_demonstration(demo, path)
    loaded = load_demonstration(path)
    assert loaded.kind == kind and loaded.expert == "suboptimal" and loaded.seed == 4
    assert np.array_equal(loaded.x, demo.x)
    data = json.loads(path.read_text())
    assert data["format"] == "lor-demonstration" and data["version"] == 1
    assert set(data["steps"][0]) == {"states": {"x"}, "state-actions": {"x", "a"},
                                     "transitions": {"x", "a", "y"},
                                     "transition-rewards": {"x", "a", "r", "y"}}[kind]


def test_demonstration_ends_at_the_empty_table_and_follows_the_game():
    demo = record_demonstration("optimal", "transitions", seed=2, steps=60)
    assert demo.y[-1] == EMPTY_INDEX
    assert np.all(demo.x[1:] == demo.y[:-1])  # a path
    for x, a, y in zip(demo.x, demo.a, demo.y):
        if x != EMPTY_INDEX:
            assert outcome(x, a) == y
    states = demo.as_kind("states")
    assert len(states.x) == len(demo.x) + 1 and states.x[-1] == EMPTY_INDEX


def test_optimal_expert_is_greedy_and_suboptimal_deviates():
    best = optimal_policy()
    demo = record_demonstration("optimal", "state-actions", seed=0, steps=100)
    assert np.all(demo.a == best[demo.x])
    pi = expert_policy("suboptimal", suboptimal_prob=0.3)
    np.testing.assert_allclose(pi.sum(axis=1), 1.0)
    assert np.allclose(pi[np.arange(16), best], 0.7)
    sub = record_demonstration("suboptimal", "state-actions", seed=0, steps=2000)
    deviation = np.mean(sub.a != best[sub.x])
    assert 0.25 < deviation < 0.35


def test_same_seed_same_demonstration():
    a = record_demonstration("suboptimal", "transition-rewards", seed=9).to_dict()
    b = record_demonstration("suboptimal", "transition-rewards", seed=9).to_dict()
    c = record_demonstration("suboptimal", "transition-rewards", seed=10).to_dict()
    assert a == b and a != c


@pytest.mark.parametrize(
    "data, match",
    [
        ([], "expected a JSON object"),
        (doc(format="other"), "field 'format'"),
        (doc(version=3), "field 'version' is 3"),
        (doc(version=2), "missing field 'games'"),
        (dict(doc(), games=[]), "field 'games' is not part of a version 1 file"),
        (games_doc(games=[]), "field 'games' is empty"),
        (games_doc(games=[{"steps": [STEP]}]), "game 0: missing field 'start'"),
        (games_doc(games=[{"start": "(c, b)", "steps": [STEP]}, {"start": "(q, q)", "steps": [STEP]}]),
         "game 1: field 'start': unknown state label"),
        (games_doc(games=[{"start": "(c, b)", "steps": [STEP]}, {"start": "(c, b)", "steps": []}]),
         "game 1, field 'steps' is empty"),
        (games_doc(games=[{"start": "(c, b)", "steps": [STEP, dict(STEP, a="JUMP")]}]),
         "game 0, step 1: field 'a': unknown action"),
        (games_doc(games=[{"start": "(c, b)", "steps": [STEP], "end": 1}]), "game 0: unexpected field 'end'"),
        (doc(kind="videos"), "field 'kind' is 'videos'"),
        (doc(world="mars"), "field 'world'"),
        (doc(seed=-1), "field 'seed'"),
        (doc(steps=[]), "empty"),
        (doc(steps="abc"), "must be a list"),
        (doc(steps=[{"x": "(c, b)", "a": "GL", "r": -1}]), "step 0: missing field 'y'"),
        (doc(steps=[{"x": "(q, b)", "a": "GL", "r": -1, "y": "(0, b)"}]), "step 0: field 'x': unknown state label"),
        (doc(steps=[{"x": "(c, b)", "a": "GL", "r": -1, "y": "(0, b)"},
                    {"x": "(c, b)", "a": "JUMP", "r": -1, "y": "(0, b)"}]), "step 1: field 'a': unknown action"),
        (doc(steps=[{"x": "(c, b)", "a": "GL", "r": "one", "y": "(0, b)"}]), "step 0: field 'r' must be a number"),
        (doc(steps=[{"x": "(c, b)", "a": "GL", "r": float("nan"), "y": "(0, b)"}]), "not a finite number"),
        (doc(steps=[{"x": 3, "a": "GL", "r": -1, "y": "(0, b)"}]), "field 'x' must be a state label string"),
        (doc(kind="states", steps=[{"x": "(c, b)"}, {"x": "(c, b)", "a": "GL"}]), "step 1: unexpected field 'a'"),
        (doc(kind="states", steps=[{"x": "(c, b)"}]), "at least two states"),
        (doc(steps=[5]), "step 0: expected an object"),
        ({"format": "lor-demonstration"}, "missing field 'version'"),
    ],
)
def test_validation_errors_name_the_step_and_field(data, match):
    with pytest.raises(DemonstrationError, match=match) as info:
        demonstration_from_dict(data, "demo.json")
    assert str(info.value).startswith("demo.json: ")


def test_file_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "lor-demonstration", "version": 1,')
    with pytest.raises(DemonstrationError, match="bad.json: invalid JSON"):
        load_demonstration(bad)
    nan = tmp_path / "nan.json"
    nan.write_text(json.dumps(doc()).replace("-1", "NaN"))
    with pytest.raises(DemonstrationError, match="NaN is not valid JSON"):
        load_demonstration(nan)
    with pytest.raises(DemonstrationError, match="no such file"):
        load_demonstration(tmp_path / "missing.json")


def test_transitions_need_not_chain():
    steps = [{"x": "(c, b)", "a": "GL", "y": "(0, b)"}, {"x": "(B, B)", "a": "TR", "y": "(0, 0)"}]
    demo = demonstration_from_dict(doc(kind="transitions", steps=steps))
    assert [STATES[i] for i in demo.x] == ["(c, b)", "(B, B)"]


# --------------------------------------------------------------------------- many games

def _person_games():
    """Three games as a person plays them in the studio: (c, b) cleared, restarted at random; (B, B)
    cut by New game; (c, c) cleared."""
    from lor_sim.game import PAPER_GAME as g

    s = g.state_index
    x = [s("(c, b)"), s("(0, b)"), s("(0, 0)"), s("(B, B)"), s("(c, c)"), s("(c, 0)")]
    a = [g.action_index(n) for n in ("GL", "KR", "TL", "KL", "GR", "GL")]
    y = [s("(0, b)"), s("(0, 0)"), s("(b, c)"), s("(0, B)"), s("(c, 0)"), s("(0, 0)")]
    r = g.reward_vector()[x]
    return x, a, r, y, ((0, s("(c, b)")), (3, s("(B, B)")), (4, s("(c, c)")))


@pytest.mark.parametrize("kind", KINDS)
def test_a_demonstration_of_several_games_is_written_as_version_2_and_read_back_game_by_game(tmp_path, kind):
    from lor_sim.lor.demonstration import GAMES_VERSION, from_transitions

    x, a, r, y, games = _person_games()
    demo = from_transitions(kind, x, a, r, y, "person", "physics", 0, task=None, games=games)
    path = tmp_path / "person.json"
    save_demonstration(demo, path)
    data = json.loads(path.read_text())
    assert data["version"] == GAMES_VERSION and "steps" not in data
    assert [g["start"] for g in data["games"]] == ["(c, b)", "(B, B)", "(c, c)"]
    back = load_demonstration(path)
    assert back.to_dict() == demo.to_dict()
    if kind == "states":  # one path per game: each game's states, then where it ended
        assert [[STATES[i] for i in back.x[part]] for part, _ in back.game_spans()] == [
            ["(c, b)", "(0, b)", "(0, 0)", "(b, c)"], ["(B, B)", "(0, B)"], ["(c, c)", "(c, 0)", "(0, 0)"]]
        xs, ys = back.path_transitions()
        pairs = {(STATES[i], STATES[j]) for i, j in zip(xs, ys)}
        assert ("(b, c)", "(B, B)") not in pairs and ("(0, B)", "(c, c)") not in pairs  # no step between games
        assert len(xs) == 6
    else:
        assert [len(range(len(back.x))[part]) for part, _ in back.game_spans()] == [3, 1, 2]


def test_a_version_1_file_is_one_game_and_one_game_is_written_as_version_1(tmp_path):
    demo = demonstration_from_dict(doc())
    assert demo.games == () and len(demo.game_spans()) == 1 and not demo.several_games
    save_demonstration(demo, tmp_path / "one.json")
    assert json.loads((tmp_path / "one.json").read_text())["version"] == 1


def test_paths_a_file_records_are_relative_to_it_so_its_folder_can_move(tmp_path):
    demo = demonstration_from_dict(doc(recording=str(tmp_path / "a" / "take.npz"),
                                       video={"path": str(tmp_path / "a" / "take.mp4"), "camera": "front"}))
    (tmp_path / "a").mkdir()
    save_demonstration(demo, tmp_path / "a" / "take.json")
    data = json.loads((tmp_path / "a" / "take.json").read_text())
    assert data["recording"] == "take.npz" and data["video"]["path"] == "take.mp4"
    (tmp_path / "a").rename(tmp_path / "b")
    moved = load_demonstration(tmp_path / "b" / "take.json")
    assert moved.extra["recording"] == str(tmp_path / "b" / "take.npz")
    assert moved.extra["video"] == {"path": str(tmp_path / "b" / "take.mp4"), "camera": "front"}
    watched = demonstration_from_dict(doc(perception="camera", video=str(tmp_path / "b" / "film.mp4")))
    save_demonstration(watched, tmp_path / "b" / "watched.json")
    assert json.loads((tmp_path / "b" / "watched.json").read_text())["video"] == "film.mp4"  # a watched film's
    assert load_demonstration(tmp_path / "b" / "watched.json").extra["video"] == str(tmp_path / "b" / "film.mp4")


def test_games_that_do_not_begin_in_order_are_refused():
    from lor_sim.lor.demonstration import from_transitions

    x, a, r, y, _ = _person_games()
    with pytest.raises(DemonstrationError, match="games begin at steps"):
        from_transitions("transitions", x, a, r, y, "person", games=((0, 0), (4, 1), (3, 2)))
