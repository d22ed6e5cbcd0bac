"""``lor-sim reproduce``: the paper's Tables 1-3 and Figures 3-6, beside its numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lor_sim.experiments.figures import write_figures
from lor_sim.experiments.known_task import PAPER_TABLE1, KnownTaskResults, run_known_task
from lor_sim.experiments.learn import non_optimal_states, policy_dict, true_optimal_mask
from lor_sim.game.labels import ACTIONS, STATES, action_index
from lor_sim.game.rules import transition_matrix
from lor_sim.io import atomic_write_text
from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, record_demonstration
from lor_sim.lor.known_task import METHODS
from lor_sim.lor.unknown_task import learn_goal_state

GAMMA = 0.9

PAPER_TABLE2 = {
    "optimal": ["TL", "TR", "GR", "KR", "TL", "TR", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "GR", "KL"],
    "suboptimal": ["TL", "TR", "GR", "KR", "TL", "TL", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "KL", "KL"],
}
PAPER_TABLE3 = {
    "optimal": ["TL", "TR", "GR", "KR", "TL", "TR", "TL", "TL", "GL", "TR", "GR", "GL", "KL", "TR", "GR", "KL"],
    "suboptimal": ["TL", "TL", "TR", "KR", "KL", "GL", "TR", "TR", "TL", "GL", "GR", "KR", "KL", "KL", "TL", "TR"],
    "no-model": ["TL", "TL", "GR", "KR", "TL", "TL", "TL", "TR", "GL", "TL", "TR", "KL", "TR", "KL", "TL", "TR"],
}
"""The paper's Tables 2 and 3, row by row in state order (0, 0) ... (b, b)."""

TABLE_DEMO_SEED = {"optimal": 0, "suboptimal": 1}
"""Seeds of the demonstrations behind Tables 2 and 3 (offset by ``--seed``)."""


def _pct(v: float) -> str:
    return f"{100 * v:.1f} %"


def table1_markdown(table: dict) -> str:
    lines = [
        f"Table 1: % of the {table['steps']} learning steps at the goal (empty table), "
        f"mean [95% CI] over {table['seeds']} runs; paper in the next column.",
        "",
        "| | optimal | paper | suboptimal | paper |",
        "|---|---|---|---|---|",
    ]
    for method in METHODS:
        row = table["rows"][method]
        name = "Pure RL" if method == "pure-rl" else f"Method {method}"
        cells = []
        for expert in ("optimal", "suboptimal"):
            cell = row[expert]
            lo, hi = cell["ci95"]
            cells.append(f"{_pct(cell['mean'])} [{100 * lo:.1f}, {100 * hi:.1f}]")
            cells.append(_pct(PAPER_TABLE1[method][expert]))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append(f"| ceiling (optimal policy, long run) | {_pct(table['ceiling'])} | | {_pct(table['ceiling'])} | |")
    s = table["settings"]
    lines += [
        "",
        f"gamma = {s['gamma']}, epsilon {s['epsilon_start']} -> {s['epsilon_end']} (geometric), "
        f"alpha = n^-{s['lr_exponent']}, demonstrations of {s['demo_steps']} expert steps "
        f"(suboptimal: p = {s['suboptimal_prob']}).",
    ]
    return "\n".join(lines)


def table1(seeds: int = 1000, seed: int = 0, steps: int = 200, results: KnownTaskResults | None = None):
    results = run_known_task(seeds=seeds, seed=seed, steps=steps) if results is None else results
    data = results.table()
    return data, table1_markdown(data)


def figures(out_dir: Path, seeds: int = 1000, seed: int = 0, steps: int = 200, results=None) -> list[Path]:
    results = run_known_task(seeds=seeds, seed=seed, steps=steps) if results is None else results
    return write_figures(results, out_dir)


def policy_table_markdown(title: str, ours: dict[str, list[str]], paper: dict[str, list[str]]) -> str:
    """Rows = states; for each column ours and the paper's, non-optimal actions in bold."""
    mask = true_optimal_mask(GAMMA)

    def cell(x: int, action: str) -> str:
        return action if mask[x, action_index(action)] else f"**{action}**"

    columns = list(ours)
    header = "| state | " + " | ".join(f"{c} | {c} (paper)" for c in columns) + " |"
    lines = [title, "", header, "|---|" + "---|" * (2 * len(columns))]
    for x, label in enumerate(STATES):
        cells = [f"{cell(x, ours[c][x])} | {cell(x, paper[c][x])}" for c in columns]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    counts = []
    for c in columns:
        n_ours = sum(not mask[x, action_index(a)] for x, a in enumerate(ours[c]))
        n_paper = sum(not mask[x, action_index(a)] for x, a in enumerate(paper[c]))
        counts.append(f"{n_ours} | {n_paper}")
    lines.append("| non-optimal | " + " | ".join(counts) + " |")
    lines += ["", "Bold: not optimal for the true task (the paper's bold)."]
    return "\n".join(lines)


def table2(seed: int = 0, demo_steps: int = DEFAULT_DEMO_STEPS):
    """Method 4.2.1 (value iteration, known model) from an optimal and a suboptimal demonstration."""
    P = transition_matrix()
    ours, data = {}, {}
    for expert in ("optimal", "suboptimal"):
        demo = record_demonstration(expert, "states", seed + TABLE_DEMO_SEED[expert], demo_steps)
        task = learn_goal_state(demo, P, GAMMA)
        ours[expert] = [ACTIONS[a] for a in task.policy]
        data[expert] = policy_dict(task.policy)
    data["non_optimal"] = {e: non_optimal_states(np.array([action_index(a) for a in ours[e]]), GAMMA) for e in ours}
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE2.items()}
    data["solver"] = "value-iteration"
    markdown = policy_table_markdown("Table 2: policies learnt with Method 4.2.1 (value iteration, known model).", ours, PAPER_TABLE2)
    return data, markdown


def write_report(out_dir: Path, sections: list[str]) -> Path:
    path = Path(out_dir) / "report.md"
    atomic_write_text(path, "\n\n".join(sections) + "\n")
    return path
