"""The game as data: the generalised rules against hand-written cases, the model's properties,
and the paper's game bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lor_sim  # noqa: F401  (registers the envs)
from lor_sim.game import labels, rules
from lor_sim.game.env import RecyclingEnv
from lor_sim.game.spec import MAX_SLOTS, PAPER_GAME, Game, GameError, game_from_dict


def step(game: Game, state: str, action: str) -> str:
    nxt = game.outcome(game.state_index(state), game.action_index(action))
    return game.states[nxt]


def rules_by_hand(game: Game, state: int, action: int) -> int:
    """The rules of :mod:`lor_sim.game.spec` for one non-empty state, written out slot by slot:
    the oracle of the game's vectorised successor table."""
    contents = list(game.contents(state))
    verb, slot = "TKG"[action // game.slots], action % game.slots
    here = contents[slot]
    if verb == "T" and here == "B":
        return 0
    if (verb == "G" and here == "c") or (verb == "K" and here == "b" and all(c == "0" for c in contents[:slot])):
        contents[slot] = "0"
    return game.state_of(*contents)


def test_the_default_game_is_the_papers_bit_for_bit():
    assert Game() == PAPER_GAME and PAPER_GAME.is_paper and Game(2, ("b", "c", "B")).is_paper
    assert PAPER_GAME.states == labels.STATES and PAPER_GAME.actions == ("TL", "TR", "KL", "KR", "GL", "GR")
    P, r = PAPER_GAME.transition_matrix(), PAPER_GAME.reward_vector()
    assert np.array_equal(P, rules.transition_matrix()) and np.array_equal(r, rules.reward_vector())
    # the paper's rules, written out: the index 4 * left + right
    assert PAPER_GAME.state_index("(c, b)") == 4 * 2 + 3
    assert step(PAPER_GAME, "(c, b)", "KR") == "(c, b)"  # the left box blocks the right kick
    assert step(PAPER_GAME, "(0, b)", "KR") == "(0, 0)"
    assert step(PAPER_GAME, "(b, B)", "KL") == "(0, B)"
    assert step(PAPER_GAME, "(c, B)", "TR") == "(0, 0)"
    assert step(PAPER_GAME, "(c, c)", "GR") == "(c, 0)"
    assert step(PAPER_GAME, "(B, b)", "GL") == "(B, b)"


def test_one_slot():
    game = Game(1)
    assert game.states == ("(0)", "(B)", "(c)", "(b)") and game.actions == ("T1", "K1", "G1")
    expected = {("(B)", "T1"): "(0)", ("(B)", "K1"): "(B)", ("(B)", "G1"): "(B)",
                ("(c)", "T1"): "(c)", ("(c)", "K1"): "(c)", ("(c)", "G1"): "(0)",
                ("(b)", "T1"): "(b)", ("(b)", "K1"): "(0)", ("(b)", "G1"): "(b)"}
    for (state, action), nxt in expected.items():
        assert step(game, state, action) == nxt, (state, action)


def test_three_slots_every_kick_blocked_and_unblocked():
    game = Game(3)
    assert game.n_states == 64 and game.n_actions == 9
    assert game.actions == ("T1", "T2", "T3", "K1", "K2", "K3", "G1", "G2", "G3")
    assert game.state_index("(B, c, 0)") == 1 * 16 + 2 * 4 + 0
    # unblocked: nothing on any slot to the left
    assert step(game, "(b, b, b)", "K1") == "(0, b, b)"
    assert step(game, "(0, b, c)", "K2") == "(0, 0, c)"
    assert step(game, "(0, 0, b)", "K3") == "(0, 0, 0)"
    # blocked by any object on a slot to the left, adjacent or not, of any kind
    for left in ("B", "c", "b"):
        assert step(game, f"({left}, b, 0)", "K2") == f"({left}, b, 0)"
        assert step(game, f"({left}, 0, b)", "K3") == f"({left}, 0, b)"
        assert step(game, f"(0, {left}, b)", "K3") == f"(0, {left}, b)"
    # a kick of anything but a small ball changes nothing
    assert step(game, "(B, c, 0)", "K1") == "(B, c, 0)" and step(game, "(0, c, 0)", "K2") == "(0, c, 0)"
    # touching a large ball empties the whole table, wherever it lies; touching anything else does nothing
    assert step(game, "(c, b, B)", "T3") == "(0, 0, 0)" and step(game, "(B, c, b)", "T1") == "(0, 0, 0)"
    assert step(game, "(c, b, B)", "T1") == "(c, b, B)"
    # a grasp drops a box in the container, whatever lies around it
    assert step(game, "(b, c, B)", "G2") == "(b, 0, B)" and step(game, "(b, c, B)", "G1") == "(b, c, B)"


def test_four_slots():
    game = Game(4)
    assert game.n_states == 256 and game.actions[-1] == "G4"
    assert step(game, "(0, 0, 0, b)", "K4") == "(0, 0, 0, 0)"
    assert step(game, "(c, 0, 0, b)", "K4") == "(c, 0, 0, b)"
    assert step(game, "(c, 0, 0, b)", "G1") == "(0, 0, 0, b)"
    assert step(game, "(b, b, b, b)", "K1") == "(0, b, b, b)"
    assert step(game, "(b, b, b, b)", "K2") == "(b, b, b, b)"
    assert step(game, "(c, c, B, c)", "T3") == "(0, 0, 0, 0)"
    assert step(game, "(c, c, B, c)", "G4") == "(c, c, B, 0)"


@pytest.mark.parametrize("slots", range(1, 5))
def test_model_properties(slots):
    game = Game(slots)
    P, r = game.transition_matrix(), game.reward_vector()
    assert P.shape == (3 * slots, 4 ** slots, 4 ** slots) and not P.flags.writeable
    np.testing.assert_allclose(P.sum(axis=-1), 1.0)
    assert (P >= 0).all() and r[0] == 10 and (r[1:] == -1).all()
    # from the empty table: uniform over the non-empty states; elsewhere deterministic, as outcome says
    assert np.allclose(P[:, 0, 1:], 1 / (game.n_states - 1)) and (P[:, 0, 0] == 0).all()
    nxt = game.successors()
    for x in game.non_empty_states:
        for a in range(game.n_actions):
            assert P[a, x, nxt[a, x]] == 1.0 and nxt[a, x] == game.outcome(x, a) == rules_by_hand(game, x, a)
    # labels round trip; an action never adds an object
    for x, label in enumerate(game.states):
        assert game.state_index(label) == x and game.state_of(*game.contents(x)) == x
        assert game.state_index(label.replace(" ", "")) == x
    count = np.array([sum(c != "0" for c in game.contents(x)) for x in range(game.n_states)])
    assert (count[nxt[:, 1:]] <= count[None, 1:]).all()


def test_kinds_left_out():
    game = Game(3, ("c", "b"))
    assert game.objects == ("0", "c", "b") and game.n_states == 27
    assert step(game, "(c, 0, b)", "K3") == "(c, 0, b)" and step(game, "(c, 0, b)", "G1") == "(0, 0, b)"
    assert Game(2, "bc").kinds == ("c", "b")  # the canonical order whatever the order given
    assert not Game(2, ("B", "c")).is_paper


@pytest.mark.parametrize("bad, match", [
    ({"slots": 0}, "slots must be an integer from 1"), ({"slots": MAX_SLOTS + 1}, "slots must be"),
    ({"slots": 2.0}, "slots must be"), ({"slots": True}, "slots must be"),
    ({"kinds": ("B", "x")}, "unknown object kind 'x'"), ({"kinds": ()}, "at least one object kind"),
    ({"kinds": ("B", "B")}, "repeat"),
])
def test_bad_specifications_are_refused(bad, match):
    with pytest.raises(GameError, match=match):
        Game(**bad)


def test_the_specification_as_a_file_records_it():
    game = Game(4, ("B", "b"))
    assert game_from_dict(game.to_dict()) == game and game_from_dict({}) == PAPER_GAME
    with pytest.raises(GameError, match="demo.json: field 'game': slots must be"):
        game_from_dict({"slots": 9}, "demo.json")
    with pytest.raises(GameError, match="unexpected field 'size'"):
        game_from_dict({"size": 3}, "demo.json")
    with pytest.raises(KeyError, match="unknown state label '\\(B, c\\)' in the game of 3 slots"):
        Game(3).state_index("(B, c)")
    with pytest.raises(KeyError, match="unknown action 'KL' in the game of 3 slots"):
        Game(3).action_index("KL")


def test_the_env_takes_the_game_and_samples_its_model():
    env = gym.make("lor_sim/Recycling-v0", slots=3)
    assert env.observation_space.n == 64 and env.action_space.n == 9
    x, info = env.reset(seed=5)
    P = Game(3).transition_matrix()
    rng = np.random.default_rng(0)
    for _ in range(300):
        a = int(rng.integers(9))
        y, reward, *_ , info = env.step(a)
        assert P[a, x, y] > 0 and reward == (10 if x == 0 else -1) and info["label"] == Game(3).states[y]
        x = y
    with pytest.raises(ValueError, match=r"out of range 0..8 \(T1, T2"):
        env.step(9)


def test_the_env_restarts_exactly_as_the_dense_model_samples():
    """From the empty table, the env's draw equals the inverse CDF of ``P[a, 0, :]``."""
    for slots in (2, 3):
        env = RecyclingEnv(slots=slots)
        cdf = np.cumsum(Game(slots).transition_matrix(), axis=-1)
        env.reset(seed=3)
        for _ in range(400):
            env._state = 0
            state_before = env.np_random.bit_generator.state
            y = env.step(1)[0]
            env.np_random.bit_generator.state = state_before
            u = env.np_random.random()
            assert y == min(int((cdf[1, 0] <= u).sum()), Game(slots).n_states - 1)
