"""The peer IRL (irl-maxent's MaxEnt and causal MaxEnt) on a 4x4 gridworld, and the grading
of policies against a true reward.

The gridworld: states ``4 * row + column``, actions up, down, left, right (a move into the
wall stays), the goal ``15`` (reward 1) sends every action back to the start ``0``;
``gamma = 0.9``.  The demonstrations: 200 chained transitions of an optimal policy that
breaks its ties (right or down) at random, so every state is visited.  Measured at the
defaults (and at ``eps=1e-3``): the recovered reward's greedy policy is optimal in all
visited states (share 1.0, relative return 1.0) for demonstration seeds 0-5, both methods;
the tests ask for 0.9 and 0.95.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

pytest.importorskip("irl_maxent", reason='the peer IRL needs the "peer" extra (irl-maxent)')

from lor_sim.experiments.core.peer_irl import maxent_irl, policy_quality, split_trajectories  # noqa: E402
from lor_sim.mdp import optimal_actions, policy_iteration, value_iteration  # noqa: E402

SIDE, START, GOAL, GAMMA = 4, 0, 15, 0.9
MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))  # up, down, left, right
FAST = {"eps": 1e-3}
"""A looser stop of the gradient ascent for the tests that do not grade the reward (5x faster)."""


def gridworld() -> tuple[np.ndarray, np.ndarray]:
    n = SIDE * SIDE
    P = np.zeros((len(MOVES), n, n))
    for state in range(n):
        row, column = divmod(state, SIDE)
        for action, (d_row, d_column) in enumerate(MOVES):
            if state == GOAL:
                P[action, state, START] = 1.0
                continue
            to_row = min(max(row + d_row, 0), SIDE - 1)
            to_column = min(max(column + d_column, 0), SIDE - 1)
            P[action, state, SIDE * to_row + to_column] = 1.0
    goal_state_reward = np.zeros(n)
    goal_state_reward[GOAL] = 1.0
    return P, goal_state_reward


P, R = gridworld()
START_DISTRIBUTION = np.eye(SIDE * SIDE)[START]


def optimal_demonstrations(n: int = 200, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    _, Q = value_iteration(P, R, GAMMA)
    optimal = optimal_actions(Q)
    rng = np.random.default_rng(seed)
    x, a, y, state = [], [], [], START
    for _ in range(n):
        action = int(rng.choice(np.flatnonzero(optimal[state])))
        successor = int(np.flatnonzero(P[action, state])[0])
        x.append(state), a.append(action), y.append(successor)
        state = successor
    return np.array(x), np.array(a), np.array(y)


X, A, Y = optimal_demonstrations()


@pytest.fixture(scope="module")
def causal_result():
    return maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL])


def test_the_causal_reward_makes_the_demonstrator_optimal(causal_result):
    quality = policy_quality(causal_result.policy, P, R, GAMMA, START_DISTRIBUTION, states=X)
    assert causal_result.method == "maxent-causal"
    assert causal_result.reward.shape == (16,) and causal_result.policy.shape == (16,)
    assert causal_result.trajectories == 29  # 200 transitions, an episode ends at each goal visit
    assert quality["optimal_share"] >= 0.9, quality  # measured 1.0
    assert quality["relative_return"] >= 0.95, quality  # measured 1.0
    assert causal_result.reward.argmax() == GOAL
    assert causal_result.wall_s > 0
    assert "float" not in vars(np)  # the np.float alias irl_maxent 0.1.0 needs is gone again


def test_the_plain_maxent_reward_makes_the_demonstrator_optimal():
    result = maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL], causal=False, **FAST)
    quality = policy_quality(result.policy, P, R, GAMMA, START_DISTRIBUTION, states=X)
    assert result.method == "maxent"
    assert quality["optimal_share"] >= 0.9, quality  # measured 1.0


def test_two_calls_recover_identical_rewards():
    first = maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL], **FAST)
    second = maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL], **FAST)
    np.testing.assert_array_equal(first.reward, second.reward)
    np.testing.assert_array_equal(first.policy, second.policy)
    uniform = [maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL], init="uniform", seed=3, **FAST).reward
               for _ in range(2)]
    np.testing.assert_array_equal(uniform[0], uniform[1])


def test_the_optimal_policy_scores_one_and_a_bad_one_less():
    _, Q = value_iteration(P, R, GAMMA)
    best = policy_quality(Q.argmax(axis=1), P, R, GAMMA, START_DISTRIBUTION)
    assert best["optimal_share"] == 1.0
    assert best["relative_return"] == pytest.approx(1.0)
    assert best["return"] == pytest.approx(best["optimal_return"])
    always_up = policy_quality(np.zeros(16, dtype=int), P, R, GAMMA, START_DISTRIBUTION)
    assert always_up["optimal_share"] < 0.5
    assert always_up["relative_return"] < 0.0  # it never reaches the goal: worse than random
    assert always_up["return"] == 0.0
    scrambled = policy_quality(np.random.default_rng(0).integers(0, 4, 16), P, R, GAMMA, START_DISTRIBUTION)
    assert scrambled["relative_return"] < best["relative_return"]


def test_policy_quality_grades_a_state_action_reward():
    R_xa = np.repeat(R[:, None], 4, axis=1)
    R_xa[:, 0] -= 0.05  # moving up costs a little everywhere
    solved = policy_iteration(P, R_xa, GAMMA)
    best = policy_quality(solved.policy, P, R_xa, GAMMA, START_DISTRIBUTION)
    assert best["optimal_share"] == 1.0 and best["relative_return"] == pytest.approx(1.0)
    assert best["optimal_return"] == pytest.approx(START_DISTRIBUTION @ solved.V)
    always_up = policy_quality(np.zeros(16, dtype=int), P, R_xa, GAMMA, START_DISTRIBUTION)
    assert always_up["return"] == pytest.approx(-0.05 / (1 - GAMMA))
    assert always_up["optimal_share"] == 0.0
    with pytest.raises(ValueError, match=r"R_true must be .* got \(16, 3\)"):
        policy_quality(solved.policy, P, R_xa[:, :3], GAMMA, START_DISTRIBUTION)


def test_transitions_that_do_not_chain_become_separate_trajectories():
    x, a, y = np.array([0, 1, 5, 10, 2]), np.array([3, 1, 1, 0, 3]), np.array([1, 5, 9, 6, 3])
    assert split_trajectories(x, a, y) == [[(0, 3, 1), (1, 1, 5), (5, 1, 9)], [(10, 0, 6)], [(2, 3, 3)]]


def test_an_episode_ends_at_a_terminal_state_and_its_exit_is_dropped():
    x, a, y = np.array([11, 15, 0, 1]), np.array([1, 0, 3, 3]), np.array([15, 0, 1, 2])
    assert split_trajectories(x, a, y, terminal=[15]) == [[(11, 1, 15)], [(0, 3, 1), (1, 3, 2)]]


def test_no_terminal_state_is_an_error_not_an_endless_loop():
    with pytest.raises(ValueError, match="needs terminal states"):
        maxent_irl(P, X, A, Y, GAMMA)
    trapped = P.copy()
    trapped[:, 5] = 0.0
    trapped[:, 5, 5] = 1.0  # state 5 never leaves
    with pytest.raises(ValueError, match=r"reachable from states \[5\]"):
        maxent_irl(trapped, X, A, Y, GAMMA, terminal=[GOAL])


def test_a_missing_irl_maxent_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "irl_maxent", None)  # any import of it now fails
    with pytest.raises(ImportError, match=r"pip install -e '\.\[peer\]'"):
        maxent_irl(P, X, A, Y, GAMMA, terminal=[GOAL])
