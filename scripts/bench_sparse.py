"""Benchmark: value iteration and Q-learning on the sparse model of the recycling game at any size.

The game of ``N`` slots (``Game(slots=N)``, ``4 ** N`` states, ``3 N`` actions) as a dense
``P[a, x, y]`` and as a :class:`lor_sim.mdp.sparse.SparseModel` built from its successors
and the restart row of the empty table.  Figures, all best of a few repeats on one core:

* exact value iteration (:func:`lor_sim.mdp.value_iteration`) at N = 4, 5, dense against
  sparse (ratio, same answer checked), and at N = 6 (4 096 states, 18 actions, a 2.4 GB
  dense ``P``: sparse only; target under 1 s), with the model's build time apart;
* vectorised Q-learning (:func:`lor_sim.mdp.qlearning.q_learning`), steps/s of runs x 200
  steps at N = 4 dense against sparse (the same runs checked bit for bit) and at N = 6
  sparse, 1000 runs (200 with ``--quick``), with the time spent in the sparse sampler.

    python scripts/bench_sparse.py [--quick]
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

from lor_sim.game.spec import Game  # noqa: E402
from lor_sim.mdp.qlearning import QLearningConfig, draw_uniforms, q_learning  # noqa: E402
from lor_sim.mdp.solvers import value_iteration  # noqa: E402

GAMMA = 0.9
STEPS = 200
VI_TARGET_S = 1.0


def _timed(fn, repeats: int):
    """``(seconds of each repeat, the last result)``."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def _best(fn, repeats: int):
    times, out = _timed(fn, repeats)
    return min(times), out


def bench_value_iteration(slots: int, dense: bool, repeats: int) -> dict:
    game = Game(slots=slots)
    r = game.reward_vector()
    build_s, model = _best(lambda: Game(slots=slots).sparse_model(), repeats)  # a fresh game: built anew
    value_iteration(model, r, GAMMA)  # warm-up: scipy.sparse.linalg's import
    sparse_s, (V, Q) = _best(lambda: value_iteration(model, r, GAMMA), repeats)
    out = {"states": game.n_states, "actions": game.n_actions, "nnz": model.nnz,
           "sparse_build_s": build_s, "sparse_s": sparse_s, "V_empty": float(V[0])}
    if dense:
        P = game.transition_matrix()
        value_iteration(P, r, GAMMA)  # warm-up
        dense_s, (Vd, Qd) = _best(lambda: value_iteration(P, r, GAMMA), repeats)
        out.update(dense_s=dense_s, speedup=dense_s / sparse_s,
                   max_abs_diff_V=float(np.abs(V - Vd).max()), max_abs_diff_Q=float(np.abs(Q - Qd).max()))
    return out


def _batch(game: Game, runs: int, seed: int = 0):
    rngs = [np.random.default_rng([seed, i]) for i in range(runs)]
    starts = np.array([1 + g.integers(game.n_states - 1) for g in rngs])
    return starts, draw_uniforms(rngs, STEPS)


def bench_q_learning(slots: int, runs: int, dense: bool, repeats: int) -> dict:
    game = Game(slots=slots)
    model, r = game.sparse_model(), game.reward_vector()
    starts, U = _batch(game, runs)
    config = QLearningConfig(steps=STEPS)
    Q0 = np.zeros((game.n_states, game.n_actions))
    times, run = _timed(lambda: q_learning(model, r, Q0, starts, U, config, goal_state=0), repeats)
    sparse_s = min(times)
    # the sampler alone on the run's own (a, x, u): its share of the time
    sampler_s, _ = _best(lambda: [model.sample_next_states(run.actions[:, t], run.states[:, t], U[:, t, 3])
                                  for t in range(STEPS)], repeats)
    out = {"states": game.n_states, "runs": runs, "steps": STEPS, "sparse_s": sparse_s,
           "sparse_first_s": times[0],  # with the first touch of Q[run, x, a] and its counts
           "sparse_steps_per_s": runs * STEPS / sparse_s, "sparse_sampler_s": sampler_s,
           "Q_MB": runs * game.n_states * game.n_actions * 8 / 1e6,
           "mean_goal_visits": float(run.goal_visits.mean())}
    if dense:
        P = game.transition_matrix()
        dense_s, dense_run = _best(lambda: q_learning(P, r, Q0, starts, U, config, goal_state=0), repeats)
        fields = ("states", "actions", "rewards", "Q")
        same = all(np.array_equal(getattr(run, f), getattr(dense_run, f)) for f in fields)
        out.update(dense_s=dense_s, dense_steps_per_s=runs * STEPS / dense_s,
                   sparse_over_dense=dense_s / sparse_s, same_runs=bool(same))
    return out


def run(quick: bool = False) -> dict:
    """Value iteration at N = 4, 5 (dense and sparse) and 6 (sparse); Q-learning at N = 4
    (dense and sparse) and 6 (sparse).  Seconds are best of 3 (1 with ``quick``)."""
    import scipy.sparse.linalg  # noqa: F401  (its import is no part of a timing)

    repeats = 1 if quick else 3
    runs = 200 if quick else 1000
    vi = {f"N{n}": bench_value_iteration(n, dense=n <= 5, repeats=repeats) for n in (4, 5, 6)}
    ql = {"N4": bench_q_learning(4, runs, dense=True, repeats=repeats),
          "N6": bench_q_learning(6, runs, dense=False, repeats=repeats)}
    return {
        "value_iteration": vi,
        "q_learning": ql,
        "vi_target_s": VI_TARGET_S,
        "vi_meets_target": vi["N6"]["sparse_s"] < VI_TARGET_S,
        "same_answers": bool(all(v.get("max_abs_diff_V", 0.0) <= 1e-9 for v in vi.values())
                             and ql["N4"]["same_runs"]),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat, 200 Q-learning runs")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args()
    report = run(quick=args.quick)
    for name, v in report["value_iteration"].items():
        line = f"value iteration {name} ({v['states']} states): sparse {v['sparse_s'] * 1e3:.1f} ms"
        if "dense_s" in v:
            line += (f", dense {v['dense_s'] * 1e3:.1f} ms (x{v['speedup']:.1f}), "
                     f"max |V - V_dense| {v['max_abs_diff_V']:.1e}")
        print(line + f"; model build {v['sparse_build_s'] * 1e3:.1f} ms")
    for name, q in report["q_learning"].items():
        line = (f"Q-learning {name} ({q['runs']} runs x {q['steps']} steps): sparse {q['sparse_s']:.2f} s "
                f"({q['sparse_steps_per_s']:.0f} steps/s, sampler {q['sparse_sampler_s']:.2f} s, "
                f"first run {q['sparse_first_s']:.2f} s, Q {q['Q_MB']:.0f} MB)")
        if "dense_s" in q:
            line += f", dense {q['dense_s']:.2f} s (x{q['sparse_over_dense']:.2f}), same runs: {q['same_runs']}"
        print(line)
    print(f"N = 6 value iteration under {report['vi_target_s']} s: {report['vi_meets_target']}; "
          f"same answers: {report['same_answers']}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2, default=float))


if __name__ == "__main__":
    main()
