"""Benchmark: PolicyWalk (Method 4.2.2) on the recycling game, at the paper's size and larger.

Times 10,000 PolicyWalk steps on the 16-state game with the default (warm-started) path of
:func:`lor_sim.mdp.birl.policy_walk` (the incremental walk), and in the same run the same
chain (same seed) re-solving the MDP from scratch by policy iteration at every step
(``warm_start=False``), scaled to the same number of steps when run shorter.  The target
is under 2 s on one core.  Also in the same run: the same chain length over a state-action
reward ``r(x, a)`` (Method 4.2.2 at §6's action level, 96 coordinates instead of 16), as
steps/s and as a ratio to the state reward's.

Then the game at 2, 3, 4 and 5 slots (16, 64, 256 and 1,024 states; 6 to 15 actions): a
demonstration of 2,000 pairs from the optimal policy (one run from a start drawn uniformly
over the non-empty states, following the game's ``P``), alpha = 1, a chain of 2,000 steps
from the zero reward, timed as whole calls of ``policy_walk`` (set-up included, best of a
few; the incremental walk, the default at every size), against the cached-operator walk
(:func:`tests.mdp.reference_walk.reference_policy_walk`, a dense ``L_pi`` per policy) on the
same seed in the same run: over the same 2,000 steps at 2 and 3 slots, over the first
:data:`OLD_STEPS_AT_4` steps only at 4 slots (it runs at a few steps a second there, and the
first steps of a chain from the zero reward are its busiest), and not at all at 5 slots (it
would take hours).  The ratios new / old and the check that both walked the same chain are
printed.  Targets: 10,000 steps/s at 4 slots, 2,000 at 5, the two-slot speed not below the cached-operator walk's.

    python scripts/bench_birl.py [--quick]
"""

from __future__ import annotations

import os

# One core: the figures are for one core, and the small algebra gains nothing from BLAS threads.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the test tree's reference walk

from lor_sim.game import Game, reward_vector, transition_matrix  # noqa: E402
from lor_sim.mdp import greedy_policy, optimal_actions, value_iteration  # noqa: E402
from lor_sim.mdp.birl import policy_walk  # noqa: E402
from tests.mdp.reference_walk import optimal_demonstration, reference_policy_walk  # noqa: E402

GAMMA = 0.9
ALPHA = 1.0
N_STEPS = 10_000
SEED = 0
SCALING_SLOTS = (2, 3, 4, 5)
SCALING_STEPS = 2_000
DEMO_PAIRS = 2_000
OLD_STEPS_AT_4 = 40
TARGETS = {4: 10_000.0, 5: 2_000.0}
"""Steps/s the incremental walk must reach (one core) at 4 and 5 slots."""


def _timed_walk(P, states, actions, n_steps, warm_start, repeats, reward="state", walk=policy_walk, **incremental):
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = walk(
            P, states, actions, GAMMA, ALPHA, np.random.default_rng(SEED),
            n_steps=n_steps, warm_start=warm_start, reward=reward, **incremental,
        )
        best = min(best, time.perf_counter() - start)
    return best, result


def scaling_row(slots: int, quick: bool) -> dict:
    """PolicyWalk at ``slots`` slots, new against old, as described in the module docstring."""
    game = Game(slots=slots)
    P, r = game.transition_matrix(), game.reward_vector()
    states, actions = optimal_demonstration(
        P, r, GAMMA, DEMO_PAIRS, np.array(game.non_empty_states), np.random.default_rng(SEED)
    )
    repeats = 1 if quick else (5 if slots < 5 else 3)  # best of: this one core is shared
    seconds, new = _timed_walk(P, states, actions, SCALING_STEPS, True, repeats, incremental=True)
    old_steps = {2: SCALING_STEPS, 3: SCALING_STEPS if not quick else 500,
                 4: OLD_STEPS_AT_4 if not quick else 10}.get(slots, 0)
    row = {
        "slots": slots, "states": game.n_states, "actions": game.n_actions, "steps": SCALING_STEPS,
        "demonstration_pairs": DEMO_PAIRS, "visited_states": int(np.unique(states).size),
        "seconds": seconds, "steps_per_s": SCALING_STEPS / seconds,
        "policy_iterations": new.n_policy_iterations, "acceptance_rate": new.acceptance_rate,
        "old_steps": old_steps, "old_seconds": None, "old_steps_per_s": None, "ratio": None, "same_chain": None,
    }
    if old_steps:
        old_seconds, old = _timed_walk(P, states, actions, old_steps, True, 1, walk=reference_policy_walk)
        row.update(old_seconds=old_seconds, old_steps_per_s=old_steps / old_seconds,
                   ratio=(SCALING_STEPS / seconds) / (old_steps / old_seconds),
                   same_chain=bool(np.array_equal(new.chain[:old_steps], old.chain)))
    if slots in TARGETS:
        row.update(target_steps_per_s=TARGETS[slots], meets_target=row["steps_per_s"] >= TARGETS[slots])
    if slots == 2 and row["old_steps_per_s"] is not None:
        row.update(meets_target=row["steps_per_s"] >= row["old_steps_per_s"])
    return row


def run(quick: bool = False) -> dict:
    """Time PolicyWalk on the game from an optimal demonstration (one pair per state), and at size.

    Returns seconds for ``N_STEPS`` warm-started steps (best of a few repeats), the
    re-solve-every-step time scaled to ``N_STEPS`` (run for fewer steps when
    ``quick``), their ratio, checks that both paths walked the same chain, and under
    ``scaling`` one row per game size (:func:`scaling_row`).
    """
    P = transition_matrix()
    _, Q = value_iteration(P, reward_vector(), GAMMA)
    states = np.arange(P.shape[1])
    actions = greedy_policy(Q)
    resolve_steps = 1_000 if quick else N_STEPS

    seconds, fast = _timed_walk(P, states, actions, N_STEPS, True, 1 if quick else 3)
    resolve_seconds, slow = _timed_walk(P, states, actions, resolve_steps, False, 1)
    resolve_scaled = resolve_seconds * N_STEPS / resolve_steps
    same_chain = bool(np.array_equal(fast.chain[:resolve_steps], slow.chain))
    sa_seconds, sa = _timed_walk(P, states, actions, N_STEPS, True, 1 if quick else 3, reward="state-action")
    scaling = [scaling_row(slots, quick) for slots in SCALING_SLOTS]
    return {
        "policywalk_steps": N_STEPS,
        "seconds": seconds,
        "steps_per_s": N_STEPS / seconds,
        "policy_iterations": fast.n_policy_iterations,
        "acceptance_rate": fast.acceptance_rate,
        "resolve_steps": resolve_steps,
        "resolve_seconds": resolve_scaled,
        "speedup_vs_resolve": resolve_scaled / seconds,
        "same_chain": same_chain,
        "state_action_seconds": sa_seconds,
        "state_action_steps_per_s": N_STEPS / sa_seconds,
        "state_action_ratio": seconds / sa_seconds,
        "state_action_policy_iterations": sa.n_policy_iterations,
        "state_action_optimal_states": int(optimal_actions(Q)[states, sa.map_policy].sum()),
        "optimal_states": int(optimal_actions(Q)[states, fast.map_policy].sum()),
        "target_seconds": 2.0,
        "meets_target": seconds < 2.0,
        "scaling": scaling,
        "meets_scaling_targets": all(row.get("meets_target", True) for row in scaling),
    }


def _scaling_lines(rows: list[dict]) -> list[str]:
    lines = [
        f"PolicyWalk at size: {DEMO_PAIRS} demonstrated pairs of the optimal policy, alpha {ALPHA:g}, "
        f"{SCALING_STEPS} steps from r = 0, whole calls on one core; old = the cached-operator walk",
        "  slots  states  actions |  new steps/s | old steps/s (steps timed) |   new/old | same chain | target",
    ]
    for row in rows:
        if row["old_steps"]:
            old = f"{row['old_steps_per_s']:11.1f} ({row['old_steps']:5d})"
            ratio, same = f"x{row['ratio']:8.1f}", str(row["same_chain"])
        else:
            old, ratio, same = f"{'skipped (hours)':>25s}", f"{'-':>9s}", "-"
        target = ("" if "meets_target" not in row else
                  f">= {row.get('target_steps_per_s', row['old_steps_per_s']):.0f}: "
                  f"{'met' if row['meets_target'] else 'MISSED'}")
        lines.append(f"  {row['slots']:5d}  {row['states']:6d}  {row['actions']:7d} | {row['steps_per_s']:12.0f} | "
                     f"{old} | {ratio} | {same:>10s} | {target}")
    at_4 = [row["old_steps"] for row in rows if row["slots"] == 4]
    lines.append(f"  (old at 4 slots timed over the first {at_4[0] if at_4 else OLD_STEPS_AT_4} steps only, the "
                 "busiest of the chain; not run at 5 slots)")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="re-solve for 1,000 steps only; old walk shorter")
    report = run(quick=parser.parse_args().quick)
    print(
        f"PolicyWalk, 16-state game: {report['policywalk_steps']} steps in "
        f"{report['seconds']:.3f} s ({report['steps_per_s']:.0f} steps/s, "
        f"{report['policy_iterations']} policy-iteration re-runs, "
        f"acceptance {report['acceptance_rate']:.2f}); target < {report['target_seconds']} s: "
        f"{'met' if report['meets_target'] else 'MISSED'}"
    )
    print(
        f"re-solving from scratch every step: {report['resolve_seconds']:.3f} s per "
        f"{report['policywalk_steps']} steps (measured over {report['resolve_steps']}); "
        f"speed-up x{report['speedup_vs_resolve']:.1f}; same chain: {report['same_chain']}"
    )
    print(f"learnt policy optimal in {report['optimal_states']} of 16 states")
    print(
        f"state-action reward r(x, a): {report['state_action_steps_per_s']:.0f} steps/s, "
        f"x{report['state_action_ratio']:.2f} the state reward's; optimal in "
        f"{report['state_action_optimal_states']} of 16 states"
    )
    print("\n".join(_scaling_lines(report["scaling"])))


if __name__ == "__main__":
    main()
