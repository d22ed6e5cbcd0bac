"""The learners and experts on games of other sizes: the demonstration's game travels with it,
styled experts break ties leftmost or rightmost, and the learners are exact on small games."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.lor.demonstration import DemonstrationError, demonstration_from_dict, load_demonstration, save_demonstration
from lor_sim.lor.experts import expert_policy, optimal_q, record_demonstration, side_first_policy, true_optimal_actions
from lor_sim.lor.methods import expected_goal_fraction, learn
from lor_sim.lor.policy_file import PolicyFileError, load_policy_file
from lor_sim.mdp.solvers import policy_evaluation, value_iteration


def test_a_demonstration_records_its_game_and_the_papers_files_are_unchanged(tmp_path):
    paper = record_demonstration("optimal", "transitions", 0)
    assert "game" not in paper.to_dict()
    demo = record_demonstration("optimal", "transitions", 0, task=Game(3))
    path = tmp_path / "d.json"
    save_demonstration(demo, path)
    data = json.loads(path.read_text())
    assert data["game"] == {"slots": 3, "kinds": ["B", "c", "b"]} and "," in data["steps"][0]["x"]
    again = load_demonstration(path)
    assert again.game == Game(3) and np.array_equal(again.x, demo.x) and np.array_equal(again.a, demo.a)
    assert again.as_kind("states").game == Game(3)


@pytest.mark.parametrize("game, message", [
    ({"slots": 9}, "field 'game': slots must be an integer from 1 to 6"),
    ({"slots": 3, "kinds": ["B", "z"]}, "unknown object kind 'z'"),
    ("three", "field 'game' must be an object"),
])
def test_a_file_with_a_bad_game_is_refused_naming_the_file(game, message):
    data = record_demonstration("optimal", "transitions", 0).to_dict()
    data["game"] = game
    with pytest.raises(DemonstrationError, match=f"demo.json: .*{message}"):
        demonstration_from_dict(data, "demo.json")


def test_a_label_of_another_game_is_refused_with_its_step():
    data = record_demonstration("optimal", "transitions", 0, task=Game(3)).to_dict()
    del data["game"]  # now read as the paper's game: its three-slot labels are unknown there
    with pytest.raises(DemonstrationError, match=r"step 0: field 'x': unknown state label"):
        demonstration_from_dict(data, "demo.json")


def test_styled_experts_break_ties_leftmost_and_rightmost():
    game = Game(3)
    optimal = true_optimal_actions(GAMMA, task=game)
    slot = np.arange(game.n_actions) % game.slots
    for side, pick in (("L", min), ("R", max)):
        policy = side_first_policy(side, task=game)
        assert optimal[np.arange(game.n_states), policy].all()
        for x in range(game.n_states):
            best_slot = pick(slot[optimal[x]])
            assert slot[policy[x]] == best_slot
            assert policy[x] == min(a for a in np.flatnonzero(optimal[x]) if slot[a] == best_slot)
    # (B, 0, B): both touches clear the table; left-first touches slot 1, right-first slot 3
    x = game.state_index("(B, 0, B)")
    assert game.actions[side_first_policy("L", task=game)[x]] == "T1"
    assert game.actions[side_first_policy("R", task=game)[x]] == "T3"
    # the paper's game: as before (the lowest-index optimal action on the side, else the lowest)
    assert np.array_equal(side_first_policy("L"), np.argmax(true_optimal_actions(GAMMA), axis=1))


def test_value_iteration_is_exact_on_the_one_slot_game_against_every_policy():
    game = Game(1)
    P, r = game.transition_matrix(), game.reward_vector()
    best = np.max([policy_evaluation(P, r, GAMMA, np.array(p))
                   for p in itertools.product(range(game.n_actions), repeat=game.n_states)], axis=0)
    V, _ = value_iteration(P, r, GAMMA)
    np.testing.assert_allclose(V, best, atol=1e-9)


@pytest.mark.parametrize("slots", [3, 4])
def test_value_iteration_matches_the_closed_form_of_the_game(slots):
    """Under the optimal policy the table empties in d(x) steps, the fewest actions that clear it
    (each action clears one object, a touch of a large ball all of them, a kick only with nothing
    on its left), so ``V(x) = -(1 - gamma^d) / (1 - gamma) + gamma^d V(0)``."""
    game = Game(slots)
    V, _ = value_iteration(game.transition_matrix(), game.reward_vector(), GAMMA)

    def clear_steps(contents):
        if "B" in contents:
            return 1
        return sum(c != "0" for c in contents)  # boxes anywhere, small balls from the left

    d = np.array([clear_steps(game.contents(x)) for x in range(game.n_states)])
    V0 = V[0]
    closed = -(1 - GAMMA ** d) / (1 - GAMMA) + GAMMA ** d * V0
    np.testing.assert_allclose(V[1:], closed[1:], atol=1e-9)


def test_expected_goal_fraction_is_the_same_through_successors_and_the_matrix():
    import lor_sim.lor.methods as M

    game = Game(3)
    policy = np.argmax(optimal_q(game, GAMMA), axis=1)
    dense = expected_goal_fraction(policy, 300, game)
    M.DENSE_CHAIN_STATES, saved = 0, M.DENSE_CHAIN_STATES
    try:
        sparse = expected_goal_fraction(policy, 300, game)
    finally:
        M.DENSE_CHAIN_STATES = saved
    assert abs(dense - sparse) < 1e-12


def test_every_learner_learns_in_the_demonstrations_game():
    game = Game(3)
    demo = record_demonstration("optimal", "transition-rewards", 1, steps=400, task=game)
    for method in ("4.1.1", "4.1.2", "4.1.3", "4.1.4", "4.2.1", "4.2.2"):
        report = learn(method, demo.as_kind({"4.1.1": "states", "4.1.2": "state-actions", "4.1.3": "transitions",
                                             "4.2.2": "transitions"}.get(method, demo.kind)),
                       seed=0, steps=800, chain_steps=2000)
        data = report.to_json()
        assert data["game"] == game.to_dict() and len(data["policy"]) == 64
        assert set(data["policy"].values()) <= set(game.actions)
    assert "game" not in learn("pure-rl", None, 0, steps=50).to_json()
    assert learn("pure-rl", None, 0, steps=50, task=Game(4)).policy.shape == (256,)
    with pytest.raises(DemonstrationError, match="not of the game of 2 slots"):
        learn("4.1.3", demo.as_kind("transitions"), 0, task=PAPER_GAME)


def test_a_policy_file_of_another_game_is_refused(tmp_path):
    report = learn("pure-rl", None, 0, steps=50, task=Game(3))
    path = tmp_path / "p.json"
    path.write_text(json.dumps(report.to_json()))
    assert load_policy_file(path, Game(3)).shape == (64,)
    assert expert_policy(f"policy:{path}", task=Game(3)).shape == (64, 9)
    with pytest.raises(PolicyFileError, match="is of the game of 3 slots"):
        load_policy_file(path)


def test_the_six_slot_game_plays_without_its_dense_model():
    """4 096 states: the dense P would be 2.4 GB; the experts, the known-task learners and 4.2.1
    read the sparse model, Method 4.2.2 and ``model`` refuse the size with a clear error."""
    from lor_sim import api

    game = Game(6)
    demo = record_demonstration("optimal", "transitions", 0, steps=300, task=game)
    assert "_model" not in game.__dict__  # the dense P was never built
    assert learn("4.1.3", demo, 0, steps=300).policy.shape == (4096,)
    assert learn("4.2.1", demo, 0).to_json()["goal"] == "(0, 0, 0, 0, 0, 0)"
    assert "_model" not in game.__dict__
    with pytest.raises(ValueError, match="Method 4.2.2 plans on the dense model: up to 1024 states"):
        learn("4.2.2", demo, 0)
    with pytest.raises(ValueError, match="up to 1024 states as JSON"):
        api.model(slots=6)


def test_the_six_slot_optimal_goal_share_is_the_renewal_formula():
    """One goal step per cycle and ``d(x)`` steps back from a uniform start: ``1 / (1 + E d)``, with
    ``d`` the fewest actions that clear the table (1 with a large ball, else one per object)."""
    from lor_sim.experiments.tables.table1 import goal_fraction_ceiling

    game = Game(6)
    d = [1 if "B" in game.contents(x) else sum(c != "0" for c in game.contents(x)) for x in game.non_empty_states]
    assert goal_fraction_ceiling(GAMMA, game) == pytest.approx(1 / (1 + np.mean(d)), abs=1e-12)


@pytest.mark.parametrize("argv, message", [
    (["learn", "--method", "4.1.3", "--slots", "2"], "the demonstration is of the game of 3 slots"),
    (["learn", "--method", "4.1.3", "--kinds", "B", "c"], "not of the game of 3 slots, kinds B c"),
    (["record-demo", "--slots", "0"], "expected a number of slots from 1 to 6, got 0"),
    (["record-demo", "--kinds", "B", "q"], "unknown object kind 'q'"),
    (["record-demo", "--slots", "3", "--world", "physics", "--kinds", "B", "c"], "the robot's table holds all three kinds"),
    (["record-demo", "--slots", "1", "--world", "physics"], "the robot's table has 2 to 6 slots"),
])
def test_the_cli_refuses_another_game_with_one_error_line_and_writes_nothing(tmp_path, capsys, argv, message):
    from lor_sim.cli import main

    demo = tmp_path / "demo3.json"
    save_demonstration(record_demonstration("optimal", "transitions", 0, task=Game(3)), demo)
    target = tmp_path / "out.json"
    extra = ["--demo", str(demo), "--json", str(target)] if argv[0] == "learn" else ["--out", str(target)]
    assert main(argv + extra) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error:") and message in err[0] and not target.exists()
