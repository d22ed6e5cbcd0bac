"""The pieces of the incremental PolicyWalk (:mod:`lor_sim.mdp.policy_walk_ops`, Method 4.2.2) one by
one: the distinct rows of ``P`` (pairs), the level solver of ``I - gamma P_pi``, the walk's carried
``M``, ``V`` and ``Q`` against dense solves, and its guard against drift.  The chains themselves are
compared with the cached-operator walk in ``test_birl.py``."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.game import Game
from lor_sim.mdp import policy_iteration
from lor_sim.mdp import policy_walk_ops as ops
from lor_sim.mdp.birl import _random_draws, demonstration_counts, log_likelihood_from_counts, reward_levels
from lor_sim.mdp.walk_chain import OperatorWalk, run_walk
from tests.mdp.reference_walk import optimal_demonstration
from tests.mdp.test_birl import TINY_P

GAMMA = 0.9


def game_model(slots: int) -> np.ndarray:
    return np.asarray(Game(slots=slots).transition_matrix(), dtype=float)


def random_policy(pairs: ops.PairRows, rng: np.random.Generator) -> np.ndarray:
    """A random pair per state, ``pi[x]``."""
    return pairs.start + (rng.random(pairs.start.size) * (pairs.stop - pairs.start)).astype(int)


def system(P: np.ndarray, pairs: ops.PairRows, pi: np.ndarray) -> np.ndarray:
    """``I - gamma P_pi`` densely."""
    x = np.arange(P.shape[1])
    return np.eye(P.shape[1]) - GAMMA * P[pairs.action[pi], x]


@pytest.mark.parametrize("slots", [1, 2, 3, 4])
def test_pairs_are_the_distinct_rows_of_each_state_and_apply_is_p_v(slots):
    P = game_model(slots)
    game = Game(slots=slots)
    pairs = ops.PairRows(P, GAMMA)
    nxt = game.successors()
    distinct = [1] + [len(set(nxt[:, x])) for x in range(1, game.n_states)]  # the restart row is one
    np.testing.assert_array_equal(pairs.stop - pairs.start, distinct)
    for x in range(game.n_states):
        for a in range(game.n_actions):
            u = pairs.pair_of[x, a]
            assert pairs.state[u] == x and pairs.action[u] <= a
            np.testing.assert_array_equal(P[a, x], P[pairs.action[u], x])
    assert pairs.multiplicity.sum() == game.n_states * game.n_actions
    V = np.random.default_rng(slots).normal(size=game.n_states)
    np.testing.assert_allclose(pairs.apply(V), GAMMA * P[pairs.action, pairs.state] @ V, atol=1e-12)
    np.testing.assert_allclose(pairs.matrix(), GAMMA * P[pairs.action, pairs.state], atol=0)


def test_pairs_of_a_dense_model_and_of_terminal_rows():
    rng = np.random.default_rng(0)
    P = rng.random((3, 5, 5))
    P[1] = P[0]  # action 1 repeats action 0 everywhere
    P /= P.sum(axis=2, keepdims=True)
    P[2, 3] = 0.0  # a terminal pair
    pairs = ops.PairRows(P, GAMMA)
    assert pairs.n_pairs == 10 and (pairs.pair_of[:, 1] == pairs.pair_of[:, 0]).all()
    V = rng.normal(size=5)
    np.testing.assert_allclose(pairs.apply(V), GAMMA * P[pairs.action, pairs.state] @ V, atol=1e-12)


@pytest.mark.parametrize("slots", [2, 3, 4])
def test_the_level_solver_inverts_the_games_policies(slots):
    P = game_model(slots)
    pairs = ops.PairRows(P, GAMMA)
    rng = np.random.default_rng(slots)
    for _ in range(5):
        pi = random_policy(pairs, rng)
        levels = ops.LevelSystem(pairs, pi)
        assert levels.ok
        A = system(P, pairs, pi)
        np.testing.assert_allclose(levels.inverse(), np.linalg.inv(A), atol=1e-11)
        b = rng.normal(size=P.shape[1])
        np.testing.assert_allclose(levels.solve(b), np.linalg.solve(A, b), atol=1e-11)


def test_the_level_solver_refuses_cycles():
    pairs = ops.PairRows(TINY_P, GAMMA)  # every row dense: too many dense rows
    assert not ops.LevelSystem(pairs, pairs.start).ok
    P = np.zeros((1, 3, 3))
    P[0, [0, 1, 2], [1, 2, 0]] = 1.0  # a 3-cycle of single entries
    assert not ops.LevelSystem(ops.PairRows(P, GAMMA), np.arange(3)).ok


def walked(slots: int, n_steps: int = 600, seed: int = 0):
    """The incremental walk (:class:`~lor_sim.mdp.policy_walk_ops.StateRewardWalk` in the loop of
    :func:`~lor_sim.mdp.walk_chain.run_walk`) on the game of ``slots`` slots from 500 pairs of the
    optimal policy: ``(run_walk's Walk, the walker at the end, counts)``."""
    game = Game(slots=slots)
    P, n, n_actions = game_model(slots), game.n_states, game.n_actions
    states, actions = optimal_demonstration(P, game.reward_vector(), GAMMA, 500,
                                            np.array(game.non_empty_states), np.random.default_rng(seed))
    counts = demonstration_counts(states, actions, n, n_actions)
    draws = _random_draws(np.random.default_rng(seed), n, n_steps)
    levels, k0 = reward_levels(10.0, 1.0), np.full(n, 10)
    walker = ops.StateRewardWalk(P, GAMMA, levels[k0], counts, 1.0)
    operators = OperatorWalk(P, GAMMA, levels[k0], (n,), lambda Q: log_likelihood_from_counts(Q, counts, 1.0))
    walk = run_walk(walker, levels, k0, draws, None, (n,),
                    lambda r, policy: log_likelihood_from_counts(operators.q_of(policy, r), counts, 1.0))
    return walk, walker, counts


@pytest.mark.parametrize("small", [True, False])
def test_the_carried_values_are_the_policys_exactly(small, monkeypatch):
    """After a walk, ``pi`` is optimal for ``r`` and ``M``, ``V``, ``Q`` are those of ``pi``."""
    if not small:
        monkeypatch.setattr(ops, "DENSE_OPERATOR_LIMIT", 0)
        monkeypatch.setattr(ops, "LOW_RANK_CAP", 4)
    P = game_model(3)
    result, walk, _ = walked(3)
    chain = result.chain
    assert walk.small == small and walk.n_inversions >= 1
    np.testing.assert_array_equal(walk.r, chain[-1])
    A = system(P, walk.pairs, walk.pi)
    M = walk.MT0.T + (walk.UT[: walk.K].T @ walk.WT[:, : walk.K].T if walk.K else 0.0)
    np.testing.assert_allclose(M, np.linalg.inv(A), atol=1e-10)
    V = np.linalg.solve(A, walk.r)
    Q = walk.r[walk.pairs.state] + GAMMA * P[walk.pairs.action, walk.pairs.state] @ V
    np.testing.assert_allclose(walk.Q, Q, atol=1e-10)
    solved = policy_iteration(P, walk.r, GAMMA, atol=ops.GREEDY_TOLERANCE)
    np.testing.assert_allclose(walk.expand(walk.Q), solved.Q, atol=1e-9)
    # the policy carried at the MAP step is optimal for the MAP reward
    best = chain[result.map_step]
    solved = policy_iteration(P, best, GAMMA, atol=ops.GREEDY_TOLERANCE)
    Q_there = policy_iteration(P, best, GAMMA, policy0=result.map_policy, atol=ops.GREEDY_TOLERANCE)
    assert Q_there.iterations == 1
    np.testing.assert_allclose(Q_there.Q, solved.Q, atol=1e-9)


def test_a_drifting_inverse_is_caught_and_inverted_afresh():
    P = game_model(2)
    walk = walked(2, n_steps=50)[1]
    inversions = walk.n_inversions
    walk.MT0 += 1e-6  # as if round-off had piled up
    walk._refresh()
    assert walk.n_inversions == inversions + 1
    np.testing.assert_allclose(walk.MT0.T, np.linalg.inv(system(P, walk.pairs, walk.pi)), atol=1e-12)
