"""One learner on one demonstration (the ``learn`` command), for every method."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, STATES
from lor_sim.game.rules import NON_EMPTY_STATES, reward_vector, transition_matrix
from lor_sim.lor.demonstration import Demonstration
from lor_sim.lor.known_task import METHODS as KNOWN_TASK_METHODS
from lor_sim.lor.known_task import initial_q
from lor_sim.lor.unknown_task import learn_goal_state
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning
from lor_sim.mdp.solvers import greedy_policy, optimal_actions, value_iteration

UNKNOWN_TASK_METHODS = ("4.2.1", "4.2.2")
ALL_METHODS = KNOWN_TASK_METHODS + UNKNOWN_TASK_METHODS


def policy_dict(policy: np.ndarray) -> dict[str, str]:
    return {STATES[x]: ACTIONS[int(a)] for x, a in enumerate(policy)}


def true_optimal_mask(gamma: float) -> np.ndarray:
    """``[x, a]``: actions optimal for the true task."""
    _, Q = value_iteration(transition_matrix(), reward_vector(), gamma)
    return optimal_actions(Q, atol=1e-6)


def non_optimal_states(policy: np.ndarray, gamma: float) -> list[str]:
    mask = true_optimal_mask(gamma)
    return [STATES[x] for x, a in enumerate(policy) if not mask[x, int(a)]]


@dataclass(frozen=True)
class LearnReport:
    method: str
    policy: np.ndarray
    data: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"method": self.method, "policy": policy_dict(self.policy), **self.data}


def learn_known_task(
    method: str, demo: Demonstration | None, seed: int, steps: int = 200, gamma: float = 0.9
) -> LearnReport:
    """Methods pure-rl and 4.1.1-4.1.4: ``Q0`` from the demonstration, then Q-learning."""
    P, r = transition_matrix(), reward_vector()
    config = QLearningConfig(steps=steps, gamma=gamma)
    Q0 = initial_q(method, demo, P, r, config)
    rng = np.random.default_rng(seed)
    start = np.array([NON_EMPTY_STATES[rng.integers(len(NON_EMPTY_STATES))]])
    run = q_learning(P, r, Q0[None], start, draw_uniforms([rng], steps), config, goal_state=EMPTY_INDEX)
    policy = greedy_policy(run.Q[0])
    return LearnReport(
        method,
        policy,
        {
            "seed": seed,
            "steps": steps,
            "goal_fraction": float(run.goal_visits[0] / steps),
            "total_reward": float(run.rewards[0].sum()),
            "initial_policy": policy_dict(greedy_policy(Q0)),
            "non_optimal_states": non_optimal_states(policy, gamma),
            "settings": {
                "gamma": gamma,
                "epsilon_start": config.epsilon_start,
                "epsilon_end": config.epsilon_end,
                "lr_exponent": config.lr_exponent,
            },
        },
    )


def learn_goal(demo: Demonstration, seed: int, solver: str = "value-iteration", gamma: float = 0.9) -> LearnReport:
    """Method 4.2.1 on one demonstration."""
    task = learn_goal_state(demo, transition_matrix(), gamma, solver, np.random.default_rng(seed))
    return LearnReport(
        "4.2.1",
        task.policy,
        {
            "seed": seed,
            "solver": solver,
            "goal": STATES[task.goal],
            "reward": [float(v) for v in task.reward],
            "non_optimal_states": non_optimal_states(task.policy, gamma),
        },
    )
