"""§4.4's confidence parameter alpha, measured (``lor-sim sweep-alpha``): Method 4.2.2 over alpha."""

from __future__ import annotations

import numpy as np

from lor_sim.lor.demonstration import Demonstration
from lor_sim.lor.methods import expected_goal_fraction, non_optimal_states, policy_dict, run_birl
from lor_sim.lor.unknown_task import policy_agreement


def sweep_alpha(
    demo: Demonstration,
    alphas: list[float],
    seed: int = 0,
    model: str = "known",
    n_steps: int | None = None,
    gamma: float | None = None,
    q_steps: int = 200,
    chains: int = 3,
):
    """§4.4's confidence parameter, measured: for each alpha, how close the learnt policy
    stays to the demonstration and how it scores on the true task.

    For each alpha, ``chains`` PolicyWalk chains (seeds ``seed .. seed + chains - 1``)
    are run; reported are their means (and the range over chains) of: the share of
    demonstrated pairs ``(x_i, a_i)`` the MAP policy reproduces, the log-likelihood of
    the demonstration under the MAP reward, the number of states where the policy is
    not optimal for the true task, and the expected share of ``q_steps`` steps spent at
    a goal state following it (:func:`expected_goal_fraction`).  The closing
    ``finding`` compares the lowest and the highest alpha from these numbers.  The task is the
    demonstration's (``gamma`` defaults to its).
    """
    gamma = demo.task.gamma if gamma is None else gamma
    if chains < 1:
        raise ValueError(f"chains must be a positive integer, got {chains!r}")
    if not alphas:
        raise ValueError("give at least one alpha")
    rows = []
    for alpha in alphas:
        runs = []
        for chain in range(chains):
            result = run_birl(demo, seed + chain, alpha, model, n_steps, gamma)
            matched, total = policy_agreement(result.map_policy, demo.x, demo.a)
            runs.append(
                {
                    "seed": seed + chain,
                    "demonstrated_actions_reproduced": matched,
                    "agreement": matched / total,
                    "log_likelihood": float(result.map_log_likelihood),
                    "non_optimal_states": non_optimal_states(result.map_policy, gamma, demo.task),
                    "goal_fraction": expected_goal_fraction(result.map_policy, q_steps, demo.task),
                    "acceptance_rate": float(result.acceptance_rate),
                    "policy": policy_dict(result.map_policy, demo.task),
                }
            )
        agreement = [r["agreement"] for r in runs]
        rows.append(
            {
                "alpha": float(alpha),
                "demonstrated_pairs": len(demo),
                "agreement": float(np.mean(agreement)),
                "agreement_range": [float(min(agreement)), float(max(agreement))],
                "log_likelihood": float(np.mean([r["log_likelihood"] for r in runs])),
                "non_optimal_states": float(np.mean([len(r["non_optimal_states"]) for r in runs])),
                "goal_fraction": float(np.mean([r["goal_fraction"] for r in runs])),
                "acceptance_rate": float(np.mean([r["acceptance_rate"] for r in runs])),
                "runs": runs,
            }
        )
    low, high = rows[int(np.argmin(alphas))], rows[int(np.argmax(alphas))]
    if low["agreement"] < high["agreement"]:
        finding = (f"the lowest confidence (alpha = {low['alpha']:g}) reproduces {100 * low['agreement']:.0f}% "
                   f"of the demonstrated actions, the highest (alpha = {high['alpha']:g}) "
                   f"{100 * high['agreement']:.0f}%: low confidence leaves the demonstration, as §4.4 says")
    else:
        finding = (f"here the lowest confidence (alpha = {low['alpha']:g}, {100 * low['agreement']:.0f}%) "
                   f"does not reproduce fewer demonstrated actions than the highest (alpha = {high['alpha']:g}, "
                   f"{100 * high['agreement']:.0f}%): §4.4's effect does not show on this demonstration")
    data = {
        "demo": {"kind": demo.kind, "expert": demo.expert, "steps": len(demo),
                 "states_visited": int(len(set(demo.x.tolist())))},
        "model": model, "seed": seed, "chains": chains, "rows": rows, "finding": finding,
    }
    return data
