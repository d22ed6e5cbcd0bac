"""Methods in combination (§6): what to do from the demonstration, how from trial and error.

A :class:`~lor_sim.lor.registry.Combination` holds one thing per slot.  From one demonstration
it takes

* **a reward** (:func:`hold`): Method 4.2.1's goal reward (``+10`` at the last state shown, ``-1``
  elsewhere), Method 4.2.2's inferred reward (the MAP point of the PolicyWalk chain, the paper's,
  or the chain's posterior mean: ``estimate``), or the known task's;
* **a model** its parts read: the task's (``known-model``) or ``P_hat`` estimated from the
  demonstration's transitions as Method 4.1.3 does (pairs never shown: the ``"terminal"``
  rule), which is all a learner that knows no model has -- Method 4.2.2 infers its reward on it,
  Method 4.1.1 values its observed chain on it;
* **an initial Q** (:func:`initial_q_of`): Method 4.1.1's, 4.1.2's, 4.1.3's or 4.1.4's, each
  computed with the reward it holds (4.1.4 replays the tuples ``(x, a, r_hat(x), y)``: the
  demonstrator's own rewards are the task's, which the learner does not know), or zero;

and then learns by Q-learning in the world from that ``Q0`` (:func:`learn_combined`): it sees
the world's transitions but not the world's reward, only the one it holds.  What is measured is
the world's: the share of steps at a goal state, which the learner never sees.

How the confidence ``alpha`` and the posterior's spread enter: ``alpha`` is PolicyWalk's
confidence in the demonstrator (§4.4): higher, the chain keeps only rewards under which the
demonstrated actions are near-greedy.  The MAP reward is one point of the chain; the posterior
mean averages the chain after burn-in, so in the states the demonstration never shows, where the
likelihood says nothing, it stays near the prior's mean (zero) instead of a value the walk happened
to pass through.  Both are measured by ``reproduce combined``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.lor.demonstration import Demonstration, DemonstrationError
from lor_sim.lor.initial_q import q0_state_actions, q0_state_sequence, q0_transition_rewards, q0_transitions
from lor_sim.lor.learnt import BIRL_MAX_STATES, ESTIMATES, LearnReport, infer_reward, non_optimal_states, policy_dict
from lor_sim.lor.registry import Combination
from lor_sim.lor.unknown_task import demo_goal, goal_state_reward, policy_agreement
from lor_sim.mdp.estimation import estimate_transition_model
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning
from lor_sim.mdp.solvers import greedy_policy


@dataclass(frozen=True)
class Holding:
    """What a combination holds after reading one demonstration: the model its parts read
    (``None``: no part reads one), its reward per estimate (``"map"`` and ``"mean"`` for Method
    4.2.2, one reward under ``"map"`` otherwise) and what its reward source reports."""

    model: np.ndarray | None
    rewards: dict[str, np.ndarray]
    info: dict = field(default_factory=dict)

    def reward(self, estimate: str = "map") -> np.ndarray:
        if estimate not in self.rewards:
            raise ValueError(f"estimate {estimate!r} is Method 4.2.2's (the MAP reward or the posterior mean); this "
                             "combination's reward is not inferred by 4.2.2")
        return self.rewards[estimate]


def check_demonstration(combination: Combination, demo: Demonstration) -> None:
    """A ``DemonstrationError`` naming the fields the combination reads that ``demo`` lacks."""
    have = set(demo.fields)
    missing = [f for f in combination.fields if f not in have]
    if missing:
        raise DemonstrationError(
            f"combination {combination.id} reads fields {', '.join(combination.fields)} of a demonstration (a "
            f"{combination.demo_kind} one serves); the demonstration is a {demo.kind} one, without "
            f"{', '.join(missing)}")
    dense = combination.reward.startswith("4.2.2") or (combination.uses_model and combination.model == "estimated")
    if dense and demo.task.n_states > BIRL_MAX_STATES:
        raise ValueError(f"combination {combination.id} reads a dense model (4.2.2's inference, or one estimated from "
                         f"the demonstration): up to {BIRL_MAX_STATES} states; {demo.task.describe()} is too large")


def model_of(combination: Combination, demo: Demonstration) -> np.ndarray | None:
    """The model the combination's parts read: ``P_hat`` of the demonstration (the ``"terminal"``
    rule), the task's, or ``None`` where no part reads one."""
    if not combination.uses_model:
        return None
    if combination.model == "known":
        return demo.task.transition_matrix()
    task = demo.task
    return estimate_transition_model(demo.x, demo.a, demo.y, task.n_states, task.n_actions)


def hold(combination: Combination, demo: Demonstration, rng: np.random.Generator, *, alpha: float | None = None,
         chain_steps: int | None = None) -> Holding:
    """The model and the reward(s) ``combination`` takes from ``demo`` (``rng``: Method 4.2.2's
    chain); ``alpha`` and ``chain_steps`` override :data:`~lor_sim.lor.learnt.BIRL_DEFAULTS`."""
    check_demonstration(combination, demo)
    task = demo.task
    model = model_of(combination, demo)
    if combination.reward == "known":
        return Holding(model, {"map": np.asarray(task.reward, dtype=float)})
    if combination.reward == "4.2.1":
        goal = demo_goal(demo)
        return Holding(model, {"map": goal_state_reward(goal, task.n_states)}, {"goal": task.states[goal]})
    ys = demo.y if "y" in demo.fields else np.zeros(len(demo.x), dtype=int)
    result = infer_reward(demo.x, demo.a, ys, rng, P=model, alpha=alpha, n_steps=chain_steps, gamma=task.gamma,
                          reward=combination.reward_kind, task=task)
    info = {"alpha": result.alpha, "log_likelihood": float(result.map_log_likelihood),
            "acceptance_rate": float(result.acceptance_rate), "chain_steps": int(len(result.log_posterior_trace))}
    return Holding(model, {"map": result.map_reward, "mean": result.mean_reward}, info)


def initial_q_of(combination: Combination, demo: Demonstration, reward: np.ndarray, model: np.ndarray | None,
                 config: QLearningConfig) -> np.ndarray:
    """``Q0[x, a]`` of the combination's start, computed with ``reward`` (the one it holds) and
    ``model`` (:func:`model_of`)."""
    task = demo.task
    n, k = task.n_states, task.n_actions
    start = combination.start
    if start == "zero":
        return np.zeros((n, k))
    if start == "4.1.1":
        x, y = (demo if demo.kind != "state-actions" else demo.as_kind("states")).path_transitions()
        return q0_state_sequence(x[None], y[None], np.ones((1, len(x)), bool), model, reward, config.gamma)[0]
    mask = np.ones((1, len(demo.x)), bool)
    if start == "4.1.2":
        return q0_state_actions(demo.x[None], demo.a[None], mask, n, k)[0]
    if start == "4.1.3":
        return q0_transitions(demo.x[None], demo.a[None], demo.y[None], mask, reward, config.gamma, k)[0]
    if combination.reward == "known":
        rewards = demo.r
    else:
        rewards = reward[demo.x] if reward.ndim == 1 else reward[demo.x, demo.a]
    return q0_transition_rewards(demo.x[None], demo.a[None], rewards[None], demo.y[None], mask, n, k, config)[0]


def learn_combined(combination: Combination, demo: Demonstration, seed: int, *, steps: int = 200,
                   alpha: float | None = None, chain_steps: int | None = None, estimate: str = "map",
                   gamma: float = GAMMA) -> LearnReport:
    """The combination on one demonstration: it holds a reward and a model (:func:`hold`), starts
    from its ``Q0`` (:func:`initial_q_of`) and runs ``steps`` Q-learning steps in the demonstration's
    task with the reward it holds.  ``goal_fraction`` is the world's (the share of steps at a goal);
    ``total_reward`` the reward the learner held, ``true_total_reward`` the world's."""
    if estimate not in ESTIMATES:
        raise ValueError(f"unknown estimate {estimate!r}; expected one of {', '.join(ESTIMATES)}")
    task = demo.task
    inference, learning = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
    holding = hold(combination, demo, inference, alpha=alpha, chain_steps=chain_steps)
    reward = holding.reward(estimate)
    config = QLearningConfig(steps=steps, gamma=gamma)
    Q0 = initial_q_of(combination, demo, reward, holding.model, config)
    start = np.array([task.draw_start(learning)])
    run = q_learning(task.model(), reward, Q0[None], start, draw_uniforms([learning], steps), config,
                     goal_state=task.goal)
    policy = greedy_policy(run.Q[0])
    true = task.reward[run.states[0]] if task.reward.ndim == 1 else task.reward[run.states[0], run.actions[0]]
    matched, total = policy_agreement(policy, demo.x, demo.a) if "a" in demo.fields else (None, len(demo.x))
    data = {
        "combination": combination.to_dict(),
        **({"estimate": estimate} if combination.reward.startswith("4.2.2") else {}),
        "seed": seed,
        "steps": steps,
        "goal_fraction": float(run.goal_visits[0] / steps),
        "total_reward": float(run.rewards[0].sum()),
        "true_total_reward": float(true.sum()),
        **holding.info,
        "reward": reward.tolist(),
        "initial_policy": policy_dict(greedy_policy(Q0), task),
        **({} if matched is None else {"demonstrated_actions_reproduced": [matched, total]}),
        "non_optimal_states": non_optimal_states(policy, gamma, task),
    }
    return LearnReport(combination.id, policy, data, task)
