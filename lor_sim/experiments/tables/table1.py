"""The §5 experiment with a known task: Table 1 and Figures 3-6, on the paper's game or any task.

Each of ``n_seeds`` runs draws, from its own ``SeedSequence([seed, run])``, one
stream for the expert's demonstration and one for the learner.  The same
streams serve every method and expert (common random numbers), so the
differences between rows are the methods', not the dice's.  A run's result
does not depend on how many other runs share its batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lor_sim.lor.experts import (
    DEFAULT_DEMO_STEPS,
    DEFAULT_SUBOPTIMAL_PROB,
    EXPERTS,
    ROLLOUT_UNIFORMS,
    Rollouts,
    draw_starts,
    expert_policy,
    optimal_policy,
    rollout_batch,
)
from lor_sim.experiments.core.paper import PAPER_TABLE1
from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.lor.initial_q import initial_q_batch
from lor_sim.lor.registry import KNOWN_TASK_METHODS, REGISTRY
from lor_sim.mdp.qlearning import QLearningConfig, QLearningRun, draw_uniforms, q_learning
from lor_sim.mdp.solvers import policy_matrix, stationary_distribution
from lor_sim.task import Task, as_task



@dataclass(frozen=True)
class RunStreams:
    """Per-run random streams: the expert's and the learner's."""

    demo_starts: np.ndarray
    demo_uniforms: np.ndarray
    learn_starts: np.ndarray
    learn_uniforms: np.ndarray


def run_streams(seed: int, runs: range | np.ndarray, steps: int, demo_steps: int,
                task: Task | None = None, starts: str = "task") -> RunStreams:
    """Draw the streams of the given run indices (independent of the batch) in ``task``; the
    demonstrations start as ``starts`` says (:func:`~lor_sim.lor.experts.draw_starts`), the
    learner from the task's start distribution."""
    demo_rngs, learn_rngs = [], []
    for run in runs:
        demo_ss, learn_ss = np.random.SeedSequence([seed, int(run)]).spawn(2)
        demo_rngs.append(np.random.default_rng(demo_ss))
        learn_rngs.append(np.random.default_rng(learn_ss))
    demo_starts = draw_starts(demo_rngs, task, starts)
    demo_uniforms = np.stack([g.random((demo_steps, ROLLOUT_UNIFORMS)) for g in demo_rngs])
    learn_starts = draw_starts(learn_rngs, task)
    learn_uniforms = draw_uniforms(learn_rngs, steps)
    return RunStreams(demo_starts, demo_uniforms, learn_starts, learn_uniforms)


def demonstrations(expert: str, streams: RunStreams, gamma: float, suboptimal_prob: float,
                   task: Task | None = None) -> Rollouts:
    task = as_task(task)
    pi = expert_policy(expert, gamma, suboptimal_prob, task)
    return rollout_batch(pi, streams.demo_starts, streams.demo_uniforms, task.model(), task.reward, task.goal)


def learn_batch(
    method: str,
    demos: Rollouts | None,
    streams: RunStreams,
    config: QLearningConfig,
    P: np.ndarray | None = None,
    r: np.ndarray | None = None,
    unseen: str = "terminal",
    task: Task | None = None,
) -> QLearningRun:
    """Q-learning from each run's ``Q0`` (built by ``method`` from its demonstration); ``P``
    and ``r`` default to ``task``'s (:meth:`~lor_sim.task.task.Task.model`)."""
    task = as_task(task)
    P = task.model() if P is None else P
    r = task.reward if r is None else r
    n_runs = streams.learn_starts.shape[0]
    if method == "pure-rl" or demos is None:
        Q0 = np.zeros((n_runs, P.shape[1], P.shape[0]))
    else:
        x, a, rw, y, mask = demos.x, demos.a, demos.r, demos.y, demos.mask
        Q0 = initial_q_batch(method, x, a, rw, y, mask, P, r, config, unseen)
    return q_learning(P, r, Q0, streams.learn_starts, streams.learn_uniforms, config, goal_state=task.goal)


CEILING_STEPS = 20_000
"""The steps over which a task that is not a recycling game averages the optimal policy's goal
share from its start distribution (:func:`goal_fraction_ceiling`)."""


def goal_fraction_ceiling(gamma: float, task: Task | None = None) -> float:
    """Long-run fraction of steps at a goal state under the optimal policy (the recycling game:
    the empty table's stationary share; any other task: the share averaged over
    :data:`CEILING_STEPS` steps from its start, which a chain with several closed classes also has)."""
    from lor_sim.lor.methods import expected_goal_fraction

    task = as_task(task)
    if task.game is None:
        return expected_goal_fraction(optimal_policy(gamma, task), CEILING_STEPS, task)
    game = task.game
    if game.n_states > 1024:  # renewal: one goal step per cycle, 1 + d(x) steps from a uniform start x
        policy = optimal_policy(gamma, task)
        nxt = game.successors()[policy, np.arange(game.n_states)]
        x, steps = np.arange(1, game.n_states), np.zeros(game.n_states - 1)
        for _ in range(game.n_states):
            moving = x != game.empty_index
            if not moving.any():
                return float(1.0 / (1.0 + steps.mean()))
            steps += moving
            x = np.where(moving, nxt[np.maximum(x, 0)], x)
        return 0.0  # some start never reaches the goal
    P_pi = policy_matrix(game.transition_matrix(), optimal_policy(gamma, task))
    return float(stationary_distribution(P_pi)[game.empty_index])


@dataclass(frozen=True)
class KnownTaskResults:
    """Per-cell goal fractions ``[run]`` and total-reward curves ``[run, t]``."""

    seeds: int
    steps: int
    demo_steps: int
    config: QLearningConfig
    suboptimal_prob: float
    ceiling: float
    goal_fraction: dict[tuple[str, str], np.ndarray]
    total_reward: dict[tuple[str, str], np.ndarray]
    task: Task | None = None
    starts: str = "task"

    def table(self) -> dict:
        rows = {}
        for method in KNOWN_TASK_METHODS:
            rows[method] = {}
            for expert in EXPERTS:
                mean, lo, hi = mean_ci95(self.goal_fraction[(method, expert)])
                rows[method][expert] = {"mean": float(mean), "ci95": [float(lo), float(hi)]}
        task = as_task(self.task)
        about = {"paper": PAPER_TABLE1} if task.is_paper else {
            "task": task.describe(), "optimal_share": optimal_share(self.steps, self.config.gamma, task)}
        return {
            "seeds": self.seeds,
            "steps": self.steps,
            "ceiling": self.ceiling,
            "rows": rows,
            **about,
            "settings": {
                "gamma": self.config.gamma,
                "epsilon_start": self.config.epsilon_start,
                "epsilon_end": self.config.epsilon_end,
                "lr_exponent": self.config.lr_exponent,
                "demo_steps": self.demo_steps,
                "suboptimal_prob": self.suboptimal_prob,
                **({} if self.starts == "task" else {"demo_starts": self.starts}),
            },
        }


def optimal_share(steps: int, gamma: float, task: Task | None = None) -> float:
    """The expected share of ``steps`` steps at a goal state of the optimal policy from the task's
    start (:func:`~lor_sim.lor.methods.expected_goal_fraction`): the most a learner can reach in
    the horizon, against which a task's Table 1 is read."""
    from lor_sim.lor.methods import expected_goal_fraction

    return expected_goal_fraction(optimal_policy(gamma, task), steps, task)


def run_known_task(
    seeds: int = 1000,
    seed: int = 0,
    steps: int = 200,
    demo_steps: int = DEFAULT_DEMO_STEPS,
    config: QLearningConfig | None = None,
    suboptimal_prob: float = DEFAULT_SUBOPTIMAL_PROB,
    runs: np.ndarray | range | None = None,
    task: Task | None = None,
    starts: str = "task",
) -> KnownTaskResults:
    """Every cell of Table 1 (five learners x two experts) over ``seeds`` runs, in ``task`` (the
    paper's game by default; its ``gamma`` unless ``config`` says otherwise), the demonstrations
    starting as ``starts`` says."""
    if seeds < 1:
        raise ValueError(f"seeds must be a positive integer, got {seeds!r}")
    task = as_task(task)
    config = QLearningConfig(steps=steps, gamma=task.gamma) if config is None else config
    if config.steps != steps:
        raise ValueError(f"config.steps ({config.steps}) differs from steps ({steps})")
    runs = range(seeds) if runs is None else runs
    streams = run_streams(seed, runs, steps, demo_steps, task, starts)
    fractions, curves = {}, {}
    pure = learn_batch("pure-rl", None, streams, config, task=task)  # sees no demonstration: serves both columns
    for expert in EXPERTS:
        demos = demonstrations(expert, streams, config.gamma, suboptimal_prob, task)
        for method in KNOWN_TASK_METHODS:
            result = pure if REGISTRY[method].demo_kind is None else learn_batch(method, demos, streams, config,
                                                                                   task=task)
            fractions[(method, expert)] = result.goal_visits / steps
            curves[(method, expert)] = result.total_reward
    return KnownTaskResults(
        seeds=len(runs),
        steps=steps,
        demo_steps=demo_steps,
        config=config,
        suboptimal_prob=suboptimal_prob,
        ceiling=goal_fraction_ceiling(config.gamma, task),
        goal_fraction=fractions,
        total_reward=curves,
        task=task,
        starts=starts,
    )


def unseen_rule_effect(seeds: int = 1000, seed: int = 0, steps: int = 200, demo_steps: int = DEFAULT_DEMO_STEPS) -> dict:
    """Method 4.1.3's goal share with an optimal demonstration under each rule for unseen pairs."""
    from lor_sim.mdp.estimation import UNSEEN_RULES

    config = QLearningConfig(steps=steps)
    streams = run_streams(seed, range(seeds), steps, demo_steps)
    demos = demonstrations("optimal", streams, config.gamma, DEFAULT_SUBOPTIMAL_PROB)
    out = {rule: float(np.mean(learn_batch("4.1.3", demos, streams, config, unseen=rule).goal_visits) / steps)
           for rule in UNSEEN_RULES}
    out["pure-rl"] = float(np.mean(learn_batch("pure-rl", None, streams, config).goal_visits) / steps)
    return out
