"""The methods on tasks lor_sim did not write (``reproduce tasks``): the paper's framework on any finite task.

Per task (:class:`TaskSetting`: the paper's game, FrozenLake 4x4 and 8x8 slippery, Taxi by
default), measured as ``reproduce scaling`` measures a game size:

* **Table 1** -- pure RL and Methods 4.1.1-4.1.4 with the optimal and the suboptimal expert:
  the share of the horizon's steps at a goal state, mean and 95 % interval, with common random
  numbers; beside it the optimal policy's share over the horizon and in the long run;
* **steps to 90 %** of the optimal policy's long-run share (a window of a tenth of the horizon)
  and each method's speed-up over pure RL (:func:`~lor_sim.experiments.tables.scaling.steps_to_share`);
* **Table 4's emulation and imitation rows** -- Method 4.2.1 and 4.2.2 from the styled expert
  that takes the highest optimal action (``optimal-right-first``): the non-terminal states with
  a preference where the learnt policy is not optimal, its goal share against the optimal
  policy's, and the share of the expert's choices at tied states it keeps;
* **Method 4.2.2 against the field's IRL**, on the same demonstrations: optimal pairs from
  uniform starts (every non-terminal state) of each length in :data:`IRL_LENGTHS`, one stream
  per seed; Method 4.2.2's MAP reward (the paper's) and its posterior mean, and maximum causal
  entropy IRL (Ziebart 2010, ``irl-maxent``, one-hot state features; the ``peer`` extra); each
  scored by the share of the states with a preference where the policy optimal for its reward
  is optimal for the true task, the return from the start distribution relative to the optimal
  policy's (a uniformly random policy scores 0), and its wall time.

A "state with a preference" is a non-terminal state where not every action is optimal: in the
others any policy is right, so they say nothing of what was learnt.

Each (task, expert) Table 1 block, (task, method, run) row and (task, length, seed) comparison
is one unit of :func:`~lor_sim.experiments.core.runner.run_units` (workers, checkpoints,
``resume``, Ray).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.tables.scaling import (
    WINDOW_SHARE,
    mean_ci,
    steps_and_speedups,
    steps_to_share,
    table1_of_blocks,
)
from lor_sim.experiments.tables.table1 import (
    demonstrations,
    goal_fraction_ceiling,
    learn_batch,
    optimal_share,
    run_streams,
)
from lor_sim.lor.demonstration import DemonstrationError
from lor_sim.lor.experts import (
    DEFAULT_SUBOPTIMAL_PROB,
    EXPERTS,
    ROLLOUT_UNIFORMS,
    draw_starts,
    expert_policy,
    optimal_policy,
    record_demonstration,
    rollout_batch,
    tied_states,
    true_optimal_actions,
)
from lor_sim.lor.methods import BIRL_DEFAULTS, BIRL_MAX_STATES, expected_goal_fraction, infer_reward
from lor_sim.lor.registry import KNOWN_TASK_METHODS
from lor_sim.lor.unknown_task import learn_goal_state, policy_agreement
from lor_sim.mdp.qlearning import QLearningConfig
from lor_sim.task import Task, TaskError, parse_task


@dataclass(frozen=True)
class TaskSetting:
    """One task of the study: its ``--task`` string, the learning horizon, the demonstration
    length behind Table 1 and the rows, and where the demonstrations start."""

    name: str
    spec: str
    horizon: int
    demo_steps: int
    starts: str = "uniform"


TASKS: dict[str, TaskSetting] = {setting.name: setting for setting in (
    TaskSetting("recycling", "recycling", 200, 100, "task"),
    TaskSetting("frozenlake4", "gym:FrozenLake-v1", 2000, 300),
    TaskSetting("frozenlake8", "gym:FrozenLake-v1:map_name=8x8", 10_000, 1000),
    TaskSetting("taxi", "gym:Taxi-v4", 5000, 600),
)}
"""The default tasks.  The paper's game keeps its own settings (Table 1 of ``reproduce table1``,
its demonstrations from its own start).  The other horizons are set so that pure RL reaches a
measurable share within them (FrozenLake's slip makes an episode tens of steps long; Taxi has
500 states), and their demonstrations start uniformly (FrozenLake always starts in one state)."""
DEFAULT_TASKS = tuple(TASKS)
DEFAULT_SEEDS = 1000
DEFAULT_RUNS = 5
IRL_LENGTHS = (10, 30, 100, 300)
PEER_MAX_STATES = 100
"""The largest task the peer IRL runs on in ``reproduce tasks``: maximum causal entropy IRL makes a
soft-value pass to convergence and an undiscounted visitation pass per gradient step, about 0.5 s
per step at Taxi's 500 states (minutes per demonstration), so there it is timed by
``scripts/bench_irl.py`` instead."""
PEER_MAX_STEPS = 300
"""The peer's gradient steps at most (:func:`~lor_sim.experiments.core.peer_irl.maxent_irl`'s
``max_steps``): its own stopping rule takes thousands on a demonstration it cannot match."""
STYLE_EXPERT = "optimal-right-first"
TASKS_STREAM = 11
HALF_SHARE = 0.5
"""A second, lower target beside the 90 % of ``reproduce scaling``: on a task where no learner gets
to 90 % of the optimal share within the horizon, the steps to half of it still rank them."""
SCORE_STEPS = 2000
"""Steps over which a row's goal share (exact, from the start distribution) is scored."""


def setting_of(name: str) -> TaskSetting:
    """The setting of a default task by name, or of any ``--task`` string (a horizon of 12.5 and
    a demonstration of 6.25 steps per state, the paper's ratios, at least its 200 and 100)."""
    if name in TASKS:
        return TASKS[name]
    task = task_of(name)
    return TaskSetting(name, name, max(200, 25 * task.n_states // 2), max(100, 25 * task.n_states // 4))


@lru_cache(maxsize=None)
def task_of(spec: str) -> Task:
    """One task per ``--task`` string in a process (its model is built once)."""
    return parse_task(TASKS[spec].spec if spec in TASKS else spec)


# ------------------------------------------------------------------ units


def table1_unit(name: str, expert: str, *, seeds: int, seed: int) -> dict:
    """Table 1's rows for one expert on one task (pure RL in the first expert's block only)."""
    setting, task = setting_of(name), task_of(name)
    steps = setting.horizon
    config = QLearningConfig(steps=steps, gamma=task.gamma)
    streams = run_streams(seed, range(seeds), steps, setting.demo_steps, task, setting.starts)
    demos = demonstrations(expert, streams, task.gamma, DEFAULT_SUBOPTIMAL_PROB, task)
    ceiling = goal_fraction_ceiling(task.gamma, task)
    window = max(1, int(round(WINDOW_SHARE * steps)))
    rows = {}
    for method in KNOWN_TASK_METHODS:
        if method == "pure-rl" and expert != EXPERTS[0]:
            continue
        run = learn_batch(method, None if method == "pure-rl" else demos, streams, config, task=task)
        at_goal = task.goal_mask[run.states]
        rows[method] = {"goal_fraction": (run.goal_visits / steps).tolist(),
                        "steps_to_90": steps_to_share(at_goal, ceiling, window),
                        "steps_to_50": steps_to_share(at_goal, ceiling, window, HALF_SHARE)}
    return {"ceiling": ceiling, "optimal_share": optimal_share(steps, task.gamma, task),
            "demo_steps": float(demos.length.mean()), "demonstrated": float((demos.length > 0).mean()),
            "rows": rows}


def preference_states(task: Task) -> np.ndarray:
    """The non-terminal states where not every action is optimal for the true task."""
    optimal = true_optimal_actions(task.gamma, task=task)
    live = np.zeros(task.n_states, dtype=bool)
    live[list(task.non_terminal_states)] = True
    return np.flatnonzero(live & ~optimal.all(axis=1))


def _optimal_share_of(task: Task, policy: np.ndarray) -> float:
    states = preference_states(task)
    optimal = true_optimal_actions(task.gamma, task=task)
    return float(optimal[states, policy[states]].mean()) if len(states) else 1.0


@lru_cache(maxsize=None)
def _best_goal_share(name: str) -> float:
    task = task_of(name)
    return expected_goal_fraction(optimal_policy(task.gamma, task), SCORE_STEPS, task)


def imitation_unit(name: str, method: str, run: int, *, seed: int) -> dict:
    """One emulation (4.2.1) or imitation (4.2.2) row's run: the styled expert demonstrates."""
    setting, task = setting_of(name), task_of(name)
    rng = np.random.default_rng([seed, TASKS_STREAM, run])
    try:
        demo = record_demonstration(STYLE_EXPERT, "transitions", None, setting.demo_steps, task.gamma, rng=rng,
                                    task=task, starts=setting.starts)
    except DemonstrationError:
        return {"demonstration": False}
    if method == "4.2.1":
        policy = learn_goal_state(demo, task.model(), task.gamma, "value-iteration").policy
    else:
        policy = infer_reward(demo.x, demo.a, demo.y, np.random.default_rng([seed, TASKS_STREAM, run, 1]),
                              P=task.transition_matrix(), gamma=task.gamma, task=task).map_policy
    demonstrator = np.argmax(expert_policy(STYLE_EXPERT, task.gamma, task=task), axis=1)
    ties = [x for x in tied_states(task.gamma, task=task) if x in set(demo.x.tolist())]
    matched, total = policy_agreement(policy, demo.x, demo.a)
    return {"demonstration": True, "optimal_share": _optimal_share_of(task, policy),
            "goal_share_of_optimal": expected_goal_fraction(policy, SCORE_STEPS, task) / _best_goal_share(name),
            "reproduced": matched / total,
            "style_kept": None if not ties else float(np.mean(policy[ties] == demonstrator[ties]))}


def optimal_pairs(task: Task, length: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``length`` transitions of the optimal expert from a start drawn uniformly over the
    non-terminal states, uncut (the field's IRL takes pairs, not a path that ends at the goal)."""
    start = draw_starts([rng], task, "uniform")
    uniforms = rng.random((1, length, ROLLOUT_UNIFORMS))
    pi = expert_policy("optimal", task.gamma, task=task)
    batch = rollout_batch(pi, start, uniforms, task.model(), task.reward, task.goal)
    return batch.x[0], batch.a[0], batch.y[0]


def irl_unit(name: str, length: int, run: int, *, seed: int, peer: bool, peer_max_states: int = PEER_MAX_STATES
             ) -> dict:
    """Method 4.2.2 (MAP and posterior mean) and, with ``peer``, maximum causal entropy IRL on
    the same ``length`` optimal pairs (:func:`optimal_pairs`)."""
    from lor_sim.experiments.core.peer_irl import maxent_irl, policy_quality

    task = task_of(name)
    x, a, y = optimal_pairs(task, length, np.random.default_rng([seed, TASKS_STREAM + 1, length, run]))
    P = task.transition_matrix()
    states = preference_states(task)

    def scored(policy, wall: float) -> dict:
        quality = policy_quality(policy, P, task.reward, task.gamma, task.start, states=states)
        return {"optimal_share": quality["optimal_share"], "relative_return": quality["relative_return"],
                "wall_s": wall}

    t0 = time.perf_counter()
    result = infer_reward(x, a, y, np.random.default_rng([seed, TASKS_STREAM + 1, length, run, 1]), P=P,
                          gamma=task.gamma, task=task)
    wall = time.perf_counter() - t0
    out = {"pairs": int(length), "states_seen": int(len(set(x.tolist()))),
           "4.2.2": scored(result.map_policy, wall), "4.2.2 mean": scored(result.mean_policy, wall)}
    if peer and task.n_states <= peer_max_states:
        found = maxent_irl(P, x, a, y, task.gamma, terminal=task.terminal, causal=True, seed=run,
                           max_steps=PEER_MAX_STEPS)
        out["maxent-causal"] = scored(found.policy, found.wall_s)
    return out


def tasks_unit(key: str, *, seeds: int, seed: int, peer: bool, peer_max_states: int = PEER_MAX_STATES) -> dict:
    """Unit ``<task>/table1/<expert>``, ``<task>/imitation/<method>/<run>`` or ``<task>/irl/<length>/<run>``
    (a task's name may hold ``/``: the unit's kind is read from the end)."""
    parts = key.split("/")
    for kind, width in (("table1", 1), ("imitation", 2), ("irl", 2)):
        if len(parts) > width + 1 and parts[-width - 1] == kind:
            name, rest = "/".join(parts[:-width - 1]), parts[-width:]
            break
    else:
        raise ValueError(f"not a unit of reproduce tasks: {key!r}")
    if kind == "table1":
        return table1_unit(name, rest[0], seeds=seeds, seed=seed)
    if kind == "imitation":
        return imitation_unit(name, rest[0], int(rest[1]), seed=seed)
    return irl_unit(name, int(rest[0]), int(rest[1]), seed=seed, peer=peer, peer_max_states=peer_max_states)


def unit_keys(names, runs: int, lengths=IRL_LENGTHS) -> list[str]:
    """Every unit, the costliest kinds first (workers stay busy)."""
    keys = []
    for name in names:
        keys += [f"{name}/irl/{n}/{r}" for n in sorted(lengths, reverse=True) for r in range(runs)]
    for name in names:
        keys += [f"{name}/table1/{e}" for e in EXPERTS]
        keys += [f"{name}/imitation/{m}/{r}" for m in ("4.2.1", "4.2.2") for r in range(runs)]
    return keys


# ------------------------------------------------------------------ results


def task_result(name: str, units: dict, runs: int, peer: bool, lengths=IRL_LENGTHS) -> dict:
    setting, task = setting_of(name), task_of(name)
    blocks = {expert: units[f"{name}/table1/{expert}"] for expert in EXPERTS}
    table1 = table1_of_blocks(blocks)
    targets = {key: steps_and_speedups(blocks, key, setting.horizon) for key in ("steps_to_90", "steps_to_50")}
    rows = {}
    for method in ("4.2.1", "4.2.2"):
        got = [g for g in (units[f"{name}/imitation/{method}/{r}"] for r in range(runs)) if g["demonstration"]]
        rows[method] = {k: mean_ci([g[k] for g in got], 0.0, 1.0)
                        for k in ("optimal_share", "goal_share_of_optimal", "reproduced", "style_kept")}
    irl = {}
    first_irl = units[f"{name}/irl/{lengths[0]}/0"]
    learners = tuple(m for m in ("4.2.2", "4.2.2 mean", "maxent-causal") if m in first_irl)
    for length in lengths:
        got = [units[f"{name}/irl/{length}/{r}"] for r in range(runs)]
        irl[str(length)] = {"states_seen": mean_ci([g["states_seen"] for g in got], 0, task.n_states),
                            **{m: {k: mean_ci([g[m][k] for g in got], *((0.0, 1.0) if k == "optimal_share"
                                                                          else (-np.inf, np.inf)))
                                   for k in ("optimal_share", "relative_return", "wall_s")} for m in learners}}
    first = blocks[EXPERTS[0]]
    return {"name": name, "task": task.describe(), "source": task.to_dict(), "states": task.n_states,
            "actions": task.n_actions, "reward": task.reward_kind, "setting": asdict(setting),
            "ceiling": first["ceiling"], "optimal_share": first["optimal_share"],
            "demonstrated": {e: blocks[e]["demonstrated"] for e in EXPERTS},
            "preference_states": int(len(preference_states(task))), "peer": "maxent-causal" in learners,
            "table1": table1, "steps_to_90": targets["steps_to_90"][0], "speedup": targets["steps_to_90"][1],
            "speedup_at_least": targets["steps_to_90"][2], "steps_to_50": targets["steps_to_50"][0],
            "speedup_50": targets["steps_to_50"][1], "speedup_50_at_least": targets["steps_to_50"][2],
            "table4": rows, "irl": irl}


def check_tasks(names) -> list[str]:
    """The tasks, each once, in the order given; ``ValueError`` before any work for one that does
    not parse or is too large for Method 4.2.2's dense PolicyWalk."""
    names = list(dict.fromkeys(str(n) for n in names))
    if not names:
        raise ValueError("give at least one task (`tasks`)")
    for name in names:
        try:
            task = task_of(name)
        except TaskError as err:
            raise ValueError(f"`tasks` {name!r}: {err}") from None
        if task.n_states > BIRL_MAX_STATES:
            raise ValueError(f"`tasks` {name!r}: {task.describe()} is above Method 4.2.2's {BIRL_MAX_STATES} states")
    return names


def peer_available() -> bool:
    try:
        import irl_maxent  # noqa: F401
    except ImportError:
        return False
    return True


def tasks_study(*, tasks=DEFAULT_TASKS, seeds: int = DEFAULT_SEEDS, runs: int = DEFAULT_RUNS, seed: int = 0,
                workers: int | None = None, checkpoint: str | None = None, resume: bool = False,
                progress: bool = True, executor: str = "local", ray_address: str | None = None,
                lengths=IRL_LENGTHS, peer_max_states: int = PEER_MAX_STATES) -> dict:
    """The study of the module docstring over ``tasks`` (default names or ``--task`` strings); the
    JSON-ready result, one entry per task.  The peer IRL runs where the ``peer`` extra is
    installed (``"peer": false`` in the result otherwise), on tasks of up to ``peer_max_states``
    states; ``lengths``: the demonstration lengths of the IRL comparison."""
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    names = check_tasks(tasks)
    check_positive_integers(seeds=seeds, runs=runs)
    peer = peer_available()
    t0 = time.perf_counter()
    lengths = tuple(sorted({int(n) for n in lengths}))
    signature = {"tasks": names, "seeds": seeds, "runs": runs, "seed": seed, "peer": peer, "lengths": list(lengths),
                 "peer_max_states": peer_max_states}
    units = run_units(unit_keys(names, runs, lengths),
                      partial(tasks_unit, seeds=seeds, seed=seed, peer=peer, peer_max_states=peer_max_states),
                      workers=workers or default_workers(), checkpoint=None if checkpoint is None else Path(checkpoint),
                      signature=signature, resume=resume, progress=progress, description="tasks",
                      executor=executor, ray_address=ray_address)
    results = [task_result(n, units, runs, peer, lengths) for n in names]
    return {"tasks": names, "seeds": seeds, "runs": runs, "seed": seed, "peer": peer,
            "settings": {"suboptimal_prob": DEFAULT_SUBOPTIMAL_PROB, "style_expert": STYLE_EXPERT,
                         "irl_lengths": list(lengths), "chain_steps": BIRL_DEFAULTS["n_steps"],
                         "peer_max_states": peer_max_states, "peer_max_steps": PEER_MAX_STEPS,
                         "alpha": BIRL_DEFAULTS["alpha"], "score_steps": SCORE_STEPS,
                         "peer": "maximum causal entropy IRL (Ziebart 2010), irl-maxent, one-hot state features"},
            "results": results, "wall_s": time.perf_counter() - t0}
