"""Methods 4.2.1 and 4.2.2: no reward is defined; the learner builds one (§4.2).

* Method 4.2.1 (emulation) takes the last state ``x_N`` of a sequence of states as
  the goal and builds ``r(x) = +10`` at ``x_N``, ``-1`` elsewhere.  It is solved by
  value iteration when the model is known (what Table 2 uses), or by Q-learning
  against the world when it is not.
* Method 4.2.2 (true imitation) infers the reward with Bayesian IRL
  (:mod:`lor_sim.mdp.birl`) from the demonstrated pairs, with the known model or
  one estimated from the demonstration's transitions (Table 3, "No Model").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import GOAL_REWARD, STEP_REWARD
from lor_sim.lor.demonstration import Demonstration, DemonstrationError
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning
from lor_sim.mdp.solvers import greedy_policy, value_iteration


def goal_state_reward(goal: int, n_states: int) -> np.ndarray:
    """Method 4.2.1's reward: ``+10`` at the goal state, ``-1`` elsewhere."""
    if not 0 <= goal < n_states:
        raise ValueError(f"goal state {goal} out of range 0..{n_states - 1}")
    r = np.full(n_states, STEP_REWARD)
    r[goal] = GOAL_REWARD
    return r


@dataclass(frozen=True)
class LearntTask:
    """A reward built from a demonstration and the policy optimal for it."""

    method: str
    reward: np.ndarray
    Q: np.ndarray
    policy: np.ndarray
    solver: str
    goal: int | None = None


def demo_goal(demo: Demonstration) -> int:
    """The goal of Method 4.2.1: the last state the demonstration reaches.  On the recycling table a
    last step from the empty table only restarts the game (a person who cleared it and pressed once
    more): the goal is then the empty table it restarted from, not the start the robot drew."""
    if demo.kind == "state-actions":
        raise DemonstrationError("Method 4.2.1 needs the demonstration's states; a state-actions one has no final state")
    path = demo.x if demo.kind == "states" else np.append(demo.x, demo.y[-1])
    game = demo.task.game
    if game is not None and len(path) >= 2 and path[-2] == game.empty_index:
        return int(game.empty_index)
    return int(path[-1])


def learn_goal_state(
    demo: Demonstration,
    P: np.ndarray,
    gamma: float = GAMMA,
    solver: str = "value-iteration",
    rng: np.random.Generator | None = None,
    q_steps: int = 5000,
) -> LearntTask:
    """Method 4.2.1: goal reward from the last state, then value iteration or Q-learning.

    ``solver="q-learning"`` learns from ``q_steps`` interactions sampled from
    ``P`` (the learner does not read ``P``, only the sampled moves), with the
    package's default exploration schedule; ``rng`` is then required.
    """
    goal = demo_goal(demo)
    reward = goal_state_reward(goal, P.shape[-1])
    if solver == "value-iteration":
        _, Q = value_iteration(P, reward, gamma)
    elif solver == "q-learning":
        if rng is None:
            raise ValueError("solver 'q-learning' needs a numpy Generator (rng)")
        config = QLearningConfig(steps=q_steps, gamma=gamma, epsilon_start=0.5, epsilon_end=0.05)
        start = np.array([demo.task.draw_start(rng)])
        Q = q_learning(P, reward, np.zeros((1, P.shape[-1], P.shape[0])), start, draw_uniforms([rng], q_steps), config).Q[0]
    else:
        raise ValueError(f"unknown solver {solver!r}; expected 'value-iteration' or 'q-learning'")
    return LearntTask("4.2.1", reward, Q, greedy_policy(Q), solver, goal)


def policy_agreement(policy: np.ndarray, states: np.ndarray, actions: np.ndarray) -> tuple[int, int]:
    """How many demonstrated pairs ``(x_i, a_i)`` the policy reproduces, out of how many."""
    states = np.asarray(states, int)
    actions = np.asarray(actions, int)
    return int((policy[states] == actions).sum()), int(len(states))


__all__ = [
    "LearntTask",
    "demo_goal",
    "goal_state_reward",
    "learn_goal_state",
    "policy_agreement",
]
