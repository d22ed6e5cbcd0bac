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
game's symbolic model, as ``lor-sim demo`` does.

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
from functools import partial

import numpy as np

from lor_sim.experiments.core.world import WORLDS
from lor_sim.lor.methods import expected_goal_fraction, learn_policy
from lor_sim.lor.registry import METHOD_IDS, method as registered
from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, N_STATES, STATES
from lor_sim.game.rules import GAMMA, NON_EMPTY_STATES, outcome, transition_matrix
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


def check_experts(experts) -> list[str]:
    """The expert names, validated (one clear ``ValueError`` for the first bad one)."""
    experts = list(experts)
    if not experts:
        raise ValueError("give at least one expert (--experts E1 E2 ...)")
    for expert in experts:
        check_expert(expert, GAMMA)  # a policy file that is not one fails here, before any work
    if len(set(experts)) != len(experts):
        raise ValueError(f"expert listed twice in {experts}")
    return experts


def check_methods(methods) -> list[str]:
    methods = list(methods)
    if not methods:
        raise ValueError(f"give at least one method (--methods M1 M2 ...; any of {', '.join(METHOD_IDS)})")
    for method in methods:
        registered(method)
    if len(set(methods)) != len(methods):
        raise ValueError(f"method listed twice in {methods}")
    return methods


def held_out_starts(seed: int, n: int) -> list[int]:
    """``n`` start states uniform over the 15 non-empty ones, the same for every row."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, HELD_OUT_STREAM]))
    return [int(NON_EMPTY_STATES[i]) for i in rng.integers(len(NON_EMPTY_STATES), size=n)]


# ------------------------------------------------------------------ one unit: an expert, a run


def _symbolic_game(pi: np.ndarray, start: int, rng: np.random.Generator) -> int | None:
    """Primitives ``pi[x, a]`` needs to clear the table from ``start`` in the game (None: not
    in :data:`MAX_GAME_STEPS`)."""
    x = start
    for n in range(1, MAX_GAME_STEPS + 1):
        a = int(min((np.cumsum(pi[x]) <= rng.random()).sum(), len(ACTIONS) - 1))
        x = outcome(x, a)
        if x == EMPTY_INDEX:
            return n
    return None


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
             held_out: int, suboptimal_prob: float = 0.3) -> dict:
    """Unit ``"<expert index>/<run>"``: the demonstration, every method's policy and every
    policy's held-out games (see the module docstring)."""
    index, run = (int(part) for part in key.split("/"))
    expert, run_seed = experts[index], seed + run
    pi = expert_policy(expert, GAMMA, suboptimal_prob)
    if world == "physics":
        from lor_sim.experiments.episodes.record import record_physics_demonstration
        from lor_sim.sim import RecyclingScene

        demo, _ = record_physics_demonstration(expert, "transition-rewards", run_seed, demo_steps, suboptimal_prob,
                                               progress=False)
        scene = RecyclingScene(seed=np.random.SeedSequence([seed, HELD_OUT_STREAM]))
    else:
        demo = record_demonstration(expert, "transition-rewards", run_seed, demo_steps, GAMMA, suboptimal_prob)
    starts = held_out_starts(seed, held_out)

    def games(policy_pi: np.ndarray) -> list[int | None]:
        if world == "physics":
            return _physics_games(policy_pi, starts, seed, scene)
        rng = np.random.default_rng([seed, HELD_OUT_STREAM, index, run])
        return [_symbolic_game(policy_pi, s, rng) for s in starts]

    rows = {"demonstrator": {"policy": [ACTIONS[a] for a in np.argmax(pi, axis=1)], "games": games(pi),
                             "learn_s": 0.0}}
    for method in methods:
        t0 = time.perf_counter()
        policy, _ = learn_policy(method, demo, run_seed)
        learn_s = time.perf_counter() - t0
        rows[method] = {"policy": [ACTIONS[int(a)] for a in policy], "games": games(one_hot_policy(policy)),
                        "learn_s": learn_s}
    visited = sorted({int(x) for x in demo.x} | {int(demo.y[-1])})
    return {"demonstration": {"steps": len(demo), "states_visited": len(visited),
                              "tie_states_visited": [STATES[x] for x in tied_states(GAMMA) if x in visited]},
            "rows": rows}


# ------------------------------------------------------------------ the rows


def _stat(values) -> dict:
    from lor_sim.experiments.core.stats import mean_ci95

    mean, lo, hi = mean_ci95(np.asarray(values, dtype=float))
    return {"mean": float(mean), "ci95": [float(lo), float(hi)]}


def _index(policy: list[str]) -> np.ndarray:
    return np.array([ACTIONS.index(a) for a in policy])


def row_metrics(learnt: list[list[str]], demonstrator: list[str], games: list[list[int | None]]) -> dict:
    """The metrics of one row from its runs' policies (action names per state) and games."""
    optimal = true_optimal_actions(GAMMA)
    ties = tied_states(GAMMA)
    demo = _index(demonstrator)
    errors = [x for x in range(N_STATES) if not optimal[x, demo[x]]]
    policies = np.array([_index(p) for p in learnt])  # [run, x]
    copies = policies == demo[None, :]
    steps = [[MAX_GAME_STEPS if n is None else n for n in run] for run in games]
    cleared = [[n is not None for n in run] for run in games]
    out = {
        "runs": len(learnt),
        "agreement": _stat(copies.mean(axis=1)),
        "ties": {STATES[x]: float(copies[:, x].mean()) for x in ties},
        "ties_copied": _stat(copies[:, list(ties)].sum(axis=1)),
        "errors_copied": _stat(copies[:, errors].mean(axis=1)) if errors else None,
        "optimal_states": _stat(optimal[np.arange(N_STATES)[None, :], policies].sum(axis=1)),
        "goal_fraction": _stat([expected_goal_fraction(p) for p in policies]),
        "steps_to_clear": _stat(np.mean(steps, axis=1)),
        "cleared": float(np.mean(cleared)),
    }
    return out


def _method_summary(method: str, rows: list[dict], experts: list[str], n_runs: int) -> dict:
    """What one method does across demonstrators: the choices among equals it follows
    (copied in every demonstrator's runs) and how far its policies depend on the demonstrator."""
    mine = {r["expert"]: r for r in rows if r["method"] == method}
    chosen = np.array([[_index(mine[e]["policies"][run]) for e in experts] for run in range(n_runs)])  # [run, e, x]
    shown = np.array([_index(mine[e]["demonstrator_policy"]) for e in experts])  # [e, x]
    copied = (chosen == shown[None]).all(axis=1)  # [run, x]: every demonstrator's choice copied
    follows = {STATES[x]: float(copied[:, x].mean()) for x in tied_states(GAMMA)}
    same = [float((c == c[0]).all(axis=0).sum()) for c in chosen]
    return {"method": method, "behaviour": behaviour_of(method), "follows_ties": follows,
            "same_policy_across_experts": _stat(same) if len(experts) > 1 else None,
            "learn_s": float(np.mean([r["learn_s"] for r in mine.values()]))}


def indistinguishable_ties(gamma: float = GAMMA) -> list[str]:
    """Tie states whose equally optimal actions lead to the same next-state distribution:
    no state reward ``r(x)`` can tell them apart (``Q*(x, a; r)`` is the same for each)."""
    P, optimal = transition_matrix(), true_optimal_actions(gamma)
    out = []
    for x in tied_states(gamma):
        rows = P[np.flatnonzero(optimal[x]), x]
        if np.allclose(rows, rows[0]):
            out.append(STATES[x])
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
) -> dict:
    """Table 4: every method learns from every demonstrator (see the module docstring).

    Returns the JSON-ready result: ``rows`` (one per demonstrator and method, the
    demonstrator's own row first), ``methods`` (per method: the choices among equals
    it follows, how much its policy depends on the demonstrator) and ``model`` (the tie
    states, and those no state reward can tell apart); the finding and Table 4 are
    written from it by :mod:`lor_sim.experiments.reports.table4`.
    """
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    if world not in WORLDS:
        raise ValueError(f"unknown world {world!r}; expected one of {', '.join(WORLDS)}")
    experts, methods = check_experts(experts), check_methods(methods)
    seeds = DEFAULT_SEEDS[world] if seeds is None else seeds
    held_out = DEFAULT_HELD_OUT[world] if held_out is None else held_out
    check_positive_integers(seeds=seeds, demo_steps=demo_steps, held_out=held_out)
    keys = [f"{i}/{r}" for i in range(len(experts)) for r in range(seeds)]
    work = partial(run_unit, experts=tuple(experts), methods=tuple(methods), world=world, seed=seed,
                   demo_steps=demo_steps, held_out=held_out, suboptimal_prob=suboptimal_prob)
    units = run_units(keys, work, workers=min(workers or default_workers(), len(keys)), progress=progress,
                      description=f"compare ({world})")
    data = assemble(units, experts, methods, seeds)
    data.update(world=world, seed=seed, seeds=seeds, demo_steps=demo_steps, held_out=held_out,
                held_out_starts=[STATES[s] for s in held_out_starts(seed, held_out)],
                max_game_steps=MAX_GAME_STEPS, suboptimal_prob=suboptimal_prob)
    return data


def assemble(units: dict, experts: list[str], methods: list[str], seeds: int) -> dict:
    """Rows and per-method summaries from the units' policies and games."""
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
                   **row_metrics(learnt, demonstrator, [u["rows"][method]["games"] for u in runs]),
                   "learn_s": float(np.mean([u["rows"][method]["learn_s"] for u in runs])),
                   "demonstrator_policy": demonstrator, "policies": learnt}
            rows.append(row)
    demos = {e: [units[f"{i}/{r}"]["demonstration"] for r in range(seeds)] for i, e in enumerate(experts)}
    return {
        "experts": experts,
        "methods": methods,
        "rows": rows,
        "summaries": [_method_summary(m, rows, experts, seeds) for m in methods],
        "demonstrations": {e: {"steps": _stat([d["steps"] for d in ds]),
                               "states_visited": _stat([d["states_visited"] for d in ds]),
                               "all_tie_states_visited": float(np.mean([len(d["tie_states_visited"])
                                                                        == len(tied_states(GAMMA)) for d in ds]))}
                           for e, ds in demos.items()},
        "model": {"tie_states": [STATES[x] for x in tied_states(GAMMA)],
                  "indistinguishable_by_state_reward": indistinguishable_ties()},
    }
