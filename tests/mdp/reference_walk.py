"""Today's PolicyWalk, kept verbatim as the tests' reference (Ramachandran & Amir, Fig. 3; the
paper's Method 4.2.2), and an optimal demonstration sampler for the N-slot games.

:func:`reference_policy_walk` is :func:`lor_sim.mdp.birl.policy_walk` as it was before the walk
over a state reward was made incremental (:mod:`lor_sim.mdp.policy_walk_ops`): every step
computes ``Q^pi(.; r') = r' @ L_pi`` from a per-policy cached operator ``L_pi[i, (x, a)]``
built by dense solves, and re-runs policy iteration (warm-started from ``pi``) whenever ``pi``
stops being greedy.  The new walk must give the same chain, element for element, for the same
seed.  Arrays: ``P[a, x, y]``, ``r[x]`` (or ``R[x, a]``), ``Q[x, a]``, ``policy[x]``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lor_sim.mdp.birl import (
    GREEDY_TOLERANCE,
    BIRLResult,
    LogPrior,
    _initial_indices,
    _random_draws,
    _validate_alpha,
    _validate_steps,
    _validated_model,
    demonstration_counts,
    log_likelihood_from_counts,
    reward_levels,
    reward_shape,
)
from lor_sim.mdp.solvers import (
    bellman_q,
    greedy_policy,
    policy_evaluation,
    policy_iteration,
    policy_matrix,
)


def reference_policy_walk(
    P: np.ndarray,
    states: np.ndarray,
    actions: np.ndarray,
    gamma: float,
    alpha: float,
    rng: np.random.Generator,
    *,
    n_steps: int = 10_000,
    r_max: float = 10.0,
    delta: float = 1.0,
    burn_in: int | None = None,
    r0: np.ndarray | None = None,
    log_prior: LogPrior | None = None,
    warm_start: bool = True,
    reward: str = "state",
) -> BIRLResult:
    """Today's :func:`lor_sim.mdp.birl.policy_walk` (same arguments, same result)."""
    P = _validated_model(P, gamma)
    n_actions, n_states, _ = P.shape
    shape = reward_shape(reward, n_states, n_actions)
    _validate_alpha(alpha)
    counts = demonstration_counts(states, actions, n_states, n_actions)
    levels = reward_levels(r_max, delta)
    n_steps, burn_in = _validate_steps(n_steps, burn_in)
    k0 = _initial_indices(r0, levels, shape)

    def log_post(Q: np.ndarray, r: np.ndarray) -> float:
        prior = 0.0 if log_prior is None else float(log_prior(r.reshape(shape)))
        return log_likelihood_from_counts(Q, counts, float(alpha)) + prior

    draws = _random_draws(rng, k0.size, n_steps)
    chain, trace, n_accepted, n_solves = reference_walk(P, gamma, levels, k0, draws, log_post, warm_start, shape)
    chain = chain.reshape((n_steps,) + shape)

    best = int(np.argmax(trace))
    map_reward = chain[best].copy()
    mean_reward = chain[burn_in:].mean(axis=0)
    map_Q = policy_iteration(P, map_reward, gamma, atol=GREEDY_TOLERANCE).Q
    mean_Q = policy_iteration(P, mean_reward, gamma, atol=GREEDY_TOLERANCE).Q
    return BIRLResult(
        map_reward=map_reward,
        mean_reward=mean_reward,
        map_policy=greedy_policy(map_Q),
        mean_policy=greedy_policy(mean_Q),
        map_Q=map_Q,
        mean_Q=mean_Q,
        map_log_posterior=float(trace[best]),
        map_log_likelihood=log_likelihood_from_counts(map_Q, counts, float(alpha)),
        mean_log_likelihood=log_likelihood_from_counts(mean_Q, counts, float(alpha)),
        acceptance_rate=n_accepted / n_steps,
        log_posterior_trace=trace,
        chain=chain,
        burn_in=burn_in,
        n_policy_iterations=n_solves,
        reward_levels=levels,
        alpha=float(alpha),
        reward=reward,
    )


def reference_walk(
    P: np.ndarray,
    gamma: float,
    levels: np.ndarray,
    k0: np.ndarray,
    draws: tuple[np.ndarray, np.ndarray, np.ndarray],
    log_post: Callable[[np.ndarray, np.ndarray], float],
    warm_start: bool,
    shape: tuple[int, ...],
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Today's PolicyWalk loop: ``(chain[t, i], log_posterior_trace[t], n_accepted, n_policy_iterations)``."""
    n_actions, n_states, _ = P.shape
    coords, signs, log_u = draws
    operators: dict[bytes, np.ndarray] = {}
    build = _q_operator if len(shape) == 1 else _state_action_q_operator

    def q_of(policy: np.ndarray, r: np.ndarray) -> np.ndarray:
        key = policy.tobytes()
        if key not in operators:
            if len(operators) >= 4096:
                operators.clear()
            operators[key] = build(P, gamma, policy)
        return (r @ operators[key]).reshape(n_states, n_actions)

    def solved(r: np.ndarray, policy0: np.ndarray | None = None):
        return policy_iteration(P, r.reshape(shape), gamma, policy0=policy0, atol=GREEDY_TOLERANCE)

    all_states = np.arange(n_states)
    k = k0.copy()
    r = levels[k]
    solve = solved(r)
    policy = solve.policy
    lp = log_post(q_of(policy, r) if warm_start else solve.Q, r)
    if not np.isfinite(lp):
        raise ValueError(f"the initial reward r0 = {r} has log posterior {lp}; start it inside the prior's support")

    chain = np.empty((len(coords), k.size))
    trace = np.empty(len(coords))
    n_accepted = n_solves = 0
    for t, (x, sign) in enumerate(zip(coords, signs)):
        k_new = k[x] + sign
        if 0 <= k_new < len(levels):
            r_new = r.copy()
            r_new[x] = levels[k_new]
            if warm_start:
                policy_new, Q_new = policy, q_of(policy, r_new)
                if (Q_new.max(axis=1) > Q_new[all_states, policy] + GREEDY_TOLERANCE).any():
                    policy_new = solved(r_new, policy).policy
                    n_solves += 1
                    Q_new = q_of(policy_new, r_new)
            else:
                solve = solved(r_new)
                n_solves += 1
                policy_new, Q_new = solve.policy, solve.Q
            lp_new = log_post(Q_new, r_new)
            if log_u[t] < lp_new - lp:
                k[x], r, policy, lp = k_new, r_new, policy_new, lp_new
                n_accepted += 1
        chain[t] = r
        trace[t] = lp
    return chain, trace, n_accepted, n_solves


def _q_operator(P: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """``L[y, (x, a)] = Q^pi(x, a; e_y)``: column ``y`` of ``(I - gamma P_pi)^{-1}`` pushed through eq. (1b)."""
    n_states = P.shape[1]
    unit = np.eye(n_states)
    V_unit = policy_evaluation(P, unit, gamma, policy)
    return bellman_q(P, unit, gamma, V_unit).reshape(n_states, -1)


def _state_action_q_operator(P: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """``L[(z, b), (x, a)] = Q^pi(x, a; e_(z, b))`` for a reward ``R[x, a]``, flattened."""
    n_actions, n_states, _ = P.shape
    M = np.linalg.inv(np.eye(n_states) - gamma * policy_matrix(P, policy))
    G = np.einsum("axy,yz->zxa", P, M)
    chosen = np.zeros((n_states, n_actions))
    chosen[np.arange(n_states), policy] = 1.0
    L = gamma * chosen[:, :, None, None] * G[:, None, :, :]
    n = n_states * n_actions
    return np.eye(n) + L.reshape(n, n)


def optimal_demonstration(
    P: np.ndarray, r: np.ndarray, gamma: float, n_pairs: int, start_states: np.ndarray, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """``(states[i], actions[i])``: ``n_pairs`` pairs of one run of the optimal policy (ties to the lowest
    action) from a start drawn uniformly from ``start_states``, each next state drawn from ``P[a, x, :]``."""
    from lor_sim.mdp.solvers import value_iteration

    policy = greedy_policy(value_iteration(P, r, gamma)[1])
    cumulative = np.cumsum(P, axis=2)
    states = np.empty(n_pairs, dtype=int)
    x = int(rng.choice(start_states))
    for i in range(n_pairs):
        states[i] = x
        row = cumulative[policy[x], x]
        x = min(int(np.searchsorted(row, rng.random() * row[-1], side="right")), P.shape[1] - 1)
    return states, policy[states]
