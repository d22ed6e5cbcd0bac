"""The references the incremental PolicyWalk is measured and tested against.

:func:`reference_policy_walk` is the cached-operator walk (a dense ``L_pi`` per policy, ``Q``
recomputed from ``r`` at every step, :class:`lor_sim.mdp.walk_chain.OperatorWalk`), which
:func:`lor_sim.mdp.birl.policy_walk` runs with ``incremental=False``.  :func:`optimal_demonstration` draws the demonstrations the tests
and the benchmark use.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from lor_sim.mdp.birl import policy_walk
from lor_sim.mdp.solvers import greedy_policy

reference_policy_walk = partial(policy_walk, incremental=False)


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
