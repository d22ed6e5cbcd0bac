"""Demonstrators with a style: optimal for the true task, left- or right-first where optimal
actions tie; and any policy file as the demonstrator."""

import json

import numpy as np
import pytest

from lor_sim.game import ACTIONS, STATES, reward_vector, state_index, transition_matrix
from lor_sim.lor.experts import (
    EXPERT_NAMES,
    expert_policy,
    optimal_policy,
    record_demonstration,
    side_first_policy,
    tied_states,
    true_optimal_actions,
)
from lor_sim.lor.policy_file import PolicyFileError, load_policy_file
from lor_sim.mdp import value_iteration

STYLED = ("optimal-left-first", "optimal-right-first")


def greedy(expert):
    return np.argmax(expert_policy(expert), axis=1)


def test_the_tie_states_are_read_off_the_solved_q():
    """By hand: the empty table (every action restarts), (B, B) (either touch clears it),
    (c, c) (grasp either box first) and (b, c) (kick left or grasp right first)."""
    assert [STATES[x] for x in tied_states()] == ["(0, 0)", "(B, B)", "(c, c)", "(b, c)"]
    _, Q = value_iteration(transition_matrix(), reward_vector(), 0.9)
    gaps = np.sort(Q, axis=1)[:, -1] - np.sort(Q, axis=1)[:, -2]
    # A tie is exact up to round-off, and every other state's best action is clear by far more.
    assert gaps[list(tied_states())].max() < 1e-9
    assert np.delete(gaps, tied_states()).min() > 0.5


@pytest.mark.parametrize("expert", STYLED)
def test_styled_experts_are_deterministic_and_optimal_for_the_true_task(expert):
    pi = expert_policy(expert)
    assert np.all((pi == 0) | (pi == 1)) and np.allclose(pi.sum(axis=1), 1)
    optimal = true_optimal_actions()
    assert optimal[np.arange(16), greedy(expert)].all()


def test_styles_act_on_their_side_where_optimal_actions_tie():
    left, right = greedy("optimal-left-first"), greedy("optimal-right-first")
    for x in tied_states():
        assert ACTIONS[left[x]][1] == "L" and ACTIONS[right[x]][1] == "R", STATES[x]
    expected = {"(0, 0)": ("TL", "TR"), "(B, B)": ("TL", "TR"), "(c, c)": ("GL", "GR"), "(b, c)": ("KL", "GR")}
    for label, (a_left, a_right) in expected.items():
        x = state_index(label)
        assert (ACTIONS[left[x]], ACTIONS[right[x]]) == (a_left, a_right)
    others = [x for x in range(16) if x not in tied_states()]
    np.testing.assert_array_equal(left[others], right[others])


def test_the_plain_optimal_expert_breaks_ties_to_the_left():
    """Ties to the lowest action index are left actions in this game (TL < TR, KL < GR, GL < GR)."""
    np.testing.assert_array_equal(optimal_policy(), side_first_policy("L"))
    np.testing.assert_array_equal(greedy("optimal"), greedy("optimal-left-first"))


def test_side_first_refuses_an_unknown_side():
    with pytest.raises(ValueError, match="side"):
        side_first_policy("M")


def test_a_styled_demonstration_shows_its_style(tmp_path):
    demo = record_demonstration("optimal-right-first", "transitions", seed=4, steps=300)
    bb = state_index("(B, B)")
    assert demo.expert == "optimal-right-first"
    assert set(demo.a[demo.x == bb]) == {ACTIONS.index("TR")}
    twin = record_demonstration("optimal-left-first", "transitions", seed=4, steps=300)
    # Same seed, same games (common random numbers): both optimal, so every game takes as
    # many steps and starts alike; where the two stand in one state they act alike unless
    # optimal actions tie there.
    assert len(demo) == len(twin)
    np.testing.assert_array_equal(demo.x == 0, twin.x == 0)
    starts = np.flatnonzero(demo.x == 0) + 1
    np.testing.assert_array_equal(demo.x[starts[starts < len(demo)]], twin.x[starts[starts < len(demo)]])
    same_state = demo.x == twin.x
    differ = same_state & (demo.a != twin.a)
    assert differ.any() and set(demo.x[differ]) <= set(tied_states())


def write_policy(path, policy):
    path.write_text(json.dumps({"method": "4.2.2", "policy": {STATES[x]: ACTIONS[a] for x, a in enumerate(policy)}}))
    return path


def test_a_policy_file_is_a_demonstrator(tmp_path):
    policy = side_first_policy("R").copy()
    policy[state_index("(0, 0)")] = ACTIONS.index("GR")  # any action restarts the game
    policy[state_index("(B, c)")] = ACTIONS.index("GR")  # not optimal: the box first, then the ball
    path = write_policy(tmp_path / "learnt.json", policy)
    np.testing.assert_array_equal(load_policy_file(path), policy)
    np.testing.assert_array_equal(greedy(f"policy:{path}"), policy)
    demo = record_demonstration(f"policy:{path}", "state-actions", seed=0, steps=60)
    np.testing.assert_array_equal(demo.a, policy[demo.x])
    assert not true_optimal_actions()[state_index("(B, c)"), policy[state_index("(B, c)")]]


def test_a_policy_file_that_is_not_one_is_one_clear_error(tmp_path):
    bad = tmp_path / "demo.json"
    bad.write_text(json.dumps(record_demonstration("optimal", "states", seed=0, steps=5).to_dict()))
    with pytest.raises(PolicyFileError, match="demo.json.*'policy' field"):
        expert_policy(f"policy:{bad}")
    with pytest.raises(PolicyFileError, match="no such file"):
        expert_policy(f"policy:{tmp_path / 'none.json'}")
    with pytest.raises(PolicyFileError, match="give a file"):
        expert_policy("policy:")
    with pytest.raises(ValueError, match="unknown expert 'sloppy'"):
        expert_policy("sloppy")
    assert set(EXPERT_NAMES) == {"optimal", "suboptimal", *STYLED}
