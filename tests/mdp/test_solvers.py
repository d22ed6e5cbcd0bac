import numpy as np
import pytest

from lor_sim import value_iteration
from lor_sim.mdp import (
    FiniteMDP,
    chain_value,
    greedy_policy,
    policy_evaluation,
    policy_iteration,
    q_from_v,
    stationary_distribution,
    value_iteration_result,
)


def two_state_mdp():
    """Hand-solved MDP: state 0 pays 1, state 1 pays 0.

    Action 0 stays, action 1 switches.  With gamma = 0.5 the optimal policy stays in
    0 and switches out of 1: V*(0) = 1 / (1 - 0.5) = 2 and V*(1) = 0 + 0.5 * 2 = 1.
    """
    P = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]]])
    r = np.array([1.0, 0.0])
    return P, r, 0.5


def test_value_iteration_matches_hand_solution():
    P, r, gamma = two_state_mdp()
    V, Q = value_iteration(P, r, gamma)
    np.testing.assert_allclose(V, [2.0, 1.0], atol=1e-9)
    # Q(0, stay) = 1 + .5 * 2, Q(0, switch) = 1 + .5 * 1, Q(1, stay) = .5 * 1, Q(1, switch) = .5 * 2
    np.testing.assert_allclose(Q, [[2.0, 1.5], [0.5, 1.0]], atol=1e-9)
    assert list(greedy_policy(Q)) == [0, 1]


def test_value_iteration_tolerance_bounds_the_error():
    P, r, gamma = two_state_mdp()
    loose = value_iteration_result(P, r, gamma, tol=1e-3)
    assert np.max(np.abs(loose.V - [2.0, 1.0])) <= 1e-3
    tight = value_iteration_result(P, r, gamma, tol=1e-12)
    assert tight.iterations > loose.iterations


def test_policy_evaluation_is_exact_linear_solve():
    P, r, gamma = two_state_mdp()
    V = policy_evaluation(P, r, gamma, np.array([0, 0]))
    np.testing.assert_allclose(V, [2.0, 0.0])
    V = policy_evaluation(P, r, gamma, np.array([1, 1]))
    # V0 = 1 + .5 V1, V1 = .5 V0 -> V0 = 4/3, V1 = 2/3
    np.testing.assert_allclose(V, [4 / 3, 2 / 3])


def test_q_from_v_and_chain_value():
    P, r, gamma = two_state_mdp()
    V = np.array([2.0, 1.0])
    np.testing.assert_allclose(q_from_v(P, r, gamma, V), [[2.0, 1.5], [0.5, 1.0]])
    chain = np.array([[0.0, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(chain_value(chain, r, gamma), [4 / 3, 2 / 3])


def test_policy_iteration_agrees_with_value_iteration_on_random_mdps():
    rng = np.random.default_rng(3)
    for _ in range(5):
        P = rng.random((3, 6, 6))
        P /= P.sum(axis=-1, keepdims=True)
        r = rng.normal(size=6)
        V, _ = value_iteration(P, r, 0.8)
        result = policy_iteration(P, r, 0.8)
        np.testing.assert_allclose(result.V, V, atol=1e-8)


def test_batched_value_iteration_equals_one_by_one():
    rng = np.random.default_rng(4)
    P = rng.random((5, 2, 4, 4))
    P /= P.sum(axis=-1, keepdims=True)
    r = rng.normal(size=(5, 4))
    batch = value_iteration_result(P, r, 0.9).Q
    for i in range(5):
        np.testing.assert_allclose(batch[i], value_iteration(P[i], r[i], 0.9)[1], atol=1e-8)


def test_greedy_ties_lowest_index_or_seeded_random():
    Q = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 2.0]])
    assert list(greedy_policy(Q)) == [0, 1]
    picks = {tuple(greedy_policy(Q, np.random.default_rng(s))) for s in range(40)}
    assert picks == {(0, 1), (0, 2), (1, 1), (1, 2)}
    a = greedy_policy(np.zeros((50, 6)), np.random.default_rng(9))
    b = greedy_policy(np.zeros((50, 6)), np.random.default_rng(9))
    assert np.array_equal(a, b)


def test_stationary_distribution():
    chain = np.array([[0.5, 0.5], [0.25, 0.75]])
    mu = stationary_distribution(chain)
    np.testing.assert_allclose(mu @ chain, mu)
    np.testing.assert_allclose(mu, [1 / 3, 2 / 3])


@pytest.mark.parametrize(
    "P, r, gamma, match",
    [
        (np.ones((2, 3)), np.zeros(3), 0.9, "shape"),
        (np.full((1, 2, 2), 0.5), np.zeros(3), 0.9, r"r must have shape \(2,\)"),
        (np.full((1, 2, 2), 0.5), np.zeros(2), 1.0, "gamma"),
        (np.array([[[0.5, 0.5], [0.2, 0.2]]]), np.zeros(2), 0.9, r"P\[a=0, x=1, :\] sums to 0.4"),
        (np.array([[[np.nan, 1.0], [0.5, 0.5]]]), np.zeros(2), 0.9, r"P\[a=0, x=0, y=0\] = nan"),
        (np.array([[[1.5, -0.5], [0.5, 0.5]]]), np.zeros(2), 0.9, "negative"),
        (np.full((1, 2, 2), 0.5), np.array([0.0, np.inf]), 0.9, r"r\[x=1\] = inf"),
    ],
)
def test_finite_mdp_validation_names_the_culprit(P, r, gamma, match):
    with pytest.raises(ValueError, match=match):
        FiniteMDP(P, r, gamma)


def test_finite_mdp_is_read_only():
    P, r, gamma = two_state_mdp()
    mdp = FiniteMDP(P, r, gamma)
    assert mdp.n_states == 2 and mdp.n_actions == 2
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 0.0


def _random_model(rng, n_states, n_actions, sparsity=0.3):
    P = rng.random((n_actions, n_states, n_states)) * (rng.random((n_actions, n_states, n_states)) < sparsity)
    P[:, np.arange(n_states), rng.integers(0, n_states, n_states)] += 0.1
    P /= P.sum(axis=-1, keepdims=True)
    return P, rng.uniform(-1.0, 1.0, n_states)


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.99])
def test_exact_value_iteration_is_within_tol_of_the_sweeps(gamma):
    """The exact solve gives the sweeps' answer: V within tol, same greedy policy."""
    rng = np.random.default_rng(11)
    for n_states, n_actions in [(1, 1), (2, 3), (5, 2), (16, 6), (40, 4)]:
        P, r = _random_model(rng, n_states, n_actions)
        V, Q = value_iteration(P, r, gamma)
        swept = value_iteration_result(P, r, gamma)
        assert np.max(np.abs(V - swept.V)) <= 1e-10
        assert np.max(np.abs(Q - swept.Q)) <= 1e-10
        np.testing.assert_array_equal(greedy_policy(Q), greedy_policy(swept.Q))
        # the fixed point of eq. (1b): H(Q) = Q
        np.testing.assert_allclose(q_from_v(P, r, gamma, Q.max(axis=1)), Q, atol=1e-9)


def test_exact_value_iteration_keeps_exact_ties_and_loose_tolerance():
    P, r, gamma = two_state_mdp()
    P = np.concatenate([P, P[1:]])  # action 2 duplicates action 1: tied everywhere
    V, Q = value_iteration(P, r, gamma)
    np.testing.assert_array_equal(Q[:, 1], Q[:, 2])
    assert list(greedy_policy(Q)) == [0, 1]
    V, _ = value_iteration(P, r, gamma, tol=1e-3)
    assert np.max(np.abs(V - [2.0, 1.0])) <= 1e-3


def test_value_iteration_matches_pymdptoolbox_when_installed():
    """Same answer as the peer of scripts/bench_solvers.py on random MDPs of 5-60 states."""
    mdp = pytest.importorskip("mdptoolbox.mdp", reason='pymdptoolbox is the "bench" extra: pip install -e ".[bench]"')
    rng = np.random.default_rng(12)
    for n_states in (5, 17, 33, 60):
        for n_actions in (2, 6):
            P, r = _random_model(rng, n_states, n_actions)
            V, Q = value_iteration(P, r, 0.9)
            peer = mdp.PolicyIteration(P, r, 0.9)
            peer.run()
            np.testing.assert_array_equal(greedy_policy(Q), np.array(peer.policy))
            assert np.max(np.abs(V - np.array(peer.V))) <= 1e-10
