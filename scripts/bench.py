#!/usr/bin/env python3
"""lor_sim benchmarks: every speed figure as a ratio against a baseline measured in the same run.

    python scripts/bench.py [--quick] [--json PATH] [--only NAME ...]

Sections (each also runnable alone from its own script):

* ``table1``   -- ``reproduce table1`` with 1000 seeds x 10 cells, vectorised, against a
  plain per-seed loop (``q_learning_reference``) timed on a subset and scaled;
* ``birl``     -- PolicyWalk steps/s against re-solving the MDP at every step;
* ``physics``  -- the env's primitive loop against raw ``mujoco.mj_step`` on the same model,
  ms per primitive;
* ``render``   -- frames/s at 640x480 with and without shadows, and MP4 encode rate;
* ``demo``     -- ``lor-sim demo`` wall time and its split into physics, rendering and encoding.

Timings are wall-clock on whatever machine runs this (core count and versions are recorded).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def _load(name: str):
    path = HERE / f"{name}.py"
    if not path.exists():
        return None
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bench_table1(quick: bool = False) -> dict:
    """Vectorised Table 1 against the plain per-seed loop of the same runs."""
    from lor_sim.experiments.known_task import (
        demonstrations,
        learn_batch,
        run_known_task,
        run_streams,
    )
    from lor_sim.game import EMPTY_INDEX, reward_vector, transition_matrix
    from lor_sim.lor.known_task import DEMO_KIND, METHODS, initial_q_batch
    from lor_sim.mdp.qlearning import QLearningConfig, q_learning_reference

    seeds = 200 if quick else 1000
    run_known_task(seeds=20)  # warm-up
    t0 = time.perf_counter()
    results = run_known_task(seeds=seeds, seed=0)
    vectorised = time.perf_counter() - t0

    # Baseline: the same runs one seed at a time, each with the scalar loop.
    loop_seeds = 50 if quick else 100
    P, r = transition_matrix(), reward_vector()
    config = QLearningConfig()
    t0 = time.perf_counter()
    for run in range(loop_seeds):
        streams = run_streams(0, range(run, run + 1), 200, 100)
        for expert in ("optimal", "suboptimal"):
            demos = demonstrations(expert, streams, config.gamma, 0.3)
            for method in METHODS:
                if DEMO_KIND[method] is None:
                    Q0 = np.zeros((16, 6))
                else:
                    Q0 = initial_q_batch(method, demos.x, demos.a, demos.r, demos.y, demos.mask, P, r, config)[0]
                q_learning_reference(P, r, Q0, streams.learn_starts[0], streams.learn_uniforms[0], config, EMPTY_INDEX)
    loop = (time.perf_counter() - t0) * seeds / loop_seeds
    return {
        "seeds": seeds,
        "cells": 10,
        "vectorised_s": vectorised,
        "per_seed_loop_s_scaled": loop,
        "per_seed_loop_measured_seeds": loop_seeds,
        "speedup": loop / vectorised,
        "target": "1000 seeds x 10 cells in < 10 s on one core",
        "check": results.seeds == seeds,
    }


def run_sections(names: list[str], quick: bool) -> dict:
    out: dict = {}
    for name in names:
        t0 = time.perf_counter()
        try:
            if name == "table1":
                out[name] = bench_table1(quick)
            else:
                module = _load(f"bench_{name}")
                if module is None:
                    out[name] = {"skipped": f"scripts/bench_{name}.py not present"}
                    continue
                out[name] = module.run(quick=quick)
        except Exception as err:  # a broken section must not hide the others
            out[name] = {"error": f"{type(err).__name__}: {err}"}
        out[name]["section_wall_s"] = time.perf_counter() - t0
        print(f"{name}: {json.dumps(out[name], default=float)}", flush=True)
    return out


def machine() -> dict:
    info = {"cores": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "platform": platform.platform()}
    try:
        import mujoco

        info["mujoco"] = mujoco.__version__
    except ImportError:
        info["mujoco"] = None
    return info


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", metavar="PATH")
    parser.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    parser.add_argument("--only", nargs="+", default=["table1", "birl", "physics", "render", "demo"])
    args = parser.parse_args(argv)
    results = {"machine": machine(), "sections": run_sections(args.only, args.quick)}
    if args.json:
        from lor_sim.io import atomic_write_json

        atomic_write_json(args.json, json.loads(json.dumps(results, default=float)))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
