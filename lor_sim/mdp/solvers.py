"""Finite MDPs and their dynamic-programming solutions (paper §3.1-§3.2).

Array layout, used throughout the package:

* ``P[a, x, y]`` -- probability of moving from state ``x`` to ``y`` under action ``a``;
* ``r[x]``       -- reward received in state ``x`` (the paper takes ``r`` constant in
  the action and the next state, §3.1); where a reward depends on the action too
  (§6's action level, Method 4.2.2 with ``r(x, a)``) it is ``R[x, a]`` and the
  ``state_action_*`` functions and :func:`policy_iteration` take it;
* ``V[x]``, ``Q[x, a]``, ``policy[x]`` (an action index per state).

Every solver also accepts a leading batch axis (``P[..., a, x, y]``, ``r[..., x]``) so
that many MDPs -- one per seed of an experiment -- are solved in one numpy call.

A model too large for a dense ``P`` (thousands of states) is a
:class:`lor_sim.mdp.sparse.SparseModel`; :func:`value_iteration`, :func:`policy_matrix`,
:func:`policy_evaluation` and :func:`q_from_v` take one in place of ``P``, the other
functions here need the dense array and raise ``TypeError`` for it.

This module is numpy only (scipy.sparse for a ``SparseModel``); it knows nothing of the
recycling game or of MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lor_sim.mdp.sparse import SparseModel, require_dense

DEFAULT_TOLERANCE = 1e-10
"""Value iteration stops when ``max |Q_{k+1} - Q_k| < tol * (1 - gamma) / (2 gamma)``,
which bounds the distance of the greedy policy's value to ``V*`` by ``tol`` (Puterman,
Thm 6.3.1)."""


@dataclass(frozen=True)
class FiniteMDP:
    """A validated finite MDP ``(X, A, P, r, gamma)`` (paper §3.1).

    Construction checks shapes, finiteness, non-negativity, and that every row
    ``P[a, x, :]`` sums to one, raising ``ValueError`` naming the offending
    action, state and values.
    """

    P: np.ndarray
    r: np.ndarray
    gamma: float

    def __post_init__(self) -> None:
        require_dense(self.P, "FiniteMDP")
        P = np.asarray(self.P, dtype=float)
        r = np.asarray(self.r, dtype=float)
        validate_model(P, r, self.gamma)
        P = P.copy()
        r = r.copy()
        P.flags.writeable = False
        r.flags.writeable = False
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "r", r)
        object.__setattr__(self, "gamma", float(self.gamma))

    @property
    def n_states(self) -> int:
        return self.P.shape[1]

    @property
    def n_actions(self) -> int:
        return self.P.shape[0]


def validate_model(P: np.ndarray, r: np.ndarray, gamma: float, atol: float = 1e-8) -> None:
    """Raise ``ValueError`` unless ``P[a, x, y]``, ``r[x]`` and ``gamma`` form an MDP."""
    require_dense(P, "validate_model")
    if P.ndim != 3 or P.shape[1] != P.shape[2]:
        raise ValueError(f"P must have shape (n_actions, n_states, n_states), got {P.shape}")
    n_actions, n_states, _ = P.shape
    if n_actions == 0 or n_states == 0:
        raise ValueError(f"P must have at least one action and one state, got {P.shape}")
    if r.shape != (n_states,):
        raise ValueError(f"r must have shape ({n_states},) to match P, got {r.shape}")
    if not isinstance(gamma, (int, float, np.floating)) or not 0.0 <= float(gamma) < 1.0:
        raise ValueError(f"gamma must be a number in [0, 1), got {gamma!r}")
    check_transitions(P, atol)
    bad = np.flatnonzero(~np.isfinite(r))
    if bad.size:
        raise ValueError(f"r[x={bad[0]}] = {r[bad[0]]} is not finite")


def check_transitions(P: np.ndarray, atol: float = 1e-8) -> None:
    """``ValueError`` naming the action and state of the first non-finite or negative entry of a
    dense ``P[a, x, y]``, or of the first row that does not sum to one (within ``atol``)."""
    bad = np.argwhere(~np.isfinite(P))
    if bad.size:
        a, x, y = bad[0]
        raise ValueError(f"P[a={a}, x={x}, y={y}] = {P[a, x, y]} is not finite")
    bad = np.argwhere(P < 0)
    if bad.size:
        a, x, y = bad[0]
        raise ValueError(f"P[a={a}, x={x}, y={y}] = {P[a, x, y]} is negative")
    sums = P.sum(axis=2)
    bad = np.argwhere(np.abs(sums - 1.0) > atol)
    if bad.size:
        a, x = bad[0]
        nonzero = {int(y): float(P[a, x, y]) for y in np.flatnonzero(P[a, x])}
        raise ValueError(
            f"row P[a={a}, x={x}, :] sums to {float(sums[a, x])!r}, not 1 "
            f"(non-zero entries y: p = {nonzero or 'none'})"
        )


def bellman_q(P: np.ndarray, r: np.ndarray, gamma: float, V: np.ndarray) -> np.ndarray:
    """``Q[x, a] = r(x) + gamma * sum_y P_a(x, y) V(y)`` (the bracket of eq. (1b)).

    ``r`` is a state reward ``r[..., x]`` with the same leading axes as ``V[..., y]``, or a
    state-action reward ``R[..., x, a]`` (one axis more than ``V``)."""
    require_dense(P, "bellman_q")
    reward = r if np.ndim(r) == np.ndim(V) + 1 else r[..., :, None]
    return reward + gamma * np.einsum("...axy,...y->...xa", P, V)


@dataclass(frozen=True)
class ValueIterationResult:
    V: np.ndarray
    Q: np.ndarray
    iterations: int
    residual: float


def value_iteration_result(
    P: np.ndarray,
    r: np.ndarray,
    gamma: float,
    tol: float = DEFAULT_TOLERANCE,
    max_iter: int = 100_000,
    Q0: np.ndarray | None = None,
) -> ValueIterationResult:
    """Fixed-point iteration of the operator **H** of §3.2 to ``Q*``.

    ``Q_{k+1} = H Q_k`` with ``(Hq)(x, a) = r(x) + gamma sum_y P_a(x, y) max_b q(y, b)``
    (eq. 1b); ``V* = max_a Q*`` (eq. 1a).  ``r[..., x]`` has the leading axes of ``P``, or
    is a state-action reward ``R[..., x, a]`` (one axis more).  Stops when the sup-norm change drops below
    ``tol * (1 - gamma) / (2 * gamma)`` (see :data:`DEFAULT_TOLERANCE`).  Works on a
    batch of MDPs along leading axes.
    """
    require_dense(P, "value_iteration_result")
    P = np.asarray(P, dtype=float)
    r = np.asarray(r, dtype=float)
    state_action = r.ndim == P.ndim - 1  # R[..., x, a] beside P[..., a, x, y]
    shape = r.shape if state_action else r.shape + (P.shape[-3],)
    Q = np.zeros(shape) if Q0 is None else np.array(Q0, dtype=float)
    threshold = tol * (1.0 - gamma) / (2.0 * gamma) if gamma > 0 else np.inf
    residual = np.inf
    for k in range(1, max_iter + 1):
        Q_new = bellman_q(P, r, gamma, Q.max(axis=-1))
        residual = float(np.max(np.abs(Q_new - Q))) if Q.size else 0.0
        Q = Q_new
        if residual < threshold or gamma == 0:
            return ValueIterationResult(Q.max(axis=-1), Q, k, residual)
    raise RuntimeError(
        f"value iteration did not converge in {max_iter} iterations (residual {residual:g})"
    )


def state_action_bellman_q(P: np.ndarray, R: np.ndarray, gamma: float, V: np.ndarray) -> np.ndarray:
    """``Q[x, a] = R(x, a) + gamma * sum_y P_a(x, y) V(y)``: eq. (1b) with a reward ``R[x, a]``."""
    require_dense(P, "state_action_bellman_q")
    return R + gamma * np.einsum("...axy,...y->...xa", P, V)


WARM_SWEEPS = 3
"""Sweeps of the operator **H** from ``V = r`` before the exact solve of
:func:`value_iteration` (measured on random MDPs of 5-60 states: fewest solves for
their cost)."""


def value_iteration(
    P: np.ndarray | SparseModel, r: np.ndarray, gamma: float, tol: float = DEFAULT_TOLERANCE
) -> tuple[np.ndarray, np.ndarray]:
    """``(V*, Q*)`` of eq. (1a)-(1b) within ``tol`` (sup norm); ``Q*`` indexed ``Q[x, a]``.

    For one MDP (``P[a, x, y]``, ``r[x]``) the fixed point of **H** (§3.2) is found
    exactly rather than approached: :data:`WARM_SWEEPS` sweeps of **H** give a greedy
    policy, which is evaluated exactly (``V = (I - gamma P_pi)^{-1} r``) and improved
    (Howard) until no action beats it by more than ``tol * (1 - gamma)``; then
    ``||V - V*|| <= tol`` (Bellman residual bound), the same guarantee as iterating
    :func:`value_iteration_result` to its threshold, in a handful of linear solves
    instead of hundreds of sweeps.  Batched inputs (leading axes) are iterated with
    :func:`value_iteration_result`.  A :class:`~lor_sim.mdp.sparse.SparseModel` (one MDP,
    ``r[x]``) gets the same solve with sparse products and sparse LU solves.  ``r`` may be a
    state-action reward ``R[x, a]`` for one MDP (``P[a, x, y]`` dense or sparse): a 2-D ``r``
    beside a 3-D ``P`` is always ``R[x, a]`` here.
    """
    r, gamma = np.asarray(r, dtype=float), float(gamma)
    state_action = r.ndim == 2  # one MDP: R[x, a]
    if isinstance(P, SparseModel):
        if r.shape != ((P.n_states, P.n_actions) if state_action else (P.n_states,)):
            raise ValueError(f"r must have shape ({P.n_states},) or ({P.n_states}, {P.n_actions}) to match "
                             f"the SparseModel, got {r.shape}")
        return _solve_exact(P.expected, lambda policy, r_pi: P.policy_value(policy, r_pi, gamma), r, gamma, tol)
    P = np.asarray(P, dtype=float)
    if P.ndim != 3 or r.ndim != (2 if state_action else 1):
        result = value_iteration_result(P, r, gamma, tol=tol)
        return result.V, result.Q
    n_actions, n_states, _ = P.shape
    rows = P.reshape(n_actions * n_states, n_states)  # row a * n + x is P[a, x, :]
    identity, x = np.eye(n_states), np.arange(n_states)
    return _solve_exact(lambda V: (rows @ V).reshape(n_actions, n_states),
                        lambda policy, r_pi: np.linalg.solve(identity - gamma * P[policy, x], r_pi), r, gamma, tol)


def _solve_exact(expected, evaluate, r: np.ndarray, gamma: float, tol: float,
                 max_iter: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Warm-started policy iteration for :func:`value_iteration` (one MDP), given
    ``expected(V)[a, x] = sum_y P[a, x, y] V[y]`` and ``evaluate(policy, r_pi) = V^pi`` for the
    reward ``r_pi[x]`` the policy collects (``r`` itself for a state reward ``r[x]``, else
    ``R[x, policy[x]]``)."""
    x = np.arange(r.shape[0])
    state_action = r.ndim == 2
    reward = r if state_action else r[:, None]

    def q_of(V: np.ndarray) -> np.ndarray:
        return reward + gamma * expected(V).T

    def collected(policy: np.ndarray) -> np.ndarray:
        return r[x, policy] if state_action else r

    Q = q_of(r.max(axis=1) if state_action else r)
    for _ in range(WARM_SWEEPS - 1):
        Q = q_of(Q.max(axis=1))
    policy = Q.argmax(axis=1)
    margin = tol * (1.0 - gamma)
    for _ in range(max_iter):
        V = evaluate(policy, collected(policy))
        Q = q_of(V)
        best = Q.argmax(axis=1)
        improve = Q[x, best] > Q[x, policy] + margin
        if not improve.any():
            return V, Q
        policy = np.where(improve, best, policy)
    raise RuntimeError(f"value iteration (exact policy solve) did not settle in {max_iter} improvements")


def policy_matrix(P: np.ndarray | SparseModel, policy: np.ndarray) -> np.ndarray:
    """``P_pi[x, y] = P[policy[x], x, y]`` for a deterministic policy (batched; a
    scipy.sparse CSR array for a :class:`~lor_sim.mdp.sparse.SparseModel`)."""
    if isinstance(P, SparseModel):
        return P.policy_matrix(policy)
    policy = np.asarray(policy)
    n_states = P.shape[-1]
    x = np.arange(n_states)
    Pt = np.moveaxis(P, -3, -2)  # [..., x, a, y]
    return np.take_along_axis(Pt, policy[..., :, None, None], axis=-2)[..., x, 0, :]


def policy_evaluation(P: np.ndarray | SparseModel, r: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """Exact ``V^pi = (I - gamma P_pi)^{-1} r`` for a deterministic policy (a sparse LU
    solve for a :class:`~lor_sim.mdp.sparse.SparseModel`, one policy); for a state-action
    reward pass the reward the policy collects, ``R[x, policy[x]]``."""
    if isinstance(P, SparseModel):
        return P.policy_value(policy, r, gamma)
    P_pi = policy_matrix(np.asarray(P, dtype=float), policy)
    n = P_pi.shape[-1]
    return np.linalg.solve(np.eye(n) - gamma * P_pi, np.asarray(r, dtype=float)[..., None])[..., 0]


def chain_value(P_chain: np.ndarray, r: np.ndarray, gamma: float) -> np.ndarray:
    """``V = (I - gamma P)^{-1} r`` for a Markov chain ``P[x, y]`` (Method 4.1.1)."""
    n = P_chain.shape[-1]
    return np.linalg.solve(np.eye(n) - gamma * P_chain, np.asarray(r, dtype=float)[..., None])[..., 0]


def q_from_v(P: np.ndarray | SparseModel, r: np.ndarray, gamma: float, V: np.ndarray) -> np.ndarray:
    """``Q[x, a] = r(x) + gamma sum_y P_a(x, y) V(y)`` (one ``V`` for a ``SparseModel``); ``r``
    may be ``R[x, a]`` (:func:`bellman_q`)."""
    if isinstance(P, SparseModel):
        return P.q_values(r, gamma, V)
    return bellman_q(np.asarray(P, dtype=float), np.asarray(r, dtype=float), gamma, V)


def greedy_policy(
    Q: np.ndarray, rng: np.random.Generator | None = None, atol: float = 1e-9
) -> np.ndarray:
    """``delta(x) = argmax_a Q(x, a)`` (eq. 1c).

    Ties (actions within ``atol`` of the maximum) go to the lowest action index
    when ``rng`` is ``None``, else to a uniformly random tied action drawn from
    ``rng``.
    """
    Q = np.asarray(Q, dtype=float)
    tied = Q >= Q.max(axis=-1, keepdims=True) - atol
    if rng is None:
        return np.argmax(tied, axis=-1)
    u = rng.random(Q.shape[:-1])
    k = np.floor(u * tied.sum(axis=-1)).astype(int)
    return np.argmax(np.cumsum(tied, axis=-1) > k[..., None], axis=-1)


def optimal_actions(Q: np.ndarray, atol: float = 1e-9) -> np.ndarray:
    """Boolean ``[x, a]``: actions within ``atol`` of ``max_a Q(x, a)``."""
    Q = np.asarray(Q, dtype=float)
    return Q >= Q.max(axis=-1, keepdims=True) - atol


@dataclass(frozen=True)
class PolicyIterationResult:
    policy: np.ndarray
    V: np.ndarray
    Q: np.ndarray
    iterations: int


def policy_iteration(
    P: np.ndarray,
    r: np.ndarray,
    gamma: float,
    policy0: np.ndarray | None = None,
    max_iter: int = 1000,
    atol: float = 1e-9,
) -> PolicyIterationResult:
    """Howard's policy iteration from ``policy0`` (default: all action 0).

    ``r`` is a state reward ``r[x]`` or a state-action reward ``R[x, a]`` (then
    ``V^pi = (I - gamma P_pi)^{-1} R_pi`` with ``R_pi(x) = R(x, pi(x))`` and
    :func:`state_action_bellman_q`).  Improvement switches an action only when
    another beats the current one by more than ``atol``, so the result is stable
    and a warm start that is already greedy returns after one evaluation.
    """
    require_dense(P, "policy_iteration")
    P = np.asarray(P, dtype=float)
    r = np.asarray(r, dtype=float)
    n_states = P.shape[-1]
    if r.ndim == 2 and r.shape != (n_states, P.shape[0]):
        raise ValueError(f"a state-action reward must have shape ({n_states}, {P.shape[0]}), got {r.shape}")
    policy = np.zeros(n_states, dtype=int) if policy0 is None else np.array(policy0, dtype=int)
    for k in range(1, max_iter + 1):
        if r.ndim == 2:
            V = policy_evaluation(P, r[np.arange(n_states), policy], gamma, policy)
            Q = state_action_bellman_q(P, r, gamma, V)
        else:
            V = policy_evaluation(P, r, gamma, policy)
            Q = bellman_q(P, r, gamma, V)
        current = np.take_along_axis(Q, policy[:, None], axis=-1)[:, 0]
        best = Q.argmax(axis=-1)
        improve = Q[np.arange(n_states), best] > current + atol
        if not improve.any():
            return PolicyIterationResult(policy, V, Q, k)
        policy = np.where(improve, best, policy)
    raise RuntimeError(f"policy iteration did not converge in {max_iter} iterations")


def stationary_distribution(P_chain: np.ndarray) -> np.ndarray:
    """The stationary distribution ``mu`` with ``mu P = mu`` of an irreducible chain."""
    n = P_chain.shape[0]
    A = np.vstack([P_chain.T - np.eye(n), np.ones(n)])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    mu, *_ = np.linalg.lstsq(A, b, rcond=None)
    return mu
