"""Methods in combination with neither the reward nor the model known (``reproduce combined``, §6).

The learner has one demonstration and the world to act in; it knows neither the task's reward nor
the world's model.  Per world (a game size, the paper's two slots included, or any task), per
expert (Table 1's optimal and suboptimal) and per demonstration length (the scaled length of
``reproduce scaling``, and a quarter of it), ``runs`` demonstrations, each followed by ``seeds``
learners (one learner stream each, the same streams for every row of the run: the paper's common
random numbers).  The rows (:mod:`lor_sim.lor.combined` says how each is learnt):

* **combinations** ``R+S``: a reward from ``R`` (4.2.1's goal reward; 4.2.2's inferred reward on
  the model estimated from the demonstration, its MAP point and, as ``(mean)``, its posterior
  mean, one chain for both) and an initial Q from ``S`` (4.1.1, 4.1.2, 4.1.4) computed with it,
  then Q-learning in the world with that reward;
* **their parts alone**, each knowing no more: ``R plan`` (value iteration on the estimated model
  with ``R``'s reward: for 4.2.2 Table 3's "No Model", the policy it returns) and
  ``R:model-free`` (Q-learning in the world from ``Q0 = 0`` with ``R``'s reward);
* **references that know the task**: pure RL and 4.1.1, 4.1.2, 4.1.4 with the true reward (and
  the known model 4.1.1 reads), Table 1's learners;
* **the reward in the world**, a diagnosis: each reward held, planned on the world's own model
  (value iteration) -- how good the reward is, whatever learns from it.

Measured: each row's share of the horizon's steps at a goal (the world's; a plan's is exact, from
the start distribution), per run (over its ``seeds`` learners), with mean and 95 % interval over
runs; its steps to 90 % of the optimal policy's long-run share, from the share at the goal over all
runs, in blocks of a hundredth of the horizon, averaged over a window of a tenth of it.  A
combination *beats its parts* where its interval lies above both parts' intervals.

Each (world, expert, length, run) is one unit of :func:`~lor_sim.experiments.core.runner.run_units`
(workers, checkpoints, ``resume``, Ray), seeded from its key only.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass
from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.tables.scaling import chain_length, demo_length, horizon, mean_ci
from lor_sim.experiments.tables.table1 import goal_fraction_ceiling
from lor_sim.experiments.tables.tasks import setting_of, task_of
from lor_sim.game.rules import GAMMA
from lor_sim.lor.combined import initial_q_of
from lor_sim.lor.demonstration import DemonstrationError
from lor_sim.lor.experts import DEFAULT_SUBOPTIMAL_PROB, EXPERTS, record_demonstration
from lor_sim.lor.initial_q import initial_q_batch
from lor_sim.lor.learnt import BIRL_MAX_STATES, infer_reward
from lor_sim.lor.registry import Combination
from lor_sim.lor.unknown_task import demo_goal, goal_state_reward
from lor_sim.mdp.estimation import estimate_transition_model
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning
from lor_sim.mdp.solvers import greedy_policy, policy_matrix, value_iteration
from lor_sim.task import Task, TaskError, parse_task

DEFAULT_SLOTS = (2, 3, 4, 5)
DEFAULT_RUNS = 12
"""Demonstrations per (world, expert, length)."""
DEFAULT_SEEDS = 10
"""Learners per demonstration (one learner stream each)."""
LENGTH_FACTORS = (1.0, 0.25)
REWARDS = ("4.2.1", "4.2.2", "4.2.2 (mean)")
"""The rewards a combination holds: 4.2.1's goal reward, 4.2.2's MAP reward and its posterior mean."""
STARTS = ("4.1.1", "4.1.2", "4.1.4")
REFERENCES = ("pure-rl", "4.1.1", "4.1.2", "4.1.4")
BLOCKS = 100
WINDOW_BLOCKS = 10
TARGET_SHARE = 0.9
COMBINED_STREAM = 13


@dataclass(frozen=True)
class World:
    """One world of the study: its name (``slots=N`` or a ``--tasks`` name), task, horizon,
    scaled demonstration length, where demonstrations start and PolicyWalk's steps."""

    name: str
    task: Task
    horizon: int
    demo_steps: int
    starts: str
    chain_steps: int


@lru_cache(maxsize=None)
def world_of(name: str) -> World:
    """``slots=N``: the recycling game of N slots with ``reproduce scaling``'s budgets (the paper's
    200 and 100 steps at two slots); any other name: a task of ``reproduce tasks``'s settings."""
    if name.startswith("slots="):
        task = parse_task(f"recycling:slots={int(name.split('=')[1])}")
        game = task.game
        return World(name, task, horizon(game), demo_length(game), "task", chain_length(game))
    setting = setting_of(name)
    task = task_of(name)
    return World(name, task, setting.horizon, setting.demo_steps, setting.starts, max(20_000, 20 * task.n_states))


def row_labels(reward: str) -> tuple[str, str, tuple[str, ...]]:
    """``(plan, model-free, combinations)`` row labels of one reward held."""
    base, suffix = (reward.split(" ", 1) + [""])[:2]
    tail = f" {suffix}" if suffix else ""
    return f"{base} plan{tail}", f"{base}:model-free{tail}", tuple(f"{base}+{s}{tail}" for s in STARTS)


def _key_entropy(world: str, expert: str, factor: float, run: int, seed: int) -> list[int]:
    return [seed, COMBINED_STREAM, zlib.crc32(world.encode()), EXPERTS.index(expert), int(round(factor * 1000)), run]


def _goal_curve(task: Task, policy: np.ndarray, steps: int) -> np.ndarray:
    """``P(x_t is a goal)``, ``t < steps``, following ``policy`` from the start distribution, exactly."""
    P_pi = policy_matrix(task.model(), policy)
    goal, d = task.goal_mask, np.array(task.start, dtype=float)
    out = np.empty(steps)
    for t in range(steps):
        out[t] = d[goal].sum()
        d = np.asarray(d @ P_pi).reshape(-1)
    return out


def _blocks(share: np.ndarray) -> list[float]:
    """A per-step share curve as the means of :data:`BLOCKS` consecutive blocks (one per step in a
    shorter horizon)."""
    return [float(b.mean()) for b in np.array_split(share, min(BLOCKS, len(share)))]


def _learn(task: Task, reward: np.ndarray, Q0s: dict[str, np.ndarray], starts, uniforms, config) -> dict:
    """Q-learning in the world from each ``Q0`` with ``reward`` held, every row on the same learner
    streams; per row its share at a goal and its curve in blocks."""
    labels, k = list(Q0s), len(starts)
    Q0 = np.concatenate([np.broadcast_to(Q0s[label], (k,) + Q0s[label].shape) for label in labels])
    run = q_learning(task.model(), reward, Q0, np.tile(starts, len(labels)), np.tile(uniforms, (len(labels), 1, 1)),
                     config, goal_state=task.goal)
    at_goal = np.isin(run.states, task.goal).reshape(len(labels), k, -1).mean(axis=1)
    return {label: {"share": float(at_goal[i].mean()), "curve": _blocks(at_goal[i])} for i, label in enumerate(labels)}


def combined_unit(key: str, *, seeds: int, seed: int) -> dict:
    """Unit ``<world>/<expert>/<factor>/<run>``: one demonstration, every row on it."""
    world_name, expert, factor, run = key.rsplit("/", 3)
    world, factor, run = world_of(world_name), float(factor), int(run)
    task = world.task
    entropy = _key_entropy(world_name, expert, factor, run, seed)
    length = max(4, int(round(factor * world.demo_steps)))
    try:
        demo = record_demonstration(expert, "transition-rewards", None, length, task.gamma,
                                    rng=np.random.default_rng(entropy), task=task, starts=world.starts)
    except DemonstrationError:
        return {"demonstration": False}
    config = QLearningConfig(steps=world.horizon, gamma=task.gamma)
    learners = [np.random.default_rng(np.random.SeedSequence(entropy + [1, i])) for i in range(seeds)]
    starts = np.array([task.draw_start(g) for g in learners])
    uniforms = draw_uniforms(learners, world.horizon)
    P_hat = estimate_transition_model(demo.x, demo.a, demo.y, task.n_states, task.n_actions)
    chain = infer_reward(demo.x, demo.a, demo.y, np.random.default_rng(entropy + [2]), P=P_hat,
                         n_steps=world.chain_steps, gamma=task.gamma, task=task)
    held = {"4.2.1": goal_state_reward(demo_goal(demo), task.n_states), "4.2.2": chain.map_reward,
            "4.2.2 (mean)": chain.mean_reward}
    plans = {"4.2.1": greedy_policy(value_iteration(P_hat, held["4.2.1"], task.gamma)[1]),
             "4.2.2": chain.map_policy, "4.2.2 (mean)": chain.mean_policy}
    rows, in_world = {}, {}
    for reward in REWARDS:
        plan, model_free, combos = row_labels(reward)
        curve = _goal_curve(task, plans[reward], world.horizon)
        rows[plan] = {"share": float(curve.mean()), "curve": _blocks(curve)}
        base = reward.split(" ")[0]
        Q0s = {model_free: np.zeros((task.n_states, task.n_actions))}
        for label, start in zip(combos, STARTS):
            Q0s[label] = initial_q_of(Combination(base, start, "estimated"), demo, held[reward], P_hat, config)
        rows.update(_learn(task, held[reward], Q0s, starts, uniforms, config))
        in_world[reward] = float(_goal_curve(task, greedy_policy(value_iteration(task.model(), held[reward],
                                                                                  task.gamma)[1]),
                                             world.horizon).mean())
    rows.update(_references(task, demo, starts, uniforms, config))
    return {"demonstration": True, "steps": len(demo), "states_visited": len(set(demo.x.tolist()) | {int(demo.y[-1])}),
            "rows": rows, "reward_in_world": in_world,
            "goal_reward_is_task_reward": bool(np.array_equal(held["4.2.1"], task.reward))}


def _references(task: Task, demo, starts, uniforms, config) -> dict:
    """Table 1's learners, who know the task: pure RL and 4.1.1, 4.1.2, 4.1.4 with the true reward."""
    P, r = task.model(), task.reward
    Q0s = {}
    for method in REFERENCES:
        if method == "4.1.1":
            x, y = demo.path_transitions()
            a, rw = np.full(len(x), -1), np.full(len(x), np.nan)
        else:
            x, a, rw, y = demo.x, demo.a, demo.r, demo.y
        mask = np.ones((1, len(x)), dtype=bool)
        Q0s[method] = initial_q_batch(method, x[None], a[None], rw[None], y[None], mask, P, r, config)[0]
    return _learn(task, r, Q0s, starts, uniforms, config)


# ------------------------------------------------------------------ the study


def check_worlds(slots, tasks) -> list[str]:
    """The worlds (``slots=N`` for each size, then the tasks), each once; ``ValueError`` before any
    work for a size or task that does not parse, or one above Method 4.2.2's dense model."""
    from lor_sim.game.spec import Game

    names = [f"slots={n}" for n in sorted({int(n) for n in slots or ()})] + list(dict.fromkeys(tasks or ()))
    if not names:
        raise ValueError("give at least one game size (`slots`) or task (`tasks`)")
    for name in names:
        try:
            n_states = Game(int(name[6:])).n_states if name.startswith("slots=") else task_of(name).n_states
        except TaskError as err:
            raise ValueError(f"`tasks` {name!r}: {err}") from None
        if n_states > BIRL_MAX_STATES:
            raise ValueError(f"{name}: {n_states} states, above Method 4.2.2's {BIRL_MAX_STATES} (it infers on a "
                             "dense model)")
    return names


def unit_keys(worlds, runs: int) -> list[str]:
    """Every unit, the largest worlds first (their units are the longest: workers stay busy)."""
    order = sorted(worlds, key=lambda w: -world_of(w).task.n_states * world_of(w).horizon)
    return [f"{w}/{e}/{f:g}/{r}" for w in order for e in EXPERTS for f in LENGTH_FACTORS for r in range(runs)]


def steps_to_target(curves: list[list[float]], horizon: int, ceiling: float) -> int | None:
    """The first step at which the mean block curve, averaged over :data:`WINDOW_BLOCKS` blocks,
    reaches :data:`TARGET_SHARE` of ``ceiling`` (the step ending that window); ``None``: never."""
    share = np.mean(np.asarray(curves), axis=0)
    window = max(1, len(share) * WINDOW_BLOCKS // BLOCKS)
    moving = np.convolve(share, np.ones(window) / window, mode="valid")
    hit = np.flatnonzero(moving >= TARGET_SHARE * ceiling)
    edges = np.linspace(0, horizon, len(share) + 1).round().astype(int)
    return None if hit.size == 0 else int(edges[hit[0] + window])


def parts_of(label: str) -> tuple[str, str]:
    """A combination row's parts alone: ``R plan`` and ``R:model-free`` (with its estimate)."""
    head, _, tail = label.partition(" ")
    base = head.split("+")[0]
    tail = f" {tail}" if tail else ""
    return f"{base} plan{tail}", f"{base}:model-free{tail}"


def cell_result(world: World, units: list[dict], ceiling: float) -> dict:
    """One (world, expert, length): every row's share and steps, and each combination against its parts."""
    got = [u for u in units if u["demonstration"]]
    if not got:
        return {"runs": 0}
    rows = {}
    for label in got[0]["rows"]:
        rows[label] = {**mean_ci([u["rows"][label]["share"] for u in got], 0.0, 1.0),
                       "steps_to_90": steps_to_target([u["rows"][label]["curve"] for u in got], world.horizon,
                                                      ceiling)}
    verdicts = {}
    for reward in REWARDS:
        for label in row_labels(reward)[2]:
            parts = parts_of(label)
            best = max(parts, key=lambda p: rows[p]["mean"])
            verdicts[label] = {
                "parts": list(parts),
                "beats_parts": all(rows[label]["ci95"][0] > rows[p]["ci95"][1] for p in parts),
                "margin": rows[label]["mean"] - rows[best]["mean"],
                "above_pure_rl": rows[label]["ci95"][0] > rows["pure-rl"]["ci95"][1],
                "of_reference": rows[label]["mean"] / rows[label.split("+")[1].split(" ")[0]]["mean"],
            }
    in_world = {reward: mean_ci([u["reward_in_world"][reward] for u in got], 0.0, 1.0) for reward in REWARDS}
    return {"runs": len(got), "goal_reward_is_task_reward": float(np.mean([u["goal_reward_is_task_reward"] for u in got])), "demo_steps": float(np.mean([u["steps"] for u in got])),
            "states_visited": float(np.mean([u["states_visited"] for u in got])), "rows": rows,
            "combinations": verdicts, "reward_in_world": in_world}


def world_result(name: str, units: dict, runs: int) -> dict:
    world = world_of(name)
    ceiling = goal_fraction_ceiling(world.task.gamma, world.task)
    cells = {expert: {f"{f:g}": cell_result(world, [units[f"{name}/{expert}/{f:g}/{r}"] for r in range(runs)], ceiling)
                      for f in LENGTH_FACTORS} for expert in EXPERTS}
    return {"world": name, "task": world.task.describe(), "states": world.task.n_states,
            "actions": world.task.n_actions, "horizon": world.horizon, "demo_length": world.demo_steps,
            "chain_steps": world.chain_steps, "ceiling": ceiling, "cells": cells}


def combined_study(*, slots=DEFAULT_SLOTS, tasks=(), runs: int = DEFAULT_RUNS, seeds: int = DEFAULT_SEEDS,
                   seed: int = 0, workers: int | None = None, checkpoint: str | None = None, resume: bool = False,
                   progress: bool = True, executor: str = "local", ray_address: str | None = None) -> dict:
    """The study of the module docstring over the game sizes ``slots`` and the ``tasks``; returns
    the JSON-ready result (``worlds``: one entry per world, in the order given)."""
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    names = check_worlds(slots, tasks)
    check_positive_integers(runs=runs, seeds=seeds)
    t0 = time.perf_counter()
    signature = {"worlds": names, "runs": runs, "seeds": seeds, "seed": seed}
    units = run_units(unit_keys(names, runs), partial(combined_unit, seeds=seeds, seed=seed),
                      workers=workers or default_workers(), checkpoint=None if checkpoint is None else Path(checkpoint),
                      signature=signature, resume=resume, progress=progress, description="combined",
                      executor=executor, ray_address=ray_address)
    return {"worlds": [world_result(n, units, runs) for n in names], "runs": runs, "seeds": seeds, "seed": seed,
            "settings": combined_settings(), "wall_s": time.perf_counter() - t0}


def combined_settings() -> dict:
    return {"gamma": GAMMA, "suboptimal_prob": DEFAULT_SUBOPTIMAL_PROB, "length_factors": list(LENGTH_FACTORS),
            "rewards": list(REWARDS), "starts": list(STARTS), "references": list(REFERENCES), "blocks": BLOCKS,
            "window_blocks": WINDOW_BLOCKS, "target_share": TARGET_SHARE,
            "model": "estimated from the demonstration's transitions (the terminal rule for pairs never shown)"}
