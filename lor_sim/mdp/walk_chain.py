"""The PolicyWalk chain (R&A, Fig. 3; paper Method 4.2.2): one Metropolis loop, two ways to step.

:func:`run_walk` is the loop.  It moves one reward coordinate per step by ``+-delta`` on the grid,
accepts with probability ``min(1, P(r' | D) / P(r | D))``, and records the chain and its log
posterior.  What a step costs is a *walker*'s business:

* :class:`OperatorWalk` carries the optimal policy ``pi`` and reads ``Q^pi(.; r)`` through the
  linear operator ``L_pi`` (``Q^pi = r @ L_pi``), built once per policy and cached; it serves a
  state-action reward ``R[x, a]`` and, with ``warm_start=False``, solves every proposal from
  scratch instead (a reference);
* :class:`~lor_sim.mdp.policy_walk_ops.StateRewardWalk` is the incremental walk over a state
  reward ``r[x]`` (one column of ``(I - gamma P_pi)^{-1}`` per step, low-rank updates when the
  policy changes), faster on every model size measured.

Both decide every step by comparisons whose margins dwarf round-off, so they walk the same chain.
Where the likelihood saturates, many chain points tie at the highest posterior and only round-off
tells them apart; :func:`map_index` breaks such ties by a rule: the incremental walk scores its
tied points again through the operators, so that both walks pick the same one, on every model
whose operator the incremental walk keeps (``DENSE_OPERATOR_LIMIT``); on larger ones, where the
operators cost more than the walk and the cached-operator walk takes hours, the first tied point
in chain order is the MAP.

A walker has ``r`` (the current reward, flat), ``is_reference`` (whether its log posteriors are the
reference arithmetic, :func:`map_index`), ``begin()`` (make ``pi`` optimal for ``r`` and
return its log-likelihood), ``propose(i, value)`` (a proposal with ``solved``: whether policy
iteration was re-run), ``log_likelihood(proposal)``, ``accept(i, value, proposal)`` and
``policy_actions()`` (the carried policy, one action per state).  Numpy only.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from lor_sim.mdp.policy_walk_ops import GREEDY_TOLERANCE
from lor_sim.mdp.solvers import bellman_q, policy_evaluation, policy_iteration, policy_matrix

TIE_TOLERANCE = 1e-9
"""Chain points whose log posterior is within this of the highest (plus :data:`TIE_RELATIVE` of
it) are tied for the MAP (:func:`map_index`): well above the walks' round-off, well below the
differences a demonstration makes."""
TIE_RELATIVE = 1e-12

OPERATOR_CACHE = 4096
"""Most operators ``L_pi`` :class:`OperatorWalk` keeps (cleared when full)."""


class Walk(NamedTuple):
    """What :func:`run_walk` returns."""

    chain: np.ndarray
    """``chain[t, i]``: the flat reward after step ``t``."""
    trace: np.ndarray
    """``trace[t]``: its unnormalised log posterior."""
    n_accepted: int
    n_policy_iterations: int
    map_step: int
    """The step whose reward is the MAP (:func:`map_index`)."""
    map_policy: np.ndarray
    """The policy the walk carried at ``map_step`` (optimal for the MAP reward)."""


def run_walk(walker, levels: np.ndarray, k0: np.ndarray, draws: tuple[np.ndarray, np.ndarray, np.ndarray],
             log_prior: Callable[[np.ndarray], float] | None, shape: tuple[int, ...],
             reference: Callable[[np.ndarray, np.ndarray], float] | None = None) -> Walk:
    """The PolicyWalk loop from the grid indices ``k0[i]`` (the walker starts at ``levels[k0]``).

    ``draws`` are the per-step coordinate, sign and ``log u`` (``u ~ U(0, 1)``), ``log_prior``
    the prior of a reward of ``shape`` (``None``: uniform on the grid).  ``reference(r, policy)``
    recomputes a log-likelihood the way :class:`OperatorWalk` does, for :func:`map_index` (where
    the walker is not that reference itself: ``walker.is_reference``).  A start outside the prior's
    support raises ``ValueError``.
    """
    coords, signs, log_u = draws

    def prior(r: np.ndarray) -> float:
        return float(log_prior(r.reshape(shape)))

    lp = walker.begin()
    if log_prior is not None:
        lp += prior(walker.r.copy())
    if not np.isfinite(lp):
        raise ValueError(
            f"the initial reward r0 = {walker.r} has log posterior {lp}; start it inside the prior's support"
        )
    n_steps, n_levels = len(coords), len(levels)
    chain = np.empty((n_steps, walker.r.size))
    trace = np.empty(n_steps)
    n_accepted = n_solves = 0
    policies = [(-1, walker.policy_actions())]  # (step, the policy carried from that step on)
    k, grid = k0.tolist(), levels.tolist()  # Python scalars: the loop reads one at a time
    propose, log_likelihood, accept = walker.propose, walker.log_likelihood, walker.accept
    for t, (i, sign, threshold) in enumerate(zip(coords.tolist(), signs.tolist(), log_u.tolist())):
        k_new = k[i] + sign
        if 0 <= k_new < n_levels:
            value = grid[k_new]
            proposal = propose(i, value)
            n_solves += proposal.solved
            lp_new = log_likelihood(proposal)
            if log_prior is not None:
                r_new = walker.r.copy()
                r_new[i] = value
                lp_new += prior(r_new)
            if threshold < lp_new - lp:
                accept(i, value, proposal)
                k[i], lp = k_new, lp_new
                n_accepted += 1
                if proposal.solved:
                    policies.append((t, walker.policy_actions()))
        chain[t] = walker.r
        trace[t] = lp
    steps = [step for step, _ in policies]

    def policy_at(t: int) -> np.ndarray:
        return policies[bisect_right(steps, t) - 1][1]

    def rescore(t: int) -> float:
        r = chain[t]
        return reference(r, policy_at(t)) + (0.0 if log_prior is None else prior(r.copy()))

    best = map_index(trace, chain, None if reference is None else rescore, reference=walker.is_reference)
    return Walk(chain, trace, n_accepted, n_solves, best, policy_at(best))


def map_index(trace: np.ndarray, chain: np.ndarray, rescore: Callable[[int], float] | None = None,
              reference: bool = True) -> int:
    """The MAP step: the highest log posterior, ties broken by a rule rather than by round-off.

    A walk whose trace is the reference arithmetic (``reference``, the cached-operator walk) takes
    its first highest point.  Another takes the points within :data:`TIE_TOLERANCE` of the highest
    as tied: with ``rescore`` each tied point (its first visit) is scored again by
    ``rescore(t)`` and the first highest of those scores wins, which is the point the reference
    walk would choose; without it, the first tied point in chain order.
    """
    if reference:
        return int(np.argmax(trace))
    top = float(trace.max())
    tied = np.flatnonzero(trace >= top - TIE_TOLERANCE - TIE_RELATIVE * abs(top))
    if rescore is None or tied.size == 1:
        return int(tied[0])
    moved = np.ones(tied.size, dtype=bool)
    later = tied > 0
    moved[later] = (chain[tied[later]] != chain[tied[later] - 1]).any(axis=1)
    first_visits = tied[moved]
    scores = [rescore(int(t)) for t in first_visits]
    return int(first_visits[int(np.argmax(scores))])


def q_operator(P: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """``L[y, (x, a)] = Q^pi(x, a; e_y)``, flattened so that ``Q^pi(.; r) = r @ L``.

    Row ``y`` of ``policy_evaluation(P, I, gamma, pi)`` is ``V^pi`` for the unit
    reward ``e_y``, i.e. column ``y`` of ``(I - gamma P_pi)^{-1}``.
    """
    n_states = P.shape[1]
    unit = np.eye(n_states)
    V_unit = policy_evaluation(P, unit, gamma, policy)
    return bellman_q(P, unit, gamma, V_unit).reshape(n_states, -1)


def state_action_q_operator(P: np.ndarray, gamma: float, policy: np.ndarray) -> np.ndarray:
    """``L[(z, b), (x, a)] = Q^pi(x, a; e_(z, b))`` for a reward ``R[x, a]``, flattened.

    ``Q^pi(x, a) = R(x, a) + gamma sum_y P_a(x, y) V^pi(y)`` and ``V^pi = M R_pi`` with
    ``M = (I - gamma P_pi)^{-1}`` and ``R_pi(z) = R(z, pi(z))``, so
    ``L[(z, b), (x, a)] = [z = x, b = a] + gamma [b = pi(z)] sum_y P_a(x, y) M[y, z]``.
    """
    n_actions, n_states, _ = P.shape
    M = np.linalg.inv(np.eye(n_states) - gamma * policy_matrix(P, policy))
    G = np.einsum("axy,yz->zxa", P, M)
    chosen = np.zeros((n_states, n_actions))
    chosen[np.arange(n_states), policy] = 1.0
    L = gamma * chosen[:, :, None, None] * G[:, None, :, :]
    n = n_states * n_actions
    return np.eye(n) + L.reshape(n, n)


class Proposal(NamedTuple):
    """A move :class:`OperatorWalk` evaluated: the reward, its policy and ``Q``."""

    r: np.ndarray
    policy: np.ndarray
    Q: np.ndarray
    solved: bool


class OperatorWalk:
    """A walker (see the module) through the cached operators ``L_pi``, or solving from scratch.

    ``r`` is the start reward (flat, of a reward of ``shape``: :func:`q_operator` for a state
    reward, :func:`state_action_q_operator` for ``R[x, a]``); ``log_likelihood_of(Q)`` scores a
    ``Q[x, a]``.  With ``warm_start=False`` every proposal is solved by policy iteration from the
    all-zeros policy.
    """

    is_reference = True

    def __init__(self, P: np.ndarray, gamma: float, r: np.ndarray, shape: tuple[int, ...],
                 log_likelihood_of: Callable[[np.ndarray], float], warm_start: bool = True) -> None:
        self.P, self.gamma, self.shape, self.warm_start = P, gamma, shape, warm_start
        self.n_actions, self.n_states, _ = P.shape
        self.r = np.array(r, dtype=float)
        self.score = log_likelihood_of
        self.operators: dict[bytes, np.ndarray] = {}
        self.build = q_operator if len(shape) == 1 else state_action_q_operator
        self.all_states = np.arange(self.n_states)

    def q_of(self, policy: np.ndarray, r: np.ndarray) -> np.ndarray:
        """``Q^pi(x, a; r)`` through the cached linear operator of ``pi`` (``r`` flat)."""
        key = policy.tobytes()
        if key not in self.operators:
            if len(self.operators) >= OPERATOR_CACHE:
                self.operators.clear()
            self.operators[key] = self.build(self.P, self.gamma, policy)
        return (r @ self.operators[key]).reshape(self.n_states, self.n_actions)

    def _solved(self, r: np.ndarray, policy0: np.ndarray | None = None):
        return policy_iteration(self.P, r.reshape(self.shape), self.gamma, policy0=policy0, atol=GREEDY_TOLERANCE)

    def begin(self) -> float:
        solve = self._solved(self.r)
        self.policy = solve.policy
        return self.score(self.q_of(self.policy, self.r) if self.warm_start else solve.Q)

    def propose(self, i: int, value: float) -> Proposal:
        r_new = self.r.copy()
        r_new[i] = value
        if not self.warm_start:
            solve = self._solved(r_new)
            return Proposal(r_new, solve.policy, solve.Q, True)
        policy, Q = self.policy, self.q_of(self.policy, r_new)
        if (Q.max(axis=1) > Q[self.all_states, policy] + GREEDY_TOLERANCE).any():
            policy = self._solved(r_new, policy).policy
            return Proposal(r_new, policy, self.q_of(policy, r_new), True)
        return Proposal(r_new, policy, Q, False)

    def log_likelihood(self, proposal: Proposal) -> float:
        return self.score(proposal.Q)

    def accept(self, i: int, value: float, proposal: Proposal) -> None:
        self.r, self.policy = proposal.r, proposal.policy

    def policy_actions(self) -> np.ndarray:
        return self.policy
