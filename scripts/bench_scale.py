"""Benchmark: the runner's units on the local and the Ray executor, 1 and 2 workers (issue 12).

The same units -- ``estimate-model``'s 96 state-action pairs of ``ROLLOUTS`` physics
rollouts each -- run four ways: ``local`` with 1 worker (in this process) and 2
(spawned processes), ``ray`` with 1 and 2 (a fresh local Ray instance of that many
CPUs each time).  Each wall time counts everything a user waits for: process or Ray
start-up, the units, the shut-down; Ray's start-up (``ray.init``) is also reported
apart, so the overhead is measured, not guessed.  Every figure is a ratio against
the local run in the same call; the results of the four runs are checked identical.

Per-unit costs of the physics Table 1 (one direct-learning run of 200 primitives on
the robot, one pool demonstration of 100) are timed in this process and turned into
the sizing of Table 1 at 1000 runs per cell (the symbolic table's size).

    python scripts/bench_scale.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

ROLLOUTS = 10
TARGET = 0.8
"""Ray with 2 workers at >= 0.8 of local multiprocessing throughput (issue 12)."""


def _estimate_units(rollouts: int):
    from lor_sim.experiments.tables.model import NOMINAL, _rollout_unit, pair_key
    from lor_sim.game.labels import N_ACTIONS, N_STATES

    keys = [pair_key(x, a) for x in range(N_STATES) for a in range(N_ACTIONS)]
    return keys, partial(_rollout_unit, (0, rollouts, NOMINAL))


def time_executor(executor: str, workers: int, keys, work) -> dict:
    """Wall seconds of one run (start-up and shut-down included) and its results."""
    from lor_sim.experiments.core import executors
    from lor_sim.experiments.core.runner import run_units

    start = time.perf_counter()
    startup = 0.0
    if executor == "ray":
        executors.ray_connect(None, workers)
        startup = time.perf_counter() - start
    results = run_units(keys, work, workers=workers, executor=executor, progress=False)
    if executor == "ray":
        import ray

        ray.shutdown()
    wall = time.perf_counter() - start
    return {"wall_s": wall, "startup_s": startup, "units_per_s": len(keys) / wall, "results": results}


def executor_throughput(rollouts: int) -> dict:
    keys, work = _estimate_units(rollouts)
    runs = {f"{ex}_{w}": time_executor(ex, w, keys, work) for ex in ("local", "ray") for w in (1, 2)}
    reference = runs["local_1"]["results"]
    identical = all(run.pop("results") == reference for run in runs.values())
    local2 = runs["local_2"]["units_per_s"]
    ray2 = runs["ray_2"]
    steady = len(keys) / (ray2["wall_s"] - ray2["startup_s"])
    return {
        "units": len(keys), "rollouts_per_unit": rollouts, "primitives": len(keys) * rollouts,
        "runs": runs,
        "throughput_vs_local_2": {name: run["units_per_s"] / local2 for name, run in runs.items()},
        "speedup_2_workers": {"local": local2 / runs["local_1"]["units_per_s"],
                              "ray": ray2["units_per_s"] / runs["ray_1"]["units_per_s"]},
        "ray_2_after_startup_vs_local_2": steady / local2,
        "identical_results": identical,
        "target": f"ray with 2 workers >= {TARGET} x local with 2",
        "meets_target": ray2["units_per_s"] / local2 >= TARGET,
    }


def unit_costs(repeats: int) -> dict:
    """Seconds per direct-learning unit and per pool demonstration, timed here."""
    import numpy as np

    from lor_sim.experiments.tables import physics as T
    from lor_sim.game.rules import transition_matrix

    demo_work = partial(T._demo_unit, (0, T.DEFAULT_DEMO_STEPS, T.TABLE_DEMO_STEPS, T.PhysicsSettings().world))
    demo_work("pool/optimal/99")  # warm-up: imports, first scene
    start = time.perf_counter()
    pool = {e: [demo_work(f"pool/{e}/{i}") for i in range(repeats)] for e in T.EXPERTS}
    demo_s = (time.perf_counter() - start) / (2 * repeats)
    inputs = T.DirectInputs(0, T.PhysicsSettings().config, np.asarray(transition_matrix()).tolist(), pool,
                            T.PhysicsSettings().world)
    methods = [m for m, e in T._cells() if e == "optimal"]
    start = time.perf_counter()
    for i in range(repeats):
        for m in methods:
            T._direct_unit(inputs, f"{m}/optimal/{i}")
    direct_s = (time.perf_counter() - start) / (repeats * len(methods))
    demo_steps = float(np.mean([len(d["x"]) for p in pool.values() for d in p]))
    return {"direct_unit_s": direct_s, "direct_unit_primitives": T.PhysicsSettings().steps,
            "demo_unit_s": demo_s, "demo_unit_primitives_cut": demo_steps, "demo_unit_primitives": T.DEFAULT_DEMO_STEPS,
            "units_timed": repeats * (len(methods) + 2)}


def sizing(costs: dict, efficiency: float, runs_per_cell: int = 1000, cores=(2, 16, 64, 256)) -> dict:
    """Physics Table 1 with ``runs_per_cell`` direct runs per cell from measured unit costs.

    ``wall_hours`` assumes perfect scaling (core-hours / cores, a lower bound);
    ``wall_hours_at_efficiency`` divides by the parallel efficiency measured here for
    Ray from 1 to 2 workers as well (on a shared machine, a pessimistic figure)."""
    from lor_sim.experiments.tables import physics as T

    cells = len(T._cells())
    direct, demos = cells * runs_per_cell, 2 * runs_per_cell  # a pool demonstration per run and expert
    primitives = direct * costs["direct_unit_primitives"] + demos * costs["demo_unit_primitives"]
    core_h = (direct * costs["direct_unit_s"] + demos * costs["demo_unit_s"]) / 3600
    return {"runs_per_cell": runs_per_cell, "cells": cells, "direct_units": direct, "demo_units": demos,
            "primitives": primitives, "core_hours": core_h, "parallel_efficiency": efficiency,
            "wall_hours": {str(n): core_h / n for n in cores},
            "wall_hours_at_efficiency": {str(n): core_h / (n * efficiency) for n in cores}}


def run(quick: bool = False) -> dict:
    try:
        import ray  # noqa: F401
    except ImportError:
        return {"skipped": 'Ray not installed: pip install -e ".[ray]"'}
    out = executor_throughput(2 if quick else ROLLOUTS)
    out["unit_costs"] = unit_costs(1 if quick else 2)
    efficiency = min(1.0, out["speedup_2_workers"]["ray"] / 2)
    out["sizing_table1_1000"] = sizing(out["unit_costs"], efficiency)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 rollouts per unit, 1 timed unit of each kind")
    print(json.dumps(run(quick=parser.parse_args().quick), indent=1))


if __name__ == "__main__":
    main()
