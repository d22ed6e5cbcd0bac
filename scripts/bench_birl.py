"""Benchmark: PolicyWalk (Method 4.2.2) on the 16-state recycling game.

Times 10,000 PolicyWalk steps with the warm-started, cached-operator path of
:func:`lor_sim.mdp.birl.policy_walk`, and in the same run the same chain (same seed)
re-solving the MDP from scratch by policy iteration at every step
(``warm_start=False``), scaled to the same number of steps when run shorter.  The
target is under 2 s on one core.  Also in the same run: the same chain length over a
state-action reward ``r(x, a)`` (Method 4.2.2 at §6's action level, 96 coordinates
instead of 16), as steps/s and as a ratio to the state reward's.

    python scripts/bench_birl.py [--quick]
"""

from __future__ import annotations

import os

# One core: the 16 x 16 algebra gains nothing from BLAS threads.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from lor_sim.game import reward_vector, transition_matrix  # noqa: E402
from lor_sim.mdp import greedy_policy, optimal_actions, value_iteration  # noqa: E402
from lor_sim.mdp.birl import policy_walk  # noqa: E402

GAMMA = 0.9
ALPHA = 1.0
N_STEPS = 10_000
SEED = 0


def _timed_walk(P, states, actions, n_steps, warm_start, repeats, reward="state"):
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = policy_walk(
            P, states, actions, GAMMA, ALPHA, np.random.default_rng(SEED),
            n_steps=n_steps, warm_start=warm_start, reward=reward,
        )
        best = min(best, time.perf_counter() - start)
    return best, result


def run(quick: bool = False) -> dict:
    """Time PolicyWalk on the game from an optimal demonstration (one pair per state).

    Returns seconds for ``N_STEPS`` warm-started steps (best of a few repeats), the
    re-solve-every-step time scaled to ``N_STEPS`` (run for fewer steps when
    ``quick``), their ratio, and checks that both paths walked the same chain.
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
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="re-solve for 1,000 steps only")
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


if __name__ == "__main__":
    main()
