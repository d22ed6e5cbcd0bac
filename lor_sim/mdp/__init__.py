"""Finite-MDP mathematics (numpy only): solvers, Q-learning, Bayesian IRL.

Layout: ``P[a, x, y]``, ``r[x]``, ``Q[x, a]``.  Nothing here imports MuJoCo or
knows the recycling game.
"""

from lor_sim.mdp.solvers import (
    DEFAULT_TOLERANCE,
    FiniteMDP,
    PolicyIterationResult,
    ValueIterationResult,
    bellman_q,
    chain_value,
    greedy_policy,
    optimal_actions,
    policy_evaluation,
    policy_iteration,
    policy_matrix,
    q_from_v,
    state_action_bellman_q,
    stationary_distribution,
    validate_model,
    value_iteration,
    value_iteration_result,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "FiniteMDP",
    "PolicyIterationResult",
    "ValueIterationResult",
    "bellman_q",
    "chain_value",
    "greedy_policy",
    "optimal_actions",
    "policy_evaluation",
    "policy_iteration",
    "policy_matrix",
    "q_from_v",
    "state_action_bellman_q",
    "stationary_distribution",
    "validate_model",
    "value_iteration",
    "value_iteration_result",
]
