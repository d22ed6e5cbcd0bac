"""The methods over the game's size (``reproduce scaling``): the question the paper's §6 leaves open.

The paper (§6) says its two-slot game is too small to show what the methods can do.  Here the
same game is posed with 1 to 6 slots (:class:`~lor_sim.game.spec.Game`; 4 to 4 096 states) and,
per size N, measured:

* **Table 1** -- every known-task method (pure RL, 4.1.1-4.1.4) with the optimal and the
  suboptimal expert: the share of learning steps spent at the empty table, mean and 95 %
  interval over ``seeds`` runs, with the paper's common random numbers (one demonstration
  and one learner stream per run, shared by every method; the two-slot row is
  ``reproduce table1`` with the same seeds, bit for bit);
* **steps to 90 %** -- the first step at which the share of runs at the empty table, averaged
  over a window of a tenth of the horizon, reaches 90 % of the optimal policy's long-run share,
  per method (``None``: not within the horizon), and each method's speed-up over pure RL (where
  pure RL does not get there within the horizon, a lower bound: the horizon over the method's steps);
* **Table 4's emulation and imitation rows** -- Method 4.2.1 (the goal reward, emulation) and
  4.2.2 (Bayesian IRL, imitation) from a demonstration by the right-first expert: the states
  where the learnt policy is not optimal, its exact goal share against the optimal policy's,
  and the share of the demonstrator's choices at tied states (its style) it keeps;
* **Method 4.2.2 against demonstration length** -- its non-optimal states from the optimal
  expert's demonstrations of a quarter, one and four times the scaled length.

Scaling (stated in the README).  The paper learns for 200 steps from 100-step demonstrations
in a game of 16 states: 12.5 learning steps and 6.25 demonstrated steps per state.  A learner
must visit a state to learn anything there, so its horizon must grow at least linearly with
the number of states; keeping the paper's ratios (:func:`horizon`, :func:`demo_length`)
gives every size the same budget per state, so a difference between sizes is the task's, not
a shrinking budget's.  PolicyWalk's chain is ``max(20 000, 20 n)`` steps (20 proposals per
reward coordinate at the least, the paper's game's 20 000 at the most).

Each (N, expert) Table 1 block, (N, method, run) Table 4 row and (N, length, run) chain is one
unit of :func:`~lor_sim.experiments.core.runner.run_units` (workers, checkpoints, ``resume``,
Ray).
"""

from __future__ import annotations

import time
from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.experiments.tables.table1 import demonstrations, goal_fraction_ceiling, learn_batch, run_streams
from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import MAX_SLOTS, Game
from lor_sim.lor.demonstration import DemonstrationError
from lor_sim.lor.experts import (
    DEFAULT_SUBOPTIMAL_PROB,
    EXPERTS,
    expert_policy,
    optimal_q,
    record_demonstration,
    tied_states,
    true_optimal_actions,
)
from lor_sim.lor.methods import BIRL_MAX_STATES, expected_goal_fraction, infer_reward
from lor_sim.lor.registry import KNOWN_TASK_METHODS
from lor_sim.lor.unknown_task import learn_goal_state, policy_agreement
from lor_sim.mdp.qlearning import QLearningConfig

DEFAULT_SLOTS = (1, 2, 3, 4, 5)
DEFAULT_SEEDS = 200
"""Table 1 runs per cell and size (``reproduce table1`` has 1 000; 200 keep the default run
within minutes and the intervals within about +-2 points)."""
DEFAULT_IMITATION_RUNS = 8
"""Demonstrations per size behind the emulation and imitation rows and each length of the
4.2.2 series."""
LENGTH_FACTORS = (0.25, 1.0, 4.0)
STYLE_EXPERT = "optimal-right-first"
SCALING_STREAM = 7
BASE_STATES, BASE_STEPS, BASE_DEMO_STEPS, BASE_CHAIN = 16, 200, 100, 20_000
WINDOW_SHARE = 0.1
TARGET_SHARE = 0.9
STUDY_MAX_SLOTS = max(n for n in range(1, MAX_SLOTS + 1) if Game(n).n_states <= BIRL_MAX_STATES)
"""The largest game ``reproduce scaling`` runs (five slots): Method 4.2.2 takes up to
:data:`~lor_sim.lor.methods.BIRL_MAX_STATES` states."""


def horizon(game: Game) -> int:
    """Learning steps: the paper's 200 for 16 states, 12.5 per state."""
    return max(1, BASE_STEPS * game.n_states // BASE_STATES)


def demo_length(game: Game) -> int:
    """Demonstrated steps before the cut: the paper's 100 for 16 states, 6.25 per state."""
    return max(4, BASE_DEMO_STEPS * game.n_states // BASE_STATES)


def chain_length(game: Game) -> int:
    """PolicyWalk steps: ``max(20 000, 20 n)``."""
    return max(BASE_CHAIN, 20 * game.n_states)


def steps_to_share(at_goal: np.ndarray, ceiling: float, window: int, target: float = TARGET_SHARE) -> int | None:
    """The first step ``t`` (counted from 1) at which the share of runs at the goal, averaged over
    steps ``t - window + 1 .. t``, reaches ``target * ceiling``; ``None`` if never."""
    share = at_goal.mean(axis=0)
    if len(share) < window:
        return None
    moving = np.convolve(share, np.ones(window) / window, mode="valid")
    hit = np.flatnonzero(moving >= target * ceiling)
    return None if hit.size == 0 else int(hit[0] + window)


game_of_size = lru_cache(maxsize=None)(Game)
"""One :class:`~lor_sim.game.spec.Game` per size in a process, so that its models (built once per
game) serve every unit the process runs."""


def table1_unit(slots: int, expert: str, *, seeds: int, seed: int) -> dict:
    """Table 1's rows for one expert in the game of ``slots`` slots: every method with a demonstration,
    and pure RL in the first expert's block only (it sees no demonstration: one run serves both)."""
    game = game_of_size(slots)
    steps = horizon(game)
    config = QLearningConfig(steps=steps, gamma=GAMMA)
    streams = run_streams(seed, range(seeds), steps, demo_length(game), game)
    demos = demonstrations(expert, streams, GAMMA, DEFAULT_SUBOPTIMAL_PROB, game)
    ceiling = goal_fraction_ceiling(GAMMA, game)
    runs = ((m, learn_batch(m, None if m == "pure-rl" else demos, streams, config, task=game))
            for m in KNOWN_TASK_METHODS if not (m == "pure-rl" and expert != EXPERTS[0]))
    return {"ceiling": ceiling, "demo_steps": float(demos.length.mean()),
            "rows": block_rows(runs, game, steps, ceiling)}


def block_rows(runs, game: Game, steps: int, ceiling: float) -> dict:
    """A Table 1 block's rows from ``(method, run)`` pairs of ``steps``-step Q-learning runs in
    ``game``: each run's share of steps at the empty table and the method's steps to 90 % of
    ``ceiling`` (:func:`steps_to_share`, a window of a tenth of the horizon)."""
    window = max(1, int(round(WINDOW_SHARE * steps)))
    out = {}
    for method, run in runs:
        out[method] = {"goal_fraction": (run.goal_visits / steps).tolist(),
                       "steps_to_90": steps_to_share(run.states == game.empty_index, ceiling, window)}
    return out


def imitation_unit(slots: int, method: str, run: int, *, seed: int) -> dict:
    """One emulation (4.2.1) or imitation (4.2.2) row's run: the right-first expert demonstrates."""
    game = game_of_size(slots)
    rng = np.random.default_rng([seed, SCALING_STREAM, slots, run])
    try:
        demo = record_demonstration(STYLE_EXPERT, "transitions", None, demo_length(game), GAMMA, rng=rng, task=game)
    except DemonstrationError:
        return {"demonstration": False}
    if method == "4.2.1":
        policy = learn_goal_state(demo, game.model(), GAMMA, "value-iteration").policy
    else:
        policy = infer_reward(demo.x, demo.a, demo.y, np.random.default_rng([seed, SCALING_STREAM, slots, run, 1]),
                              P=game.transition_matrix(), n_steps=chain_length(game), task=game).map_policy
    return {"demonstration": True, **_policy_scores(game, policy, demo)}


@lru_cache(maxsize=None)
def _optimal_goal_share(game: Game) -> float:
    """The optimal policy's exact goal share over the steps the rows are scored on."""
    return expected_goal_fraction(np.argmax(optimal_q(game, GAMMA), axis=1), BASE_STEPS * 10, game)


def _policy_scores(game: Game, policy: np.ndarray, demo) -> dict:
    optimal = true_optimal_actions(GAMMA, task=game)
    best = _optimal_goal_share(game)
    demonstrator = np.argmax(expert_policy(STYLE_EXPERT, GAMMA, task=game), axis=1)
    ties = [x for x in tied_states(GAMMA, task=game) if x in set(demo.x.tolist())]
    matched, total = policy_agreement(policy, demo.x, demo.a)
    return {"non_optimal": int((~optimal[np.arange(game.n_states), policy]).sum()),
            "goal_share_of_optimal": expected_goal_fraction(policy, BASE_STEPS * 10, game) / best,
            "reproduced": matched / total,
            "style_kept": None if not ties else float(np.mean(policy[ties] == demonstrator[ties]))}


def length_unit(slots: int, factor: float, run: int, *, seed: int) -> dict:
    """Method 4.2.2's non-optimal states from an optimal demonstration ``factor`` times the
    scaled length (a shorter one is a prefix of a longer one: the same stream)."""
    game = game_of_size(slots)
    steps = max(2, int(round(factor * demo_length(game))))
    rng = np.random.default_rng([seed, SCALING_STREAM + 1, slots, run])
    try:
        demo = record_demonstration("optimal", "transitions", None, steps, GAMMA, rng=rng, task=game)
    except DemonstrationError:
        return {"steps": steps, "non_optimal": None}
    result = infer_reward(demo.x, demo.a, demo.y, np.random.default_rng([seed, SCALING_STREAM + 1, slots, run, 1]),
                          P=game.transition_matrix(), n_steps=chain_length(game), task=game)
    optimal = true_optimal_actions(GAMMA, task=game)
    visited = len(set(demo.x.tolist()) | {int(demo.y[-1])})
    return {"steps": len(demo), "states_visited": visited,
            "non_optimal": int((~optimal[np.arange(game.n_states), result.map_policy]).sum())}


def scaling_unit(key: str, *, seeds: int, seed: int) -> dict:
    """Unit ``<N>/table1/<expert>``, ``<N>/imitation/<method>/<run>`` or ``<N>/length/<factor>/<run>``."""
    parts = key.split("/")
    slots = int(parts[0])
    if parts[1] == "table1":
        return table1_unit(slots, parts[2], seeds=seeds, seed=seed)
    if parts[1] == "imitation":
        return imitation_unit(slots, parts[2], int(parts[3]), seed=seed)
    return length_unit(slots, float(parts[2]), int(parts[3]), seed=seed)


def unit_keys(slots, runs: int) -> list[str]:
    """Every unit, the largest games first (their units are the longest: workers stay busy)."""
    keys = []
    for n in sorted(slots, reverse=True):
        keys += [f"{n}/table1/{e}" for e in EXPERTS]
        keys += [f"{n}/imitation/{m}/{r}" for m in ("4.2.1", "4.2.2") for r in range(runs)]
        keys += [f"{n}/length/{f:g}/{r}" for f in LENGTH_FACTORS for r in range(runs)]
    return keys


def mean_ci(values, low: float = 0.0, high: float = np.inf) -> dict:
    """Mean and 95 % interval of the values given (``None``: left out), the interval clipped to
    the quantity's range ``[low, high]`` (a share cannot pass 1, a count 0)."""
    values = [v for v in values if v is not None]
    if not values:
        return {"mean": None, "ci95": [None, None], "runs": 0}
    mean, lo, hi = mean_ci95(np.asarray(values, dtype=float))
    return {"mean": float(mean), "ci95": [float(max(lo, low)), float(min(hi, high))], "runs": len(values)}


def table1_of_blocks(blocks: dict) -> dict:
    """Table 1's cells (mean and clipped 95 % interval) from the expert blocks' rows; pure RL ran
    once, in the first expert's block, and serves both columns."""
    table1 = {}
    for expert, block in blocks.items():
        for method, row in block["rows"].items():
            table1.setdefault(method, {})[expert] = mean_ci(row["goal_fraction"], 0.0, 1.0)
    for expert in EXPERTS[1:]:
        table1["pure-rl"][expert] = table1["pure-rl"][EXPERTS[0]]
    return table1


def steps_and_speedups(blocks: dict, key: str, steps: int) -> tuple[dict, dict, dict]:
    """Per method and expert, from the expert blocks' rows: the steps to the target ``key`` names
    (``"steps_to_90"``), the speed-up over pure RL and, where pure RL does not get there within the
    ``steps`` of the horizon, the speed-up's lower bound (the horizon over the method's steps)."""
    reached = {}
    for expert, block in blocks.items():
        for method, row in block["rows"].items():
            reached.setdefault(method, {})[expert] = row[key]
    for expert in EXPERTS[1:]:  # pure RL ran once, in the first expert's block
        reached["pure-rl"][expert] = reached["pure-rl"][EXPERTS[0]]
    pure = reached["pure-rl"]
    speedup = {m: {e: None if reached[m][e] is None or pure[e] is None else pure[e] / reached[m][e]
                   for e in EXPERTS} for m in KNOWN_TASK_METHODS}
    at_least = {m: {e: steps / reached[m][e] if pure[e] is None and reached[m][e] else None for e in EXPERTS}
                for m in KNOWN_TASK_METHODS}
    return reached, speedup, at_least


def size_result(n: int, units: dict, runs: int) -> dict:
    game = game_of_size(n)
    blocks = {expert: units[f"{n}/table1/{expert}"] for expert in EXPERTS}
    ceiling = blocks[EXPERTS[-1]]["ceiling"]
    table1 = table1_of_blocks(blocks)
    steps_to, speedup, at_least = steps_and_speedups(blocks, "steps_to_90", horizon(game))
    rows = {}
    for method in ("4.2.1", "4.2.2"):
        got = [units[f"{n}/imitation/{method}/{r}"] for r in range(runs)]
        got = [g for g in got if g["demonstration"]]
        rows[method] = {k: mean_ci([g[k] for g in got], 0.0, game.n_states if k == "non_optimal" else 1.0)
                        for k in ("non_optimal", "goal_share_of_optimal", "reproduced", "style_kept")}
    lengths = {}
    for f in LENGTH_FACTORS:
        got = [units[f"{n}/length/{f:g}/{r}"] for r in range(runs)]
        lengths[f"{f:g}"] = {"steps": float(np.mean([g["steps"] for g in got])),
                             "states_visited": mean_ci([g.get("states_visited") for g in got], 0, game.n_states),
                             "non_optimal": mean_ci([g["non_optimal"] for g in got], 0, game.n_states)}
    return {"slots": n, "states": game.n_states, "actions": game.n_actions, "horizon": horizon(game),
            "demo_length": demo_length(game), "chain_steps": chain_length(game), "ceiling": ceiling,
            "table1": table1, "steps_to_90": steps_to, "speedup": speedup, "speedup_at_least": at_least,
            "table4": rows,
            "birl_by_length": lengths}


def scaling(
    *,
    slots=DEFAULT_SLOTS,
    seeds: int = DEFAULT_SEEDS,
    runs: int = DEFAULT_IMITATION_RUNS,
    seed: int = 0,
    workers: int | None = None,
    checkpoint: str | None = None,
    resume: bool = False,
    progress: bool = True,
    executor: str = "local",
    ray_address: str | None = None,
) -> dict:
    """The experiment of the module docstring over the game sizes ``slots``; returns the
    JSON-ready result (``sizes``: one entry per size, smallest first).  ``seeds``: Table 1
    runs per cell; ``runs``: demonstrations behind each imitation row and length."""
    from lor_sim.experiments.core.runner import check_positive_integers, default_workers, run_units

    slots = check_sizes(slots)
    check_positive_integers(seeds=seeds, runs=runs)
    t0 = time.perf_counter()
    signature = {"slots": slots, "seeds": seeds, "runs": runs, "seed": seed}
    units = run_units(unit_keys(slots, runs), partial(scaling_unit, seeds=seeds, seed=seed),
                      workers=workers or default_workers(), checkpoint=None if checkpoint is None else Path(checkpoint),
                      signature=signature, resume=resume, progress=progress, description="scaling",
                      executor=executor, ray_address=ray_address)
    sizes = [size_result(n, units, runs) for n in slots]
    return {"slots": slots, "seeds": seeds, "runs": runs, "seed": seed, "settings": scaling_settings(),
            "sizes": sizes, "wall_s": time.perf_counter() - t0}


def check_sizes(slots) -> list[int]:
    """The game sizes, sorted, each once; ``ValueError`` for none or one out of range (before any work)."""
    slots = sorted({int(n) for n in slots})
    if not slots:
        raise ValueError("give at least one game size (`slots`)")
    for n in slots:
        if Game(n).n_states > BIRL_MAX_STATES:  # Game(n) refuses a size out of range before any work
            raise ValueError(f"reproduce scaling runs games of up to {STUDY_MAX_SLOTS} slots ({BIRL_MAX_STATES} states): "
                             f"Method 4.2.2 plans on the dense model, {n} slots would need "
                             f"{Game(n).n_actions * Game(n).n_states ** 2 * 8 / 1e9:.1f} GB")
    return slots


def scaling_settings() -> dict:
    """The experiment's constants, as its JSON records them."""
    return {"gamma": GAMMA, "suboptimal_prob": DEFAULT_SUBOPTIMAL_PROB, "style_expert": STYLE_EXPERT,
            "length_factors": list(LENGTH_FACTORS), "window_share": WINDOW_SHARE, "target_share": TARGET_SHARE,
            "scaling": "horizon 12.5 and demonstration 6.25 steps per state (the paper's 200 and 100 "
                       "for 16 states); PolicyWalk max(20 000, 20 n) steps"}
