"""Method 4.2.2 with a state-action reward ``R[x, a]`` (§6's action level): as exact as with ``r[x]``.

The same checks as ``test_birl.py`` on the same 3-state, 2-action MDP, now with its six
reward coordinates on a 3-level grid (729 points, enumerable): the exact posterior, the
kernel's detailed balance, the chain's moves as draws from the kernel, warm start
against solving from scratch.  With 729 points a 200k-step chain cannot tell the
classic boundary bug from the right law, so the convergence test also runs on a
one-state, three-action MDP on a 5-level grid (125 points), where it can.  Then the
game: what ``R[x, a]`` copies that ``r[x]`` cannot.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lor_sim.game import ACTIONS, STATES, reward_vector, state_index, transition_matrix
from lor_sim.lor.experts import side_first_policy
from lor_sim.mdp import (
    greedy_policy,
    optimal_actions,
    policy_evaluation,
    policy_iteration,
    state_action_bellman_q,
    value_iteration,
)
from lor_sim.mdp.birl import (
    log_posterior,
    policy_walk,
    reward_shape,
)
from lor_sim.mdp.walk_chain import state_action_q_operator as _state_action_q_operator
from tests.mdp.exact_posterior import enumerate_posterior, policywalk_kernel
from tests.mdp.test_birl import TINY_ACTIONS, TINY_P, TINY_STATES, asymptotic_covariance

GAMMA, ALPHA, R_MAX, DELTA = 0.5, 1.0, 1.0, 1.0
SHAPE = (3,) * 6  # three levels for each of the 3 x 2 coordinates
SETUPS = {
    "3 states x 2 actions, 729 points": dict(P=TINY_P, states=TINY_STATES, actions=TINY_ACTIONS, r_max=1.0),
    "1 state x 3 actions, 125 points": dict(P=np.ones((3, 1, 1)), states=np.zeros(4, int),
                                            actions=np.array([0, 0, 1, 2]), r_max=2.0),
}


def exact(setup=SETUPS["3 states x 2 actions, 729 points"]):
    return enumerate_posterior(setup["P"], setup["states"], setup["actions"], GAMMA, ALPHA, r_max=setup["r_max"],
                               delta=DELTA, reward="state-action")


def walk(seed: int, setup=SETUPS["3 states x 2 actions, 729 points"], **options):
    params = dict(n_steps=5_000, r_max=setup["r_max"], delta=DELTA, reward="state-action") | options
    return policy_walk(setup["P"], setup["states"], setup["actions"], GAMMA, ALPHA, np.random.default_rng(seed),
                       **params)


def shape_of(setup) -> tuple[int, ...]:
    return (int(2 * setup["r_max"] / DELTA) + 1,) * (setup["P"].shape[0] * setup["P"].shape[1])


def grid_indices(chain: np.ndarray, setup=SETUPS["3 states x 2 actions, 729 points"]) -> np.ndarray:
    k = np.round((chain.reshape(len(chain), -1) + setup["r_max"]) / DELTA).astype(int)
    return np.ravel_multi_index(k.T, shape_of(setup))


@pytest.fixture(scope="module", params=list(SETUPS))
def long_chain(request):
    setup = SETUPS[request.param]
    return setup, walk(seed=77, setup=setup, n_steps=200_000, burn_in=1_000)


# --------------------------------------------------------------------- solvers with R[x, a]


def _value_iteration_reference(P, R, gamma, sweeps=2000):
    """Plain value iteration over ``R[x, a]`` (the operator of eq. 1b swept until it stands)."""
    Q = np.zeros_like(R)
    for _ in range(sweeps):
        Q = state_action_bellman_q(P, R, gamma, Q.max(axis=-1))
    return Q.max(axis=-1), Q


def test_state_action_solvers_agree_and_reduce_to_the_state_reward():
    rng = np.random.default_rng(0)
    R = rng.normal(size=(3, 2))
    V_vi, Q_vi = _value_iteration_reference(TINY_P, R, GAMMA)
    solved = policy_iteration(TINY_P, R, GAMMA)
    np.testing.assert_allclose(solved.Q, Q_vi, atol=1e-8)
    np.testing.assert_allclose(solved.V, V_vi, atol=1e-8)
    # A reward that ignores the action is the state reward.
    r = rng.normal(size=3)
    np.testing.assert_allclose(policy_iteration(TINY_P, np.repeat(r[:, None], 2, axis=1), GAMMA).Q,
                               value_iteration(TINY_P, r, GAMMA)[1], atol=1e-8)
    with pytest.raises(ValueError, match="shape"):
        policy_iteration(TINY_P, np.zeros((3, 3)), GAMMA)


def test_the_linear_operator_is_q_of_each_unit_reward():
    P = transition_matrix()
    policy = side_first_policy("R")
    L = _state_action_q_operator(P, 0.9, policy)
    R = np.random.default_rng(1).normal(size=(16, 6))
    V = policy_evaluation(P, R[np.arange(16), policy], 0.9, policy)
    np.testing.assert_allclose((R.ravel() @ L).reshape(16, 6), state_action_bellman_q(P, R, 0.9, V), atol=1e-10)


# --------------------------------------------------------------------- exact posterior


def test_the_grid_is_every_reward_r_x_a():
    rewards, log_post = exact()
    assert rewards.shape == (3**6, 3, 2) and reward_shape("state-action", 3, 2) == (3, 2)
    assert math.isclose(np.exp(log_post).sum(), 1.0, rel_tol=1e-12)
    # C order of the flattened coordinates x * n_actions + a
    k = np.array(np.unravel_index(np.arange(3**6), SHAPE)).T
    np.testing.assert_array_equal(rewards.reshape(3**6, -1), k - 1.0)
    unnormalised = np.array([log_posterior(TINY_P, r, GAMMA, ALPHA, TINY_STATES, TINY_ACTIONS) for r in rewards[:5]])
    np.testing.assert_allclose(np.diff(unnormalised), np.diff(log_post[:5]), atol=1e-10)


@pytest.mark.slow  # a long chain / many arm poses: CI's slow run
def test_chain_frequencies_converge_to_the_enumerated_posterior(long_chain):
    """As for the state reward: TV within three times its CLT expectation, and the
    chi-square statistic of the frequencies (``points - 1`` degrees of freedom) below its
    0.999 quantile; on the 125-point grid both have the power to see the boundary bug
    (proposing among the valid neighbours only)."""
    setup, result = long_chain
    shape = shape_of(setup)
    _, log_post = exact(setup)
    p = np.exp(log_post)
    K = policywalk_kernel(log_post.reshape(shape))
    gamma = asymptotic_covariance(K, p)
    precision = np.linalg.pinv(gamma, rcond=1e-10, hermitian=True)
    samples = grid_indices(result.chain[result.burn_in:], setup)
    n = samples.size
    freq = np.bincount(samples, minlength=p.size) / n

    def statistic(law):
        return n * (law - p) @ precision @ (law - p)

    df = p.size - 1
    chi2_999 = df * (1 - 2 / (9 * df) + 3.09 * math.sqrt(2 / (9 * df))) ** 3
    tv_tolerance = 3 * 0.5 * np.sum(np.sqrt(2 / np.pi) * np.sqrt(np.diag(gamma) / n))
    assert 0.5 * np.abs(freq - p).sum() < tv_tolerance
    assert statistic(freq) < chi2_999

    if p.size <= 125:
        k = np.array(list(np.ndindex(shape)))
        valid_moves = np.sum((k > 0).astype(int) + (k < shape[0] - 1), axis=1)
        wrong = p * valid_moves / np.sum(p * valid_moves)
        assert 0.5 * np.abs(wrong - p).sum() > tv_tolerance
        assert statistic(wrong) > 3 * chi2_999


@pytest.mark.slow  # the long chain: CI's slow run
def test_kernel_satisfies_detailed_balance_and_the_chain_follows_it(long_chain):
    setup, result = long_chain
    _, log_post = exact(setup)
    p = np.exp(log_post)
    K = policywalk_kernel(log_post.reshape(shape_of(setup)))
    flow = p[:, None] * K
    np.testing.assert_allclose(flow, flow.T, atol=1e-15, rtol=1e-10)
    np.testing.assert_allclose(K.sum(axis=1), 1.0, atol=1e-12)
    g = grid_indices(result.chain, setup)
    counts = np.zeros_like(K)
    np.add.at(counts, (g[:-1], g[1:]), 1.0)
    visits = counts.sum(axis=1)
    sd = np.sqrt(np.maximum(visits[:, None] * K * (1 - K), 1e-12))
    z = np.where(K > 0, (counts - visits[:, None] * K) / sd, 0.0)
    assert np.all(counts[K == 0] == 0)
    assert np.abs(z).max() < 5.5  # ~5000 cells with K > 0: a false alarm has chance ~2e-4


def test_trace_and_results_have_the_state_action_shape():
    result = walk(seed=3, n_steps=600)
    assert result.reward == "state-action" and result.chain.shape == (600, 3, 2)
    assert result.map_reward.shape == (3, 2) and result.mean_reward.shape == (3, 2)
    for t in range(0, 600, 61):
        expected = log_posterior(TINY_P, result.chain[t], GAMMA, ALPHA, TINY_STATES, TINY_ACTIONS)
        assert result.log_posterior_trace[t] == pytest.approx(expected, abs=1e-9)
    np.testing.assert_array_equal(result.map_policy, greedy_policy(policy_iteration(TINY_P, result.map_reward,
                                                                                    GAMMA).Q))


def test_warm_start_gives_the_same_chain_as_solving_from_scratch():
    warm, cold = walk(seed=11, n_steps=3_000), walk(seed=11, n_steps=3_000, warm_start=False)
    np.testing.assert_array_equal(warm.chain, cold.chain)
    assert 0 < warm.n_policy_iterations < cold.n_policy_iterations


def test_bad_reward_kind_and_start_are_refused():
    with pytest.raises(ValueError, match="reward kind"):
        walk(seed=0, n_steps=10, reward="action")
    with pytest.raises(ValueError, match=r"r0 must have shape \(3, 2\)"):
        walk(seed=0, n_steps=10, r0=np.zeros(3))
    with pytest.raises(ValueError, match=r"r0\[\(1, 0\)\]"):
        walk(seed=0, n_steps=10, r0=np.array([[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]]))


# --------------------------------------------------------------------- the game: action level


def test_no_state_reward_tells_the_touches_in_B_B_apart():
    """(B, B): TL and TR both clear the table, so Q*(x, TL; r) = Q*(x, TR; r) for every r[x]."""
    P, bb = transition_matrix(), state_index("(B, B)")
    rng = np.random.default_rng(5)
    for _ in range(20):
        _, Q = value_iteration(P, rng.uniform(-10, 10, size=16), 0.9)
        assert Q[bb, ACTIONS.index("TL")] == Q[bb, ACTIONS.index("TR")]


@pytest.mark.parametrize("reward, copied", [("state", "TL"), ("state-action", "TR")])
def test_the_right_first_touch_is_copied_only_with_a_state_action_reward(reward, copied):
    P = transition_matrix()
    xs = np.arange(16)
    demo = side_first_policy("R")
    result = policy_walk(P, xs, demo[xs], 0.9, 1.0, np.random.default_rng(0), n_steps=20_000, reward=reward)
    _, Q = value_iteration(P, reward_vector(), 0.9)
    assert optimal_actions(Q)[xs, result.map_policy].all()  # optimal for the true task either way
    assert ACTIONS[result.map_policy[state_index("(B, B)")]] == copied, STATES
