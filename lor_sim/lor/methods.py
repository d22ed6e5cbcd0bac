"""One learner on one demonstration, for every method of :mod:`lor_sim.lor.registry`: :func:`learn`."""

from __future__ import annotations

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.lor.demonstration import Demonstration, DemonstrationError
from lor_sim.lor.initial_q import initial_q
from lor_sim.lor.learnt import (  # noqa: F401  (the learners' report and Method 4.2.2's settings, named here too)
    BIRL_DEFAULTS,
    BIRL_MAX_STATES,
    ESTIMATES,
    LearnReport,
    infer_reward,
    non_optimal_states,
    policy_dict,
)
from lor_sim.lor.combined import learn_combined
from lor_sim.lor.registry import Combination, method as registered
from lor_sim.lor.unknown_task import learn_goal_state
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning
from lor_sim.mdp.birl import REWARD_KINDS as BIRL_REWARDS
from lor_sim.mdp.solvers import greedy_policy
from lor_sim.task import Task, as_task

SOLVERS = ("value-iteration", "q-learning")
"""How Method 4.2.1 solves its goal reward."""
MODELS = ("known", "estimated")
"""Method 4.2.2's transition model: the task's, or one estimated from the demonstration."""
# BIRL_REWARDS: Method 4.2.2's reward, ``r(x)`` (the paper's) or ``r(x, a)`` (§6's action level).


def expected_goal_fraction(policy: np.ndarray, steps: int = 200, task: Task | None = None) -> float:
    """Expected share of ``steps`` steps at a goal state following ``policy``, exactly.

    The start is the task's start distribution (the recycling game: uniform over its non-empty
    states), and the state distribution is propagated along the policy (no sampling): the
    recycling game's deterministic successors, any other task's ``P_pi``.  A policy that loops
    in some state scores the share of starts that never reach it.
    """
    task = as_task(task)
    if task.game is None:
        return _goal_fraction_of_chain(np.asarray(policy, dtype=int), steps, task)
    game = task.game
    n, goal = game.n_states, game.empty_index
    nxt = game.successors()[np.asarray(policy, dtype=int), np.arange(n)]
    starts = list(game.non_empty_states)
    d = np.zeros(n)
    d[starts] = 1.0 / len(starts)
    dense = n <= DENSE_CHAIN_STATES
    if dense:  # P_pi as a matrix, row goal uniform over the starts (the paper's game: as it always was)
        P_pi = np.zeros((n, n))
        P_pi[np.arange(1, n), nxt[1:]] = 1.0
        P_pi[goal, starts] = 1.0 / len(starts)
    total = 0.0
    for _ in range(steps):
        total += d[goal]
        if dense:
            d = d @ P_pi
        else:
            restart = d[goal] / len(starts)
            d = np.bincount(nxt[1:], weights=d[1:], minlength=n)
            d[starts] += restart
    return float(total / steps)


DENSE_CHAIN_STATES = 1024
"""Up to this many states :func:`expected_goal_fraction` propagates through the matrix ``P_pi``;
above, through the policy's successors (same sums, in another order)."""


def _goal_fraction_of_chain(policy: np.ndarray, steps: int, task: Task) -> float:
    """:func:`expected_goal_fraction` on any task: ``d_{t+1} = d_t P_pi`` from the start
    distribution (a sparse ``P_pi`` for a sparse model)."""
    from lor_sim.mdp.solvers import policy_matrix

    P_pi = policy_matrix(task.model(), policy)
    goal = task.goal_mask
    d, total = np.array(task.start, dtype=float), 0.0
    for _ in range(steps):
        total += float(d[goal].sum())
        d = np.asarray(d @ P_pi).reshape(-1)
    return total / steps


def learn(
    method: str, demo: Demonstration | None, seed: int, *, steps: int = 200, solver: str = "value-iteration",
    model: str = "known", alpha: float | None = None, chain_steps: int | None = None, reward: str | None = None,
    task: Task | None = None, estimate: str = "map",
) -> LearnReport:
    """The policy ``method`` (any id of :data:`lor_sim.lor.registry.REGISTRY`, or a combination such
    as ``4.2.2+4.1.1``: :func:`lor_sim.lor.combined.learn_combined`) learns from
    ``demo`` (``None`` for pure RL): ``steps`` Q-learning steps (pure RL, 4.1.x); ``solver``
    (4.2.1); ``model``, ``alpha``, ``chain_steps`` and ``reward`` (4.2.2; ``reward`` defaults
    to the id's, ``r(x, a)`` for ``4.2.2:state-action``; ``estimate``: the MAP reward's policy, the
    paper's, or the posterior mean's, :data:`ESTIMATES`).  The task is the demonstration's;
    ``task`` (default the paper's game; a ``Game`` stands for its task) is pure RL's, and must
    be the demonstration's if both are given."""
    entry = registered(method)
    if entry.demo_kind is not None and demo is None:
        raise ValueError(f"method {method} needs `demo=FILE`")
    task = task_of(demo, task)
    if isinstance(entry, Combination):
        if reward == "state-action" and entry.reward_kind != "state-action":  # the id says what its reward is
            raise ValueError(f"combination {entry.id}: its id names its reward; for 4.2.2's r(x, a) write "
                             "4.2.2:state-action in it (4.2.2:state-action+4.1.1)")
        return learn_combined(entry, demo, seed, steps=steps, alpha=alpha, chain_steps=chain_steps,
                              estimate=estimate, gamma=task.gamma)
    if entry.base == "4.2.1":
        return learn_goal(demo, seed, solver=solver, gamma=task.gamma)
    if entry.base == "4.2.2":
        return learn_birl(demo, seed, alpha=alpha, model=model, n_steps=chain_steps, gamma=task.gamma,
                          reward=entry.reward if reward is None else reward, estimate=estimate)
    return learn_known_task(method, demo, seed, steps=steps, gamma=task.gamma, task=task)


def task_of(demo: Demonstration | None, task: Task | None = None) -> Task:
    """The task a learner plays: the demonstration's, else ``task``, else the paper's game; a
    ``DemonstrationError`` if ``task`` is given and is not the demonstration's."""
    if demo is None:
        return as_task(task)
    if task is not None and as_task(task) != demo.task:
        raise DemonstrationError(f"the demonstration is of {demo.task.describe()}, "
                                 f"not of {as_task(task).describe()} asked for")
    return demo.task


def learn_policy(method: str, demo: Demonstration | None, seed: int, task: Task | None = None
                 ) -> tuple[np.ndarray, dict]:
    """The policy ``method`` learns from a demonstration of any kind, read as the kind the
    method needs (:func:`learn` with the defaults), and what it reports.  A watched
    transitions demonstration gets the known task's ``r(x)`` for 4.1.4, and 4.1.1 reads
    its triplets' ``(x, y)`` (no gap between two seen steps is bridged)."""
    entry = registered(method)
    kind = entry.demo_kind
    if isinstance(entry, Combination):
        if demo is not None and "r" in entry.fields and demo.kind == "transitions":
            demo = with_known_rewards(demo)  # 4.1.4 with the known reward
    elif demo is not None and kind is not None:
        if demo.kind == "transitions" and kind == "transition-rewards":
            demo = with_known_rewards(demo)
        elif not (demo.kind == "transitions" and kind == "states" and registered(method).task == "known"):
            demo = demo.as_kind(kind)
    report = learn(method, demo if kind else None, seed, task=task_of(demo, task))  # pure RL: the demo's task
    data = report.to_json()
    data.pop("policy")
    return report.policy, data


def with_known_rewards(demo: Demonstration) -> Demonstration:
    """The transitions with ``r = r(x)``, the known task's reward of each state seen (§4.1:
    the task is known), for Method 4.1.4, which replays reward tuples (a watched
    demonstration has no rewards); ``R(x, a)`` for a task whose reward is one."""
    if demo.kind != "transitions":
        raise DemonstrationError(f"rewards can be added to a transitions demonstration, not a {demo.kind} one")
    reward = demo.task.reward
    return Demonstration("transition-rewards", demo.x, demo.a,
                         reward[demo.x] if reward.ndim == 1 else reward[demo.x, demo.a], demo.y,
                         demo.expert, demo.world, demo.seed, dict(demo.extra), demo.task)


def learn_known_task(
    method: str, demo: Demonstration | None, seed: int, steps: int = 200, gamma: float = GAMMA,
    task: Task | None = None,
) -> LearnReport:
    """Methods pure-rl and 4.1.1-4.1.4: ``Q0`` from the demonstration, then Q-learning in its task."""
    task = task_of(demo, task)
    P, r = task.model(), task.reward
    config = QLearningConfig(steps=steps, gamma=gamma)
    Q0 = initial_q(method, demo, P, r, config)
    rng = np.random.default_rng(seed)
    start = np.array([task.draw_start(rng)])
    run = q_learning(P, r, Q0[None], start, draw_uniforms([rng], steps), config, goal_state=task.goal)
    policy = greedy_policy(run.Q[0])
    return LearnReport(
        method,
        policy,
        {
            "seed": seed,
            "steps": steps,
            "goal_fraction": float(run.goal_visits[0] / steps),
            "total_reward": float(run.rewards[0].sum()),
            "initial_policy": policy_dict(greedy_policy(Q0), task),
            "non_optimal_states": non_optimal_states(policy, gamma, task),
            "settings": {
                "gamma": gamma,
                "epsilon_start": config.epsilon_start,
                "epsilon_end": config.epsilon_end,
                "lr_exponent": config.lr_exponent,
            },
        },
        task,
    )


def learn_goal(demo: Demonstration, seed: int, solver: str = "value-iteration", gamma: float = GAMMA) -> LearnReport:
    """Method 4.2.1 on one demonstration."""
    task = demo.task
    learnt = learn_goal_state(demo, task.model(), gamma, solver, np.random.default_rng(seed))
    return LearnReport(
        "4.2.1",
        learnt.policy,
        {
            "seed": seed,
            "solver": solver,
            "goal": task.states[learnt.goal],
            "reward": [float(v) for v in learnt.reward],
            "non_optimal_states": non_optimal_states(learnt.policy, gamma, task),
        },
        task,
    )


# ------------------------------------------------------------------ Method 4.2.2

def run_birl(
    demo: Demonstration,
    seed: int,
    alpha: float | None = None,
    model: str = "known",
    n_steps: int | None = None,
    gamma: float = GAMMA,
    reward: str = "state",
):
    """Method 4.2.2 (Bayesian IRL) on a transitions demonstration; returns the BIRLResult.

    ``reward`` is ``"state"`` (``r(x)``) or ``"state-action"`` (``r(x, a)``)."""
    from lor_sim.lor.demonstration import DemonstrationError

    if "y" not in demo.fields:
        if model == "estimated" or "a" not in demo.fields:
            raise DemonstrationError(
                f"Method 4.2.2 needs a transitions demonstration (x, a, y); got a {demo.kind} one"
            )
    if model not in MODELS:
        raise ValueError(f"unknown model {model!r}; expected 'known' or 'estimated'")
    if reward not in BIRL_REWARDS:
        raise ValueError(f"unknown reward {reward!r}; expected one of {', '.join(BIRL_REWARDS)}")
    if demo.task.n_states > BIRL_MAX_STATES:
        raise ValueError(f"Method 4.2.2 plans on the dense model: up to {BIRL_MAX_STATES} states (the recycling "
                         f"game at five slots); {demo.task.describe()} is too large")
    ys = demo.y if "y" in demo.fields else np.zeros(len(demo.x), dtype=int)
    return infer_reward(demo.x, demo.a, ys, np.random.default_rng(seed),
                        P=demo.task.transition_matrix() if model == "known" else None, alpha=alpha,
                        n_steps=n_steps, gamma=gamma, reward=reward, task=demo.task)


def learn_birl(
    demo: Demonstration, seed: int, alpha: float | None = None, model: str = "known", n_steps: int | None = None,
    gamma: float = GAMMA, reward: str = "state", estimate: str = "map",
) -> LearnReport:
    """Method 4.2.2 on one demonstration: MAP reward, its optimal policy and the imitation metric.

    ``reward`` (``"state"`` or ``"state-action"``): what the inferred reward depends on;
    the JSON's ``reward`` is ``r[x]``, or ``r[x][a]`` for a state-action reward.  ``estimate``
    (:data:`ESTIMATES`): the policy is optimal for the MAP reward (the paper's) or for the
    posterior mean (then the JSON says ``"estimate": "mean"``)."""
    from lor_sim.lor.unknown_task import policy_agreement

    if estimate not in ESTIMATES:
        raise ValueError(f"unknown estimate {estimate!r}; expected one of {', '.join(ESTIMATES)}")
    result = run_birl(demo, seed, alpha, model, n_steps, gamma, reward)
    policy = result.map_policy if estimate == "map" else result.mean_policy
    matched, total = policy_agreement(policy, demo.x, demo.a)
    return LearnReport(
        "4.2.2",
        policy,
        {
            **({} if estimate == "map" else {"estimate": estimate}),
            "seed": seed,
            "model": model,
            "alpha": result.alpha,
            "reward_kind": reward,
            "reward": result.map_reward.tolist(),
            "posterior_mean_reward": result.mean_reward.tolist(),
            "log_likelihood": float(result.map_log_likelihood),
            "acceptance_rate": float(result.acceptance_rate),
            "chain_steps": int(len(result.log_posterior_trace)),
            "policy_iterations": int(result.n_policy_iterations),
            "demonstrated_actions_reproduced": [matched, total],
            "non_optimal_states": non_optimal_states(policy, gamma, demo.task),
        },
        demo.task,
    )
