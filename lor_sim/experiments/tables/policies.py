"""Tables 2 and 3: the policies Methods 4.2.1 and 4.2.2 learn from the table demonstrations.

Each table's data holds, per column, the learnt policy as ``{state label: action}``, the
states where it is not optimal for the true task and the paper's column
(:mod:`lor_sim.experiments.core.paper`); :mod:`lor_sim.experiments.reports.paper` writes
them as Markdown.
"""

from __future__ import annotations

import numpy as np

from lor_sim.experiments.core.paper import PAPER_TABLE2, PAPER_TABLE3, TABLE_DEMO_SEED, TABLE_DEMO_STEPS
from lor_sim.game.labels import STATES, action_index
from lor_sim.game.rules import GAMMA, transition_matrix
from lor_sim.lor.experts import record_demonstration
from lor_sim.lor.methods import BIRL_DEFAULTS, learn_birl, non_optimal_states, policy_dict
from lor_sim.lor.unknown_task import learn_goal_state

TABLE3_COLUMNS = {"optimal": ("optimal", "known"), "suboptimal": ("suboptimal", "known"),
                  "no-model": ("optimal", "estimated")}
"""Table 3's columns: the demonstrator and Method 4.2.2's model."""


def table_demonstration(expert: str, seed: int, kind: str):
    """The demonstration behind Tables 2 and 3 of ``expert`` (``--seed`` ``seed``)."""
    return record_demonstration(expert, kind, seed + TABLE_DEMO_SEED[expert], TABLE_DEMO_STEPS)


def table2(seed: int = 0) -> dict:
    """Method 4.2.1 (value iteration, known model) from an optimal and a suboptimal demonstration."""
    P = transition_matrix()
    data = {}
    for expert in ("optimal", "suboptimal"):
        task = learn_goal_state(table_demonstration(expert, seed, "states"), P, GAMMA)
        data[expert] = policy_dict(task.policy)
    data["non_optimal"] = {e: non_optimal_states(np.array([action_index(data[e][s]) for s in STATES]), GAMMA)
                           for e in ("optimal", "suboptimal")}
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE2.items()}
    data["solver"] = "value-iteration"
    return data


def table3(seed: int = 0, alpha: float | None = None, n_steps: int | None = None) -> dict:
    """Method 4.2.2 (Bayesian IRL): optimal and suboptimal demonstrations with the known
    model, and the optimal one with the model estimated from the demonstration."""
    data = {"settings": {**BIRL_DEFAULTS, "demo_steps": TABLE_DEMO_STEPS, "gamma": GAMMA}}
    if alpha is not None:
        data["settings"]["alpha"] = alpha
    coverage = {}
    for column, (expert, model) in TABLE3_COLUMNS.items():
        demo = table_demonstration(expert, seed, "transitions")
        report = learn_birl(demo, seed, alpha=alpha, model=model, n_steps=n_steps)
        data[column] = policy_dict(report.policy)
        data.setdefault("details", {})[column] = {
            k: report.data[k]
            for k in ("log_likelihood", "acceptance_rate", "demonstrated_actions_reproduced", "non_optimal_states", "reward")
        }
        coverage[column] = len({STATES[i] for i in demo.x})
    data["coverage"] = coverage
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE3.items()}
    return data
