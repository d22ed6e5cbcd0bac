"""Table 4, beyond the paper: emulation and imitation told apart (§4.3, §4.4, §6).

§4.3 classifies the methods by what they take from a demonstration: Method 4.2.1 is
emulation ("two completely different sequences ending in a common final state will
lead the learning agent to infer the exact same reward function"), Method 4.2.2 is
true imitation, the 4.1.x methods are stimulus enhancement, contextual learning and
response facilitation.  :func:`compare` makes the difference measurable: every
method learns from every demonstrator, and demonstrators of different *style*
(:data:`lor_sim.lor.experts.STYLED_EXPERTS`, optimal but choosing differently among
equally optimal actions) show which methods copy the goal, which the route, and
which the choice among equals.

A row per (demonstrator, method), mean [95% CI] over ``seeds`` runs:

* ``agreement`` -- share of the 16 states where the learnt action is the
  demonstrator's (its most probable one);
* ``ties`` -- for each state where optimal actions tie
  (:func:`~lor_sim.lor.experts.tied_states`), the share of runs in which the learnt
  action is the demonstrator's choice; ``ties_copied`` counts them per run;
* ``errors_copied`` -- where the demonstrator's action is not optimal for the true
  task (a ``policy:FILE`` demonstrator may err), the share the learner copies;
* ``optimal_states`` -- states (of 16) where the learnt action is optimal for the true task;
* ``goal_fraction`` -- expected share of 200 steps at the empty table following the
  policy (exact, :func:`~lor_sim.lor.methods.expected_goal_fraction`);
* ``steps_to_clear`` -- mean primitives per game on the *same* held-out starts for
  every row (a game not cleared in :data:`MAX_GAME_STEPS` counts as that many), and
  ``cleared``, the share cleared.

In the physics world the demonstrations and the held-out games are played on the
robot; where a method plans with a model or learns by trial and error it uses the
game's symbolic model, as ``lor-sim demo`` does.  On any other task (``task``, symbolic only)
the same rows are measured with its states, actions and goal: a held-out game starts in a state
drawn from the task's start distribution and is cleared on reaching a goal state, its moves
drawn from the task's ``P``.

Runs: run ``r`` of ``seed`` uses the demonstration ``lor-sim record-demo --expert E
--seed seed+r --steps demo_steps`` (``--world physics`` on the robot) and the
learner seed ``seed + r`` of ``lor-sim learn``, for every expert and method (common
random numbers: two styled demonstrators with one seed play the same games).  The
held-out starts are drawn once from ``SeedSequence([seed, HELD_OUT_STREAM])``; on the
robot, held-out game ``g`` is played on a scene seeded ``SeedSequence([seed,
HELD_OUT_STREAM, g])``, the same jitter for every row.  Each (expert, run) is one unit
of :func:`~lor_sim.experiments.core.runner.run_units`, seeded from its key only.
"""

from __future__ import annotations

import time
from functools import lru_cache, partial

import numpy as np

from lor_sim.experiments.core.world import WORLDS
from lor_sim.lor.methods import expected_goal_fraction, learn_policy
from lor_sim.lor.registry import METHOD_IDS, method as registered
from lor_sim.game.labels import EMPTY_INDEX, STATES
from lor_sim.game.rules import GAMMA, outcome
from lor_sim.task import Task, as_task
from lor_sim.lor.experts import (
    STYLED_EXPERTS,
    check_expert,
    expert_policy,
    one_hot_policy,
    record_demonstration,
    tied_states,
    true_optimal_actions,
)
from lor_sim.lor.registry import behaviour_of, caption_of, method_label

DEFAULT_EXPERTS = STYLED_EXPERTS
DEFAULT_METHODS = METHOD_IDS
DEFAULT_SEEDS = {"symbolic": 10, "physics": 2}
DEFAULT_DEMO_STEPS = 300
"""As Tables 2-3: long enough that every state, the tie states included, is shown."""
DEFAULT_HELD_OUT = {"symbolic": 30, "physics": 10}
MAX_GAME_STEPS = 10
HELD_OUT_STREAM = 4


# ------------------------------------------------------------------ inputs


def check_experts(experts, task: Task | None = None) -> list[str]:
    """The expert names, validated (one clear ``ValueError`` for the first bad one)."""
    experts = list(experts)
    if not experts:
        raise ValueError("give at least one expert (`experts`)")
    for expert in experts:
        check_expert(expert, as_task(task).gamma, task=task)  # a policy file that is not one fails here, before any work
    if len(set(experts)) != len(experts):
        raise ValueError(f"expert listed twice in {experts}")
    return experts


def check_methods(methods) -> list[str]:
    methods = list(methods)
    if not methods:
        raise ValueError(f"give at least one method (`methods`; any of {', '.join(METHOD_IDS)})")
    for method in methods:
        registered(method)
    if len(set(methods)) != len(methods):
        raise ValueError(f"method listed twice in {methods}")
    return methods


def held_out_starts(seed: int, n: int, task: Task | None = None) -> list[int]:
    """``n`` start states, the same for every row: uniform over the recycling game's 15 non-empty
    ones (its start distribution), drawn from any other task's start distribution."""
    task = as_task(task)
    rng = np.random.default_rng(np.random.SeedSequence([seed, HELD_OUT_STREAM]))
    if task.uniform_start:
        starts = task.start_states
        return [int(starts[i]) for i in rng.integers(len(starts), size=n)]
    return [int(x) for x in rng.choice(task.n_states, size=n, p=task.start)]


# ------------------------------------------------------------------ one unit: an expert, a run


def _symbolic_game(pi: np.ndarray, start: int, rng: np.random.Generator, task: Task | None = None,
                   max_steps: int = MAX_GAME_STEPS) -> int | None:
    """Actions ``pi[x, a]`` needs to clear the table from ``start`` in the paper's game, or to reach
    a goal state of another ``task`` (its moves drawn from ``P``), ``None``: not in ``max_steps``."""
    task = as_task(task)
    x, cdf = start, None if task.is_paper else _transition_cdf(task)
    for n in range(1, max_steps + 1):
        a = int(min((np.cumsum(pi[x]) <= rng.random()).sum(), task.n_actions - 1))
        if cdf is None:
            x = outcome(x, a)
        else:
            x = int(min((cdf[a, x] <= rng.random()).sum(), task.n_states - 1))
        if (x == EMPTY_INDEX) if cdf is None else task.goal_mask[x]:
            return n
    return None


@lru_cache(maxsize=8)
def _transition_cdf(task: Task) -> np.ndarray:
    """``cumsum(P[a, x, :])`` of a task, built once per task in a process (the draws of the
    learners' samplers, :func:`lor_sim.mdp.qlearning.sample_next_states`)."""
    return np.cumsum(task.transition_matrix(), axis=-1)


def game_steps(task: Task | None = None) -> int:
    """The most actions a held-out game may take: the paper's 10, and on another task four times
    the longest expected path of the optimal policy from its start states, at least 10."""
    return _game_steps(as_task(task))


@lru_cache(maxsize=8)
def _game_steps(task: Task) -> int:
    if task.is_paper:
        return MAX_GAME_STEPS
    return max(MAX_GAME_STEPS, 4 * _expected_steps_to_goal(task))


def _expected_steps_to_goal(task: Task) -> int:
    """The largest expected number of steps the optimal policy takes to a goal from a start state."""
    P = task.transition_matrix()
    policy = np.argmax(true_optimal_actions(task.gamma, task=task), axis=1)
    P_pi = P[policy, np.arange(task.n_states)]
    live = ~task.goal_mask
    A = np.eye(int(live.sum())) - P_pi[np.ix_(live, live)]
    try:
        steps = np.linalg.solve(A, np.ones(int(live.sum())))
    except np.linalg.LinAlgError:
        return 10 * MAX_GAME_STEPS
    index = np.cumsum(live) - 1
    starts = [index[x] for x in task.start_states if live[x]]
    worst = float(np.max(steps[starts])) if starts else 1.0
    return int(np.ceil(worst)) if np.isfinite(worst) and worst > 0 else 10 * MAX_GAME_STEPS


def _physics_games(pi: np.ndarray, starts: list[int], seed: int, scene) -> list[int | None]:
    """The held-out games on the robot: game ``g`` on ``scene`` reseeded from ``[seed, HELD_OUT_STREAM, g]``."""
    from lor_sim.experiments.episodes.play import play

    out = []
    for g, start in enumerate(starts):
        scene.seed(np.random.SeedSequence([seed, HELD_OUT_STREAM, g]))
        scene.arrange(STATES[start])
        rng = np.random.default_rng([seed, HELD_OUT_STREAM, g, 1])
        game = play(scene, pi, rng, games=1, max_steps_per_game=MAX_GAME_STEPS).games[0]
        out.append(game["steps"] if game["cleared"] else None)
    return out


def run_unit(key: str, *, experts: tuple, methods: tuple, world: str, seed: int, demo_steps: int,
             held_out: int, suboptimal_prob: float = 0.3, task: Task | None = None, starts: str = "task") -> dict:
    """Unit ``"<expert index>/<run>"``: the demonstration, every method's policy and every
    policy's held-out games (see the module docstring)."""
    task = as_task(task)
    index, run = (int(part) for part in key.split("/"))
    expert, run_seed = experts[index], seed + run
    pi = expert_policy(expert, task.gamma, suboptimal_prob, task=task)
    names, limit = task.actions, game_steps(task)
    if world == "physics":
        from lor_sim.experiments.episodes.record import record_physics_demonstration
        from lor_sim.sim import RecyclingScene

        demo, _ = record_physics_demonstration(expert, "transition-rewards", run_seed, demo_steps, suboptimal_prob,
                                               progress=False)
        scene = RecyclingScene(seed=np.random.SeedSequence([seed, HELD_OUT_STREAM]))
    else:
        demo = record_demonstration(expert, "transition-rewards", run_seed, demo_steps, task.gamma, suboptimal_prob,
                                    task=task, starts=starts)
    held = held_out_starts(seed, held_out, task)

    def games(policy_pi: np.ndarray) -> list[int | None]:
        if world == "physics":
            return _physics_games(policy_pi, held, seed, scene)
        rng = np.random.default_rng([seed, HELD_OUT_STREAM, index, run])
        return [_symbolic_game(policy_pi, s, rng, task, limit) for s in held]

    rows = {"demonstrator": {"policy": [names[a] for a in np.argmax(pi, axis=1)], "games": games(pi),
                             "learn_s": 0.0}}
    for method in methods:
        t0 = time.perf_counter()
        policy, _ = learn_policy(method, demo, run_seed)
        learn_s = time.perf_counter() - t0
        rows[method] = {"policy": [names[int(a)] for a in policy],
                        "games": games(one_hot_policy(policy, task.n_actions)), "learn_s": learn_s}
    visited = sorted({int(x) for x in demo.x} | {int(demo.y[-1])})
    return {"demonstration": {"steps": len(demo), "states_visited": len(visited),
                              "tie_states_visited": [task.states[x] for x in tied_states(task.gamma, task=task)
                                                     if x in visited]},
            "rows": rows}


# ------------------------------------------------------------------ the rows


def _stat(values) -> dict:
    from lor_sim.experiments.core.stats import mean_ci95

    mean, lo, hi = mean_ci95(np.asarray(values, dtype=float))
    return {"mean": float(mean), "ci95": [float(lo), float(hi)]}


def _index(policy: list[str], task: Task | None = None) -> np.ndarray:
    return np.array([as_task(task).action_index(a) for a in policy])


def row_metrics(learnt: list[list[str]], demonstrator: list[str], games: list[list[int | None]],
                task: Task | None = None) -> dict:
    """The metrics of one row from its runs' policies (action names per state) and games."""
    task = as_task(task)
    optimal = true_optimal_actions(task.gamma, task=task)
    ties = tied_states(task.gamma, task=task)
    demo = _index(demonstrator, task)
    n_states, limit = task.n_states, game_steps(task)
    errors = [x for x in range(n_states) if not optimal[x, demo[x]]]
    policies = np.array([_index(p, task) for p in learnt])  # [run, x]
    copies = policies == demo[None, :]
    steps = [[limit if n is None else n for n in run] for run in games]
    cleared = [[n is not None for n in run] for run in games]
    out = {
        "runs": len(learnt),
        "agreement": _stat(copies.mean(axis=1)),
        "ties": {task.states[x]: float(copies[:, x].mean()) for x in ties},
        "ties_copied": _stat(copies[:, list(ties)].sum(axis=1)),
        "errors_copied": _stat(copies[:, errors].mean(axis=1)) if errors else None,
        "optimal_states": _stat(optimal[np.arange(n_states)[None, :], policies].sum(axis=1)),
        "goal_fraction": _stat([expected_goal_fraction(p, task=task) for p in policies]),
        "steps_to_clear": _stat(np.mean(steps, axis=1)),
        "cleared": float(np.mean(cleared)),
    }
    return out


def _method_summary(method: str, rows: list[dict], experts: list[str], n_runs: int, task: Task | None = None
                    ) -> dict:
    """What one method does across demonstrators: the choices among equals it follows
    (copied in every demonstrator's runs) and how far its policies depend on the demonstrator."""
    task = as_task(task)
    mine = {r["expert"]: r for r in rows if r["method"] == method}
    chosen = np.array([[_index(mine[e]["policies"][run], task) for e in experts]
                       for run in range(n_runs)])  # [run, e, x]
    shown = np.array([_index(mine[e]["demonstrator_policy"], task) for e in experts])  # [e, x]
    copied = (chosen == shown[None]).all(axis=1)  # [run, x]: every demonstrator's choice copied
    follows = {task.states[x]: float(copied[:, x].mean()) for x in tied_states(task.gamma, task=task)}
    same = [float((c == c[0]).all(axis=0).sum()) for c in chosen]
    return {"method": method, "behaviour": behaviour_of(method), "follows_ties": follows,
            "same_policy_across_experts": _stat(same) if len(experts) > 1 else None,
            "learn_s": float(np.mean([r["learn_s"] for r in mine.values()]))}


def indistinguishable_ties(gamma: float = GAMMA, task: Task | None = None) -> list[str]:
    """Tie states whose equally optimal actions lead to the same next-state distribution:
    no state reward ``r(x)`` can tell them apart (``Q*(x, a; r)`` is the same for each)."""
    task = as_task(task)
    P, optimal = task.transition_matrix(), true_optimal_actions(gamma, task=task)
    out = []
    for x in tied_states(gamma, task=task):
        rows = P[np.flatnonzero(optimal[x]), x]
        if np.allclose(rows, rows[0]):
            out.append(task.states[x])
    return out


# ------------------------------------------------------------------ the experiment


def compare(
    *,
    experts=DEFAULT_EXPERTS,
    methods=DEFAULT_METHODS,
    world: str = "symbolic",
    seed: int = 0,
    seeds: int | None = None,
    demo_steps: int = DEFAULT_DEMO_STEPS,
    held_out: int | None = None,
    suboptimal_prob: float = 0.3,
    workers: int | None = None,
    progress: bool = True,
    task: Task | None = None,
    starts: str = "task",
) -> dict:
    """Table 4: every method learns from every demonstrator (see the module docstring), on the
    paper's game or any ``task`` (symbolic), the demonstrations starting as ``starts`` says.

    Returns the JSON-ready result: ``rows`` (one per demonstrator and method, the
    demonstrator's own row first), ``methods`` (per method: the choices among equals
    it follows, how much its policy depends on the demonstrator) and ``model`` (the tie
    states, and those no state reward can tell apart); the finding and Table 4 are
    written from it by :mod:`lor_sim.experiments.reports.table4`.
    """
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    if world not in WORLDS:
        raise ValueError(f"unknown world {world!r}; expected one of {', '.join(WORLDS)}")
    task = as_task(task)
    if world != "symbolic" and not task.is_paper:
        raise ValueError(f"compare on the robot plays the paper's game; {task.describe()} is compared with "
                         f"--world symbolic")
    experts, methods = check_experts(experts, task), check_methods(methods)
    seeds = DEFAULT_SEEDS[world] if seeds is None else seeds
    held_out = DEFAULT_HELD_OUT[world] if held_out is None else held_out
    check_positive_integers(seeds=seeds, demo_steps=demo_steps, held_out=held_out)
    keys = [f"{i}/{r}" for i in range(len(experts)) for r in range(seeds)]
    work = partial(run_unit, experts=tuple(experts), methods=tuple(methods), world=world, seed=seed,
                   demo_steps=demo_steps, held_out=held_out, suboptimal_prob=suboptimal_prob,
                   **({} if task.is_paper and starts == "task" else {"task": task, "starts": starts}))
    units = run_units(keys, work, workers=min(workers or default_workers(), len(keys)), progress=progress,
                      description=f"compare ({world})")
    data = assemble(units, experts, methods, seeds, task)
    data.update(world=world, seed=seed, seeds=seeds, demo_steps=demo_steps, held_out=held_out,
                held_out_starts=[task.states[s] for s in held_out_starts(seed, held_out, task)],
                max_game_steps=game_steps(task), suboptimal_prob=suboptimal_prob)
    if not task.is_paper:
        data.update(task=task.describe(), task_source=task.to_dict(), n_states=task.n_states,
                    n_actions=task.n_actions, demo_starts=starts)
    return data


def assemble(units: dict, experts: list[str], methods: list[str], seeds: int, task: Task | None = None) -> dict:
    """Rows and per-method summaries from the units' policies and games."""
    task = as_task(task)
    rows = []
    for i, expert in enumerate(experts):
        runs = [units[f"{i}/{r}"] for r in range(seeds)]
        demonstrator = runs[0]["rows"]["demonstrator"]["policy"]
        for method in ("demonstrator", *methods):
            learnt = [u["rows"][method]["policy"] for u in runs]
            row = {"expert": expert, "method": method,
                   "behaviour": "demonstrator" if method == "demonstrator" else behaviour_of(method),
                   "caption": f"demonstrator: {expert}" if method == "demonstrator" else caption_of(method),
                   "label": "demonstrator" if method == "demonstrator" else method_label(method),
                   **row_metrics(learnt, demonstrator, [u["rows"][method]["games"] for u in runs], task),
                   "learn_s": float(np.mean([u["rows"][method]["learn_s"] for u in runs])),
                   "demonstrator_policy": demonstrator, "policies": learnt}
            rows.append(row)
    demos = {e: [units[f"{i}/{r}"]["demonstration"] for r in range(seeds)] for i, e in enumerate(experts)}
    return {
        "experts": experts,
        "methods": methods,
        "rows": rows,
        "summaries": [_method_summary(m, rows, experts, seeds, task) for m in methods],
        "demonstrations": {e: {"steps": _stat([d["steps"] for d in ds]),
                               "states_visited": _stat([d["states_visited"] for d in ds]),
                               "all_tie_states_visited": float(np.mean([len(d["tie_states_visited"])
                                                                        == len(tied_states(task.gamma, task=task))
                                                                        for d in ds]))}
                           for e, ds in demos.items()},
        "model": {"tie_states": [task.states[x] for x in tied_states(task.gamma, task=task)],
                  "indistinguishable_by_state_reward": indistinguishable_ties(task=task)},
    }
