"""Bayesian IRL by PolicyWalk (Method 4.2.2): right, not just plausible.

The core checks run on a 3-state, 2-action MDP whose reward grid (5 levels per
state, 125 points) is small enough to enumerate, so the posterior is known exactly.
The recycling game (16 states) is used for the Table-3-style checks.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lor_sim.game import ACTIONS, STATES, Game, outcome, reward_vector, transition_matrix
from lor_sim.mdp import greedy_policy, optimal_actions, policy_walk_ops, value_iteration
from lor_sim.mdp.birl import (
    acceptance_probability,
    birl_from_transitions,
    log_likelihood,
    log_posterior,
    policy_walk,
    reward_levels,
)
from lor_sim.mdp.estimation import estimate_transition_model
from tests.mdp.exact_posterior import enumerate_posterior, policywalk_kernel
from tests.mdp.reference_walk import optimal_demonstration, reference_policy_walk

GAMMA = 0.9

# A tiny MDP: action 0 mostly moves on to the next state (cyclically), action 1
# mostly stays.  gamma = 0.5 and alpha = 1 keep the posterior spread over the grid.
TINY_P = np.array(
    [
        [[0.1, 0.9, 0.0], [0.0, 0.1, 0.9], [0.9, 0.0, 0.1]],
        [[0.8, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]],
    ]
)
TINY = dict(gamma=0.5, alpha=1.0, r_max=2.0, delta=1.0)
TINY_STATES = np.array([0, 1, 2, 0, 1])
TINY_ACTIONS = np.array([0, 0, 1, 0, 1])
TINY_SHAPE = (5, 5, 5)


def tiny_exact():
    rewards, log_post = enumerate_posterior(
        TINY_P, TINY_STATES, TINY_ACTIONS, TINY["gamma"], TINY["alpha"],
        r_max=TINY["r_max"], delta=TINY["delta"],
    )
    return rewards, log_post


def tiny_walk(seed: int, **options):
    params = dict(n_steps=5_000, r_max=TINY["r_max"], delta=TINY["delta"]) | options
    return policy_walk(
        TINY_P, TINY_STATES, TINY_ACTIONS, TINY["gamma"], TINY["alpha"],
        np.random.default_rng(seed), **params,
    )


def grid_indices(chain: np.ndarray) -> np.ndarray:
    """Flat grid index (C order, as :func:`enumerate_posterior`) of each chain row."""
    k = np.round((chain + TINY["r_max"]) / TINY["delta"]).astype(int)
    return np.ravel_multi_index(k.T, TINY_SHAPE)


@pytest.fixture(scope="module")
def long_tiny_chain():
    return tiny_walk(seed=2024, n_steps=200_000, burn_in=1_000)


# --------------------------------------------------------------------- likelihood


def test_log_likelihood_matches_hand_computation():
    Q = np.array([[1.0, 0.0], [0.0, 2.0]])
    alpha = 2.0
    # pairs (0, 0), (1, 1), (1, 0)
    expected = (
        (2.0 - math.log(math.exp(2.0) + 1.0))
        + (4.0 - math.log(1.0 + math.exp(4.0)))
        + (0.0 - math.log(1.0 + math.exp(4.0)))
    )
    assert log_likelihood(Q, np.array([0, 1, 1]), np.array([0, 1, 0]), alpha) == pytest.approx(
        expected, abs=1e-12
    )


@settings(max_examples=50, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.01, 50.0),
)
def test_log_likelihood_is_nonpositive_and_shift_invariant_per_state(seed, alpha):
    rng = np.random.default_rng(seed)
    Q = rng.normal(scale=5.0, size=(4, 3))
    states, actions = rng.integers(4, size=7), rng.integers(3, size=7)
    value = log_likelihood(Q, states, actions, alpha)
    shifted = log_likelihood(Q + rng.normal(size=(4, 1)) * 100.0, states, actions, alpha)
    assert value <= 0.0
    assert shifted == pytest.approx(value, rel=1e-9, abs=1e-9)


def test_log_posterior_is_the_likelihood_of_the_optimal_q_plus_prior():
    r = np.array([1.0, -1.0, 0.0])
    _, Q = value_iteration(TINY_P, r, TINY["gamma"])
    expected = log_likelihood(Q, TINY_STATES, TINY_ACTIONS, TINY["alpha"])
    got = log_posterior(TINY_P, r, TINY["gamma"], TINY["alpha"], TINY_STATES, TINY_ACTIONS)
    assert got == pytest.approx(expected, abs=1e-8)
    with_prior = log_posterior(
        TINY_P, r, TINY["gamma"], TINY["alpha"], TINY_STATES, TINY_ACTIONS,
        log_prior=lambda reward: -0.5 * float(reward @ reward),
    )
    assert with_prior == pytest.approx(expected - 1.0, abs=1e-8)


# --------------------------------------------------------------------- exact posterior


def asymptotic_covariance(K: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``Gamma[g, h]``: the CLT covariance of the chain's frequencies, ``N Cov(f_g, f_h)``.

    For a chain with kernel ``K`` reversible w.r.t. ``p``, the centred indicators
    ``F[x, g] = [x == g] - p_g`` have ``Gamma = F^T D (2 Z - I) F`` with ``D = diag(p)``
    and the fundamental matrix ``Z = (I - K + 1 p^T)^{-1}`` (Kemeny & Snell), which
    sums the autocovariances of every lag.
    """
    n = p.size
    Z = np.linalg.inv(np.eye(n) - K + np.outer(np.ones(n), p))
    F = np.eye(n) - p[None, :]
    gamma = F.T @ (p[:, None] * ((2 * Z - np.eye(n)) @ F))
    return (gamma + gamma.T) / 2


@pytest.mark.slow  # a long chain / many arm poses: CI's slow run
def test_chain_frequencies_converge_to_the_enumerated_posterior(long_tiny_chain):
    """Empirical state frequencies of a 200k-step chain vs the exact posterior.

    The tolerances are not guessed: from the exact kernel ``K`` the chain's
    frequencies ``f`` have the CLT covariance ``Gamma / N`` (:func:`asymptotic_covariance`),
    so

    * ``E TV(f, p) ~= 0.5 sum_g sqrt(2/pi) sqrt(Gamma_gg / N)`` (0.017 here); we allow
      three times that (0.05);
    * ``N (f - p)^T Gamma^+ (f - p)`` is chi-square with ``124`` degrees of freedom;
      its 0.999 quantile is about 178 (Wilson-Hilferty).

    Both checks have the power to see the classic boundary bug -- proposing uniformly
    among the *valid* neighbours, whose stationary law is ``p_g m_g`` with ``m_g`` the
    number of valid moves: its TV to ``p`` is 0.07 and its statistic about 880.
    """
    result = long_tiny_chain
    _, log_post = tiny_exact()
    p = np.exp(log_post)
    K = policywalk_kernel(log_post.reshape(TINY_SHAPE))
    gamma = asymptotic_covariance(K, p)
    precision = np.linalg.pinv(gamma, rcond=1e-10, hermitian=True)
    samples = grid_indices(result.chain[result.burn_in:])
    n = samples.size
    freq = np.bincount(samples, minlength=p.size) / n

    def statistic(law):
        return n * (law - p) @ precision @ (law - p)

    df = p.size - 1
    z = 3.09  # the standard normal's 0.999 quantile
    chi2_999 = df * (1 - 2 / (9 * df) + z * math.sqrt(2 / (9 * df))) ** 3
    tv_tolerance = 3 * 0.5 * np.sum(np.sqrt(2 / np.pi) * np.sqrt(np.diag(gamma) / n))

    assert 0.5 * np.abs(freq - p).sum() < tv_tolerance
    assert statistic(freq) < chi2_999

    k = np.array(list(np.ndindex(TINY_SHAPE)))
    valid_moves = np.sum((k > 0).astype(int) + (k < np.array(TINY_SHAPE) - 1), axis=1)
    wrong = p * valid_moves / np.sum(p * valid_moves)
    assert 0.5 * np.abs(wrong - p).sum() > tv_tolerance
    assert statistic(wrong) > 3 * chi2_999


@pytest.mark.slow  # the long chain: CI's slow run
def test_kernel_satisfies_detailed_balance_and_the_chain_follows_it(long_tiny_chain):
    """``p_g K_gh = p_h K_hg`` exactly, and the chain's moves are draws from ``K``.

    Given the current grid point ``g``, the next point is a fresh draw from
    ``K[g, :]`` (the Markov property), so the count of ``g -> h`` moves is exactly
    ``Binomial(N_g, K_gh)``; every z-score must stay below 5 (chance of a false
    alarm over ~900 cells about 5e-4).
    """
    _, log_post = tiny_exact()
    p = np.exp(log_post)
    K = policywalk_kernel(log_post.reshape(TINY_SHAPE))
    assert np.all(K >= 0)
    np.testing.assert_allclose(K.sum(axis=1), 1.0, atol=1e-12)
    flow = p[:, None] * K
    np.testing.assert_allclose(flow, flow.T, atol=1e-15, rtol=1e-10)

    g = grid_indices(long_tiny_chain.chain)
    counts = np.zeros_like(K)
    np.add.at(counts, (g[:-1], g[1:]), 1.0)
    visits = counts.sum(axis=1)
    expected = visits[:, None] * K
    sd = np.sqrt(np.maximum(visits[:, None] * K * (1 - K), 1e-12))
    z = np.where(K > 0, (counts - expected) / sd, 0.0)
    assert np.all(counts[K == 0] == 0)
    assert np.abs(z).max() < 5.0


def test_acceptance_probability_is_metropolis():
    assert acceptance_probability(-3.0, -1.0) == 1.0
    assert acceptance_probability(-1.0, -3.0) == pytest.approx(math.exp(-2.0))
    assert acceptance_probability(0.0, -math.inf) == 0.0


def test_trace_is_the_log_posterior_of_the_chain_state():
    def prior(r):
        return -0.25 * float(r @ r)

    result = tiny_walk(seed=5, n_steps=400, log_prior=prior)
    for t in range(0, 400, 37):
        expected = log_posterior(
            TINY_P, result.chain[t], TINY["gamma"], TINY["alpha"], TINY_STATES, TINY_ACTIONS,
            log_prior=prior,
        )
        assert result.log_posterior_trace[t] == pytest.approx(expected, abs=1e-9)
    assert result.map_log_posterior == pytest.approx(result.log_posterior_trace.max(), abs=1e-9)  # ties: map_index


# --------------------------------------------------------------------- warm start


def test_warm_start_gives_the_same_chain_as_solving_from_scratch():
    warm = tiny_walk(seed=11, n_steps=3_000)
    cold = tiny_walk(seed=11, n_steps=3_000, warm_start=False)
    np.testing.assert_array_equal(warm.chain, cold.chain)
    np.testing.assert_allclose(warm.log_posterior_trace, cold.log_posterior_trace, atol=1e-9)
    assert warm.acceptance_rate == cold.acceptance_rate
    assert 0 < warm.n_policy_iterations < cold.n_policy_iterations


def test_warm_start_gives_the_same_chain_on_the_game():
    P = transition_matrix()
    _, Q = value_iteration(P, reward_vector(), GAMMA)
    xs = np.arange(len(STATES))
    demo = greedy_policy(Q)
    runs = [
        policy_walk(P, xs, demo, GAMMA, 1.0, np.random.default_rng(3), n_steps=1_500, warm_start=w)
        for w in (True, False)
    ]
    np.testing.assert_array_equal(runs[0].chain, runs[1].chain)
    np.testing.assert_allclose(runs[0].log_posterior_trace, runs[1].log_posterior_trace, atol=1e-9)
    np.testing.assert_array_equal(runs[0].map_policy, runs[1].map_policy)


# --------------------------------------------------------------------- alpha -> infinity


def line_world():
    """Five states on a line; actions left, right, stay (deterministic)."""
    n = 5
    P = np.zeros((3, n, n))
    for x in range(n):
        P[0, x, max(x - 1, 0)] = 1.0
        P[1, x, min(x + 1, n - 1)] = 1.0
        P[2, x, x] = 1.0
    return P


@pytest.mark.parametrize("alpha", [20.0, 100.0])
def test_large_alpha_recovers_a_demonstration_consistent_with_some_reward(alpha):
    P = line_world()
    true_r = np.array([-1.0, -1.0, -1.0, 2.0, -1.0])  # goal at state 3
    _, Q = value_iteration(P, true_r, GAMMA)
    demo = greedy_policy(Q)
    assert list(demo) == [1, 1, 1, 2, 0]  # right, right, right, stay, left
    assert np.all(optimal_actions(Q).sum(axis=1) == 1)  # strictly optimal everywhere
    xs = np.arange(5)
    result = policy_walk(
        P, xs, demo, GAMMA, alpha, np.random.default_rng(0), n_steps=4_000, r_max=2.0, delta=1.0
    )
    np.testing.assert_array_equal(result.map_policy, demo)
    assert result.map_log_likelihood > -1e-3


# --------------------------------------------------------------------- the game (Table 3)


def optimal_game_demo():
    P, r = transition_matrix(), reward_vector()
    _, Q = value_iteration(P, r, GAMMA)
    return P, optimal_actions(Q), greedy_policy(Q)


def test_game_optimal_demo_with_known_model_gives_an_optimal_policy():
    """Table 3, "Optimal" column: 16 of 16 states optimal for the true reward."""
    P, optimal, demo = optimal_game_demo()
    xs = np.arange(len(STATES))
    result = policy_walk(P, xs, demo, GAMMA, 1.0, np.random.default_rng(0))
    learnt = [ACTIONS[a] for a in result.map_policy]
    assert optimal[xs, result.map_policy].all(), learnt
    assert optimal[xs, result.mean_policy].all()
    # the demonstrated action is optimal for the learnt reward in every state
    assert optimal_actions(result.map_Q)[xs, demo].all()


def test_game_optimal_demo_without_model_gives_an_optimal_policy():
    """Table 3, "No Model" column: one triplet per state, self-loop for unseen pairs.

    The restart from the empty table is seen going to ``(0, B)``, and ``(0, B)``'s
    ``TR`` goes back to the empty table.  Under the self-loop rule a demonstrated
    move beats staying put only if it leads to a higher value, which a 2-cycle cannot
    give both ways: one of the two states is sacrificed (here ``(0, B)``, learnt
    ``TL`` -- as in the paper's Table 3, "No Model" column), the others are optimal.
    """
    _, optimal, demo = optimal_game_demo()
    xs = np.arange(len(STATES))
    ys = np.array([outcome(x, a) if outcome(x, a) is not None else 1 for x, a in zip(xs, demo)])
    result = birl_from_transitions(
        xs, demo, ys, GAMMA, 1.0, np.random.default_rng(0),
        n_states=len(STATES), n_actions=len(ACTIONS), unseen="self-loop",
    )
    assert optimal[xs, result.map_policy].sum() >= 15
    assert optimal[xs[2:], result.map_policy[2:]].all()


# --------------------------------------------------------------------- determinism, inputs


def test_same_seed_same_chain_different_seed_different_chain():
    a, b, c = (tiny_walk(seed=seed, n_steps=500) for seed in (1, 1, 2))
    np.testing.assert_array_equal(a.chain, b.chain)
    np.testing.assert_array_equal(a.log_posterior_trace, b.log_posterior_trace)
    assert not np.array_equal(a.chain, c.chain)


def test_result_summaries_are_consistent():
    result = tiny_walk(seed=3, n_steps=2_000, burn_in=500)
    assert result.chain.shape == (2_000, 3) and result.log_posterior_trace.shape == (2_000,)
    np.testing.assert_allclose(result.mean_reward, result.chain[500:].mean(axis=0))
    assert np.all(np.isin(result.chain, reward_levels(2.0, 1.0)))
    _, Q = value_iteration(TINY_P, result.map_reward, TINY["gamma"])
    np.testing.assert_array_equal(result.map_policy, greedy_policy(Q))
    assert 0.0 < result.acceptance_rate < 1.0


@pytest.mark.parametrize(
    "options, message",
    [
        (dict(alpha=0.0), "alpha"),
        (dict(alpha=-1.0), "alpha"),
        (dict(delta=0.3), "divide"),
        (dict(delta=0.0), "delta"),
        (dict(states=np.array([0, 1])), "pair up"),
        (dict(states=np.array([0, 1, 2, 0, 3])), r"states\[4\] = 3"),
        (dict(actions=np.array([0, 0, 1, 0, -1])), r"actions\[4\] = -1"),
        (dict(states=np.array([0.5, 1, 2, 0, 1])), "integer"),
        (dict(r0=np.array([0.5, 0.0, 0.0])), "grid"),
        (dict(n_steps=0), "n_steps"),
        (dict(burn_in=5_000), "burn_in"),
        (dict(P=TINY_P * np.array([1.0, -1.0])[:, None, None]), "negative"),
    ],
)
def test_invalid_inputs_raise_clear_errors(options, message):
    args = dict(P=TINY_P, states=TINY_STATES, actions=TINY_ACTIONS, gamma=0.5, alpha=1.0)
    args |= {k: options[k] for k in list(options) if k in args}
    walk = {k: v for k, v in options.items() if k not in args}
    walk.setdefault("r_max", 2.0)
    with pytest.raises(ValueError, match=message):
        policy_walk(
            args["P"], args["states"], args["actions"], args["gamma"], args["alpha"],
            np.random.default_rng(0), n_steps=walk.pop("n_steps", 100), **walk,
        )


def test_enumeration_refuses_a_grid_too_large():
    P = transition_matrix()
    with pytest.raises(ValueError, match="max_points"):
        enumerate_posterior(P, np.array([0]), np.array([0]), GAMMA, 1.0, r_max=10.0, delta=1.0)


def test_a_shorter_chain_is_a_prefix_of_a_longer_one():
    short, long = tiny_walk(seed=8, n_steps=1_500), tiny_walk(seed=8, n_steps=4_000)
    np.testing.assert_array_equal(short.chain, long.chain[:1_500])


def test_birl_imports_no_game_simulation_or_mujoco():
    code = (
        "import sys, lor_sim.mdp.birl; "
        "bad = [m for m in sys.modules if m.startswith(('mujoco', 'dm_control', "
        "'lor_sim.game', 'lor_sim.sim', 'lor_sim.lor'))]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# --------------------------------------------------------------------- the incremental walk vs the operators'


def compare_with_reference(P, states, actions, seed, alpha, **options):
    """The incremental walk (:mod:`lor_sim.mdp.policy_walk_ops`) against the cached-operator walk,
    kept as :func:`tests.mdp.reference_walk.reference_policy_walk`: the same chain, decisions
    and MAP, the same log posteriors up to round-off.  Where the walk keeps no operator (the low
    rank mode, as on a large model) its MAP among round-off ties is the first in chain order
    (:func:`lor_sim.mdp.walk_chain.map_index`), which is the reference's only without ties."""
    new = policy_walk(P, states, actions, GAMMA, alpha, np.random.default_rng(seed), incremental=True, **options)
    old = reference_policy_walk(P, states, actions, GAMMA, alpha, np.random.default_rng(seed), **options)
    np.testing.assert_array_equal(new.chain, old.chain)
    assert new.acceptance_rate == old.acceptance_rate
    np.testing.assert_allclose(new.log_posterior_trace, old.log_posterior_trace, rtol=1e-12, atol=1e-9)
    assert new.map_log_posterior == pytest.approx(old.map_log_posterior, rel=1e-12, abs=1e-9)
    np.testing.assert_array_equal(new.mean_reward, old.mean_reward)
    np.testing.assert_array_equal(new.mean_policy, old.mean_policy)
    np.testing.assert_allclose(new.mean_Q, old.mean_Q, atol=1e-9)
    n_actions, n_states, _ = np.shape(P)
    if n_states * n_states * n_actions > policy_walk_ops.DENSE_OPERATOR_LIMIT:
        trace = new.log_posterior_trace
        first = np.flatnonzero(trace >= trace.max() - 1e-9 - 1e-12 * abs(trace.max()))[0]
        np.testing.assert_array_equal(new.map_reward, new.chain[first])
        if not np.array_equal(new.map_reward, old.map_reward):
            return new, old
    np.testing.assert_array_equal(new.map_reward, old.map_reward)
    np.testing.assert_array_equal(new.map_policy, old.map_policy)
    np.testing.assert_allclose(new.map_Q, old.map_Q, atol=1e-9)
    assert new.map_log_likelihood == pytest.approx(old.map_log_likelihood, rel=1e-12, abs=1e-9)
    assert new.mean_log_likelihood == pytest.approx(old.mean_log_likelihood, rel=1e-12, abs=1e-9)
    return new, old


def game_demonstration(game, n_pairs, seed, noise=0.0):
    """``n_pairs`` pairs of the optimal policy's run (start uniform over non-empty states), a
    fraction ``noise`` of the actions replaced by uniformly random ones."""
    P, r = game.transition_matrix(), game.reward_vector()
    rng = np.random.default_rng(seed)
    states, actions = optimal_demonstration(P, r, GAMMA, n_pairs, np.array(game.non_empty_states), rng)
    noisy = rng.random(n_pairs) < noise
    actions = np.where(noisy, rng.integers(game.n_actions, size=n_pairs), actions)
    return np.asarray(P, dtype=float), states, actions


@pytest.fixture(params=["dense operator", "low rank"])
def walk_mode(request, monkeypatch):
    """Both ways the walk keeps ``M``: the operator ``L`` of small models, and the low-rank
    terms ``U W`` of large ones (forced here, with a small cap, so that they fold often)."""
    if request.param == "low rank":
        monkeypatch.setattr(policy_walk_ops, "DENSE_OPERATOR_LIMIT", 0)
        monkeypatch.setattr(policy_walk_ops, "LOW_RANK_CAP", 4)
    return request.param


@pytest.mark.parametrize("alpha", [0.3, 1.0, 10.0])
@pytest.mark.parametrize("noise", [0.0, 0.3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_incremental_walk_walks_the_operators_chain_on_the_paper_game(seed, noise, alpha, walk_mode):
    P, states, actions = game_demonstration(Game(), 300, seed, noise)
    r0 = np.random.default_rng(seed + 100).integers(-3, 4, size=16).astype(float) if seed else None
    compare_with_reference(P, states, actions, seed, alpha, n_steps=1_500, r0=r0)


@pytest.mark.parametrize("seed, noise, alpha", [(0, 0.0, 1.0), (1, 0.2, 0.3), (2, 0.0, 10.0)])
def test_the_incremental_walk_walks_the_operators_chain_on_three_slots(seed, noise, alpha, walk_mode):
    P, states, actions = game_demonstration(Game(slots=3), 2_000, seed, noise)
    r0 = np.random.default_rng(seed).integers(-2, 3, size=64).astype(float) if seed == 1 else None
    compare_with_reference(P, states, actions, seed, alpha, n_steps=300, r0=r0)


def test_the_incremental_walk_walks_the_operators_chain_with_a_prior_and_a_coarse_grid():
    P, states, actions = game_demonstration(Game(), 100, 4, 0.1)
    compare_with_reference(P, states, actions, 4, 2.0, n_steps=1_000, r_max=2.0, delta=0.5,
                           log_prior=lambda r: -0.1 * float(r @ r), r0=np.full(16, 0.5))


@pytest.mark.parametrize("unseen", ["terminal", "self-loop", "uniform"])
def test_the_incremental_walk_walks_the_operators_chain_on_estimated_models(unseen, walk_mode):
    """Table 3's "No Model" column: a model estimated from few triplets, with terminal (all-zero)
    rows, self-loops or uniform rows (one dense row per unseen pair) where nothing was seen."""
    game = Game()
    P_true, states, actions = game_demonstration(game, 40, 7, 0.2)
    rng = np.random.default_rng(8)
    ys = np.array([rng.choice(16, p=P_true[a, x]) for x, a in zip(states, actions)])
    P = estimate_transition_model(states, actions, ys, 16, 6, unseen=unseen)
    compare_with_reference(P, states, actions, 9, 1.0, n_steps=1_000)


def test_the_incremental_walk_walks_the_operators_chain_on_random_stochastic_models(walk_mode):
    """Rows with several entries (no pair of equal rows, no levels without cycles)."""
    rng = np.random.default_rng(11)
    P = rng.random((3, 12, 12)) * (rng.random((3, 12, 12)) < 0.3)
    P[:, :, 0] += 0.05
    P /= P.sum(axis=2, keepdims=True)
    states, actions = rng.integers(12, size=60), rng.integers(3, size=60)
    compare_with_reference(P, states, actions, 12, 3.0, n_steps=1_500, r_max=3.0)


def test_without_warm_start_and_over_r_x_a_the_walk_is_the_references():
    P, states, actions = game_demonstration(Game(), 100, 5, 0.1)
    compare_with_reference(P, states, actions, 5, 1.0, n_steps=300, warm_start=False)
    compare_with_reference(P, states, actions, 5, 1.0, n_steps=300, reward="state-action")


def test_where_the_posterior_saturates_every_walk_picks_the_same_map_among_the_ties():
    """Table 3's no-model column: the likelihood saturates and hundreds of chain points tie at the
    highest posterior but for round-off, which differs between the walks' arithmetic.  The rule of
    :func:`lor_sim.mdp.walk_chain.map_index` (the tied points scored again through the operators)
    gives both walks the same MAP, its ``Q`` and likelihood; the default is the incremental walk."""
    from lor_sim.experiments.tables.policies import table_demonstration

    demo = table_demonstration("optimal", 0, "transitions")
    P = estimate_transition_model(demo.x, demo.a, demo.y, 16, 6)
    args = (P, demo.x, demo.a, GAMMA, 1.0)
    new = policy_walk(*args, np.random.default_rng(0), n_steps=5_000, incremental=True)
    old = reference_policy_walk(*args, np.random.default_rng(0), n_steps=5_000)
    default = policy_walk(*args, np.random.default_rng(0), n_steps=5_000)
    np.testing.assert_array_equal(new.chain, old.chain)
    trace = old.log_posterior_trace
    assert (trace >= trace.max() - 1e-9).sum() > 100  # the ties
    assert int(np.argmax(new.log_posterior_trace)) != int(np.argmax(trace))  # round-off alone disagrees
    np.testing.assert_array_equal(new.map_reward, old.map_reward)  # the rule does not
    np.testing.assert_array_equal(new.map_Q, old.map_Q)
    assert new.map_log_likelihood == old.map_log_likelihood
    np.testing.assert_array_equal(new.map_policy, old.map_policy)
    np.testing.assert_array_equal(default.log_posterior_trace, new.log_posterior_trace)
