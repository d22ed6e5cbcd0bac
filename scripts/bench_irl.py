#!/usr/bin/env python3
"""Benchmark: Method 4.2.2 beside the field's IRL, on the same demonstrations, side by side.

For each task (the paper's game, FrozenLake 4x4 and 8x8 slippery, Taxi) and each demonstration
length (10, 30, 100, 300 optimal pairs from uniform starts: ``optimal_pairs`` of
:mod:`lor_sim.experiments.tables.tasks`, one stream per seed), in the same run:

* Method 4.2.2 (PolicyWalk, the paper's settings: 20 000 steps, alpha 1, MAP reward; and the
  posterior mean of the same chain);
* maximum causal entropy IRL (Ziebart 2010) from ``irl-maxent`` (the ``peer`` extra), one-hot
  state features, its README's exponentiated gradient ascent, at most ``--peer-max-steps``
  gradient steps;

each scored by the share of the states with a preference where the recovered reward's optimal
policy is optimal for the true task, the return from the start relative to the optimal
policy's (a random policy 0), and its wall time; the ratio peer / 4.2.2 of the wall times is
the speed-up.  Also PolicyWalk steps per second at Taxi's size (500 states x 6 actions, 300
pairs), the target 5 000.

    python scripts/bench_irl.py [--quick] [--seeds N] [--taxi-seeds N] [--tasks ...] [--lengths ...] [--json PATH]

Measured (2 cores, one seed per length): on Taxi the peer took 423 s on 10 pairs and 628 s on 300
(300 gradient steps), Method 4.2.2 1.2 and 1.3 s.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

TASKS = ("recycling", "frozenlake4", "frozenlake8", "taxi")
LENGTHS = (10, 30, 100, 300)


def compare(name: str, length: int, seed: int, peer_max_steps: int) -> dict:
    """One demonstration, the three learners on it."""
    from lor_sim.experiments.core.peer_irl import maxent_irl, policy_quality
    from lor_sim.experiments.tables.tasks import TASKS_STREAM, optimal_pairs, preference_states, task_of
    from lor_sim.lor.methods import infer_reward

    task = task_of(name)
    x, a, y = optimal_pairs(task, length, np.random.default_rng([0, TASKS_STREAM + 1, length, seed]))
    P, states = task.transition_matrix(), preference_states(task)

    def scored(policy, wall):
        q = policy_quality(policy, P, task.reward, task.gamma, task.start, states=states)
        return {"optimal_share": q["optimal_share"], "relative_return": q["relative_return"], "wall_s": wall}

    t0 = time.perf_counter()
    result = infer_reward(x, a, y, np.random.default_rng([0, TASKS_STREAM + 1, length, seed, 1]), P=P,
                          gamma=task.gamma, task=task)
    wall = time.perf_counter() - t0
    out = {"4.2.2": scored(result.map_policy, wall), "4.2.2 mean": scored(result.mean_policy, wall)}
    try:
        found = maxent_irl(P, x, a, y, task.gamma, terminal=task.terminal, seed=seed, max_steps=peer_max_steps)
        out["maxent-causal"] = scored(found.policy, found.wall_s)
    except ImportError as err:
        out["maxent-causal"] = {"skipped": str(err)}
    return out


def policy_walk_speed(quick: bool) -> dict:
    """PolicyWalk steps/s at Taxi's size: one chain on 300 optimal pairs (set-up included)."""
    from lor_sim.experiments.tables.tasks import TASKS_STREAM, optimal_pairs, task_of
    from lor_sim.lor.methods import infer_reward

    task = task_of("taxi")
    x, a, y = optimal_pairs(task, 300, np.random.default_rng([0, TASKS_STREAM + 1, 300, 0]))
    steps = 4000 if quick else 20_000
    t0 = time.perf_counter()
    result = infer_reward(x, a, y, np.random.default_rng(1), P=task.transition_matrix(), gamma=task.gamma,
                          task=task, n_steps=steps)
    wall = time.perf_counter() - t0
    return {"states": task.n_states, "actions": task.n_actions, "pairs": 300, "steps": steps, "wall_s": wall,
            "steps_per_s": steps / wall, "acceptance_rate": float(result.acceptance_rate),
            "policy_changes": int(result.n_policy_iterations), "target_steps_per_s": 5000}


def _mean(values):
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def run(quick: bool = False, seeds: int = 5, taxi_seeds: int = 1, peer_max_steps: int | None = None,
        tasks=TASKS, lengths=None) -> dict:
    from lor_sim.experiments.tables.tasks import PEER_MAX_STEPS

    peer_max_steps = PEER_MAX_STEPS if peer_max_steps is None else peer_max_steps
    lengths = ((10, 300) if quick else LENGTHS) if lengths is None else tuple(lengths)
    out = {"policy_walk_taxi": policy_walk_speed(quick), "peer_max_steps": peer_max_steps, "tasks": {}}
    for name in tasks:
        n_seeds = 1 if quick else (taxi_seeds if name == "taxi" else seeds)
        rows = {}
        for length in lengths:
            runs = [compare(name, length, s, peer_max_steps) for s in range(n_seeds)]
            row = {"seeds": n_seeds}
            for method in ("4.2.2", "4.2.2 mean", "maxent-causal"):
                got = [r[method] for r in runs if "skipped" not in r[method]]
                row[method] = {k: _mean([g[k] for g in got]) for k in ("optimal_share", "relative_return", "wall_s")}
            if row["maxent-causal"]["wall_s"] is not None:
                row["peer_over_4.2.2_time"] = row["maxent-causal"]["wall_s"] / row["4.2.2"]["wall_s"]
            rows[str(length)] = row
            print(f"{name} {length}: {json.dumps(row)}", flush=True)
        out["tasks"][name] = rows
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="one seed, 10 and 300 pairs, a short Taxi chain")
    parser.add_argument("--seeds", type=int, default=5, help="demonstrations per length (default 5)")
    parser.add_argument("--taxi-seeds", type=int, default=1,
                        help="demonstrations per length on Taxi, where the peer takes minutes each (default 1)")
    parser.add_argument("--peer-max-steps", type=int, default=None, help="the peer's gradient steps at most")
    parser.add_argument("--tasks", nargs="+", default=list(TASKS))
    parser.add_argument("--lengths", nargs="+", type=int, help="demonstration lengths (default 10 30 100 300)")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    from lor_sim.io import atomic_write_json, check_writable

    if args.json:
        check_writable(args.json)
    results = run(args.quick, args.seeds, args.taxi_seeds, args.peer_max_steps, args.tasks, args.lengths)
    print(json.dumps(results["policy_walk_taxi"]))
    if args.json:
        atomic_write_json(args.json, results)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
