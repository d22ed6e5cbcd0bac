"""Benchmark: ``lor_sim.value_iteration`` against pymdptoolbox on random MDPs (issue 12, part 5).

The same random MDPs (5-60 states, 2-6 actions, reward ``r[x]`` on the state as in
the paper's §3.1) are solved by :func:`lor_sim.mdp.value_iteration`, by the iterative
sweep it used before (:func:`lor_sim.mdp.value_iteration_result`, still the batched
path) and by pymdptoolbox's ``PolicyIteration`` and ``ValueIteration`` (the peer,
``pip install -e ".[bench]"``).  Every figure is the best of a few repeats of the whole
set.  *Same answer* is checked on every MDP: the greedy policy of our ``Q`` (lowest
index on ties) equals pymdptoolbox's policy, and ``max |V - V_peer|`` is within
:data:`lor_sim.mdp.solvers.DEFAULT_TOLERANCE`.

    python scripts/bench_solvers.py [--quick]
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

from lor_sim.mdp.solvers import (  # noqa: E402
    DEFAULT_TOLERANCE,
    greedy_policy,
    value_iteration,
    value_iteration_result,
)

GAMMA = 0.9
STATE_SIZES = tuple(range(5, 61, 5))
ACTION_SIZES = (2, 4, 6)


def random_mdp(n_states: int, n_actions: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random ``P[a, x, y]`` (about 30 % of the moves possible, each row a
    distribution) and a state reward ``r[x]`` uniform in [-1, 1]."""
    P = rng.random((n_actions, n_states, n_states)) * (rng.random((n_actions, n_states, n_states)) < 0.3)
    P[:, np.arange(n_states), rng.integers(0, n_states, n_states)] += 0.1  # no empty row
    P /= P.sum(axis=-1, keepdims=True)
    return P, rng.uniform(-1.0, 1.0, n_states)


def random_mdps(per_size: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [random_mdp(s, a, rng) for s in STATE_SIZES for a in ACTION_SIZES for _ in range(per_size)]


def peer_policy_iteration(P: np.ndarray, r: np.ndarray, gamma: float = GAMMA):
    """pymdptoolbox's ``PolicyIteration`` (exact evaluation); ``(policy, V)``."""
    import mdptoolbox.mdp

    solver = mdptoolbox.mdp.PolicyIteration(P, r, gamma)
    solver.run()
    return np.array(solver.policy), np.array(solver.V)


def peer_value_iteration(P: np.ndarray, r: np.ndarray, gamma: float = GAMMA):
    """pymdptoolbox's ``ValueIteration`` (its own epsilon-optimal stop); ``(policy, V)``."""
    import mdptoolbox.mdp

    solver = mdptoolbox.mdp.ValueIteration(P, r, gamma)
    solver.run()
    return np.array(solver.policy), np.array(solver.V)


def same_answer(P: np.ndarray, r: np.ndarray, gamma: float = GAMMA) -> tuple[bool, float]:
    """Whether ``value_iteration`` and the peer's ``PolicyIteration`` agree on ``(P, r)``:
    same greedy policy and values within ``DEFAULT_TOLERANCE``; also the value gap."""
    V, Q = value_iteration(P, r, gamma)
    policy, V_peer = peer_policy_iteration(P, r, gamma)
    gap = float(np.max(np.abs(V - V_peer)))
    return bool(np.array_equal(greedy_policy(Q), policy) and gap <= DEFAULT_TOLERANCE), gap


def _best_time(solve, mdps, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for P, r in mdps:
            solve(P, r)
        best = min(best, time.perf_counter() - start)
    return best


def run(quick: bool = False) -> dict:
    """Seconds to solve the whole set with each solver; ratios against the peer's
    ``PolicyIteration``; the same-answer check.  ``{"skipped": ...}`` without the peer."""
    try:
        import mdptoolbox.mdp  # noqa: F401
    except ImportError:
        return {"skipped": 'pymdptoolbox not installed: pip install -e ".[bench]"'}
    mdps = random_mdps(2 if quick else 5)
    repeats = 2 if quick else 5
    solvers = {
        "lor_sim_value_iteration": lambda P, r: value_iteration(P, r, GAMMA),
        "lor_sim_sweeps": lambda P, r: value_iteration_result(P, r, GAMMA),
        "peer_policy_iteration": peer_policy_iteration,
        "peer_value_iteration": peer_value_iteration,
    }
    seconds = {name: _best_time(solve, mdps, repeats) for name, solve in solvers.items()}
    checks = [same_answer(P, r) for P, r in mdps]
    peer = seconds["peer_policy_iteration"]
    return {
        "mdps": len(mdps),
        "states": [STATE_SIZES[0], STATE_SIZES[-1]],
        "actions": list(ACTION_SIZES),
        "gamma": GAMMA,
        "seconds": seconds,
        "time_vs_peer_policy_iteration": {name: s / peer for name, s in seconds.items()},
        "speedup_vs_peer": peer / seconds["lor_sim_value_iteration"],
        "speedup_vs_sweeps": seconds["lor_sim_sweeps"] / seconds["lor_sim_value_iteration"],
        "same_answer": sum(ok for ok, _ in checks),
        "max_value_gap": max(gap for _, gap in checks),
        "tolerance": DEFAULT_TOLERANCE,
        "target": "time <= the peer's PolicyIteration's, same answer on every MDP",
        "meets_target": seconds["lor_sim_value_iteration"] <= peer and all(ok for ok, _ in checks),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 MDPs per size, 2 repeats")
    print(json.dumps(run(quick=parser.parse_args().quick), indent=1))


if __name__ == "__main__":
    main()
