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


def table2(seed: int = 0):
    """Method 4.2.1 (value iteration, known model) from an optimal and a suboptimal demonstration."""
    P = transition_matrix()
    ours, data = {}, {}
    for expert in ("optimal", "suboptimal"):
        demo = table_demonstration(expert, seed, "states")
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


TABLE_DEMO_STEPS = 300
"""Expert steps behind the demonstrations of Tables 2 and 3: long enough to visit all
15 non-empty states with high probability (each game starts uniformly; the tables
report the coverage), so every state's action is demonstrated as in the paper."""


def table_demonstration(expert: str, seed: int, kind: str):
    return record_demonstration(expert, kind, seed + TABLE_DEMO_SEED[expert], TABLE_DEMO_STEPS)


def table3(seed: int = 0, alpha: float | None = None, n_steps: int | None = None):
    """Method 4.2.2 (Bayesian IRL): optimal and suboptimal demonstrations with the known
    model, and the optimal one with the model estimated from the demonstration."""
    from lor_sim.experiments.learn import BIRL_DEFAULTS, learn_birl

    columns = {"optimal": ("optimal", "known"), "suboptimal": ("suboptimal", "known"), "no-model": ("optimal", "estimated")}
    ours, data = {}, {"settings": {**BIRL_DEFAULTS, "demo_steps": TABLE_DEMO_STEPS, "gamma": GAMMA}}
    if alpha is not None:
        data["settings"]["alpha"] = alpha
    coverage = {}
    for column, (expert, model) in columns.items():
        demo = table_demonstration(expert, seed, "transitions")
        report = learn_birl(demo, seed, alpha=alpha, model=model, n_steps=n_steps)
        ours[column] = [ACTIONS[a] for a in report.policy]
        data[column] = policy_dict(report.policy)
        data.setdefault("details", {})[column] = {
            k: report.data[k]
            for k in ("log_likelihood", "acceptance_rate", "demonstrated_actions_reproduced", "non_optimal_states", "reward")
        }
        coverage[column] = sorted({STATES[i] for i in demo.x})
    data["coverage"] = {c: len(v) for c, v in coverage.items()}
    data["paper"] = {c: dict(zip(STATES, v)) for c, v in PAPER_TABLE3.items()}
    markdown = policy_table_markdown(
        f"Table 3: policies learnt with Method 4.2.2 (Bayesian IRL, MAP reward, alpha = "
        f"{data['settings']['alpha']:g}, {data['settings']['n_steps']} PolicyWalk steps).",
        ours,
        PAPER_TABLE3,
    )
    markdown += "\n\nStates visited by each demonstration: " + ", ".join(
        f"{c} {n}/16" for c, n in data["coverage"].items()
    )
    return data, markdown


DIFFERENCES = """\
### Where our numbers differ from the paper's, and why we think so

* **Table 1.** The paper gives neither gamma, the exploration schedule, the step sizes nor the
  demonstration length; ours are stated under the table.  The shape is the paper's: every method
  with an optimal demonstration is clearly above pure RL and none exceeds the ceiling (the long-run
  goal share of the optimal policy, 15/34 = 44.1 %, which the paper does not report).  Method 4.1.2
  stays a little below the other methods because ``Q0 = 1`` on demonstrated pairs is a weak hint
  next to value estimates of 30-40: the first -1 reward on a greedy pair wipes it out.  Pure RL is
  one run set for both columns here (it sees no demonstration), whereas the paper's two pure-RL
  numbers come from separate runs.  Method 4.1.3 depends on the rule for pairs the demonstration
  never shows: with a self-loop rule the untried actions at the empty table form a phantom +10 loop
  and 4.1.3 falls below pure RL; we use the "terminal" rule (value = immediate reward) and say so.
* **Table 2.** Both columns are optimal in every state, as in the paper.  Where several actions
  are optimal ((B, B), (c, c), (b, c)) our tie-break picks the lowest action index, so a few cells
  differ from the paper's choice without either being wrong.
* **Table 3.** The optimal column is optimal everywhere, as in the paper.  Our suboptimal column is
  optimal too, unlike the paper's 12 non-optimal states: our suboptimal expert errs at random (30 %
  of its actions, uniformly among the others) over a demonstration long enough to show every state
  many times, so the demonstrated majority in each state is still the optimal action and the most
  likely reward is the true task's.  A demonstrator who errs *consistently* in a state would be
  imitated -- that is what true imitation means -- and the alpha sweep shows how the confidence
  moves the learner towards or away from the demonstration.  The paper's "No Model" column has 9
  non-optimal states; with the model estimated from a demonstration that covers every state ours
  has none.
"""


def report_all(out_dir: Path, seeds: int = 1000, seed: int = 0, steps: int = 200, progress: bool = True) -> Path:
    """Tables 1-3, Figures 3-6, the taxonomy and an alpha sweep in ``out_dir/report.md``."""
    from tqdm import tqdm

    from lor_sim.experiments.learn import sweep_alpha
    from lor_sim.io import atomic_write_json
    from lor_sim.lor.taxonomy import taxonomy_json, taxonomy_markdown

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=5, desc="reproduce all", unit="part", disable=not progress)
    results = run_known_task(seeds=seeds, seed=seed, steps=steps)
    data1, md1 = table1(results=results)
    bar.update()
    paths = figures(out_dir, results=results)
    bar.update()
    data2, md2 = table2(seed=seed)
    bar.update()
    data3, md3 = table3(seed=seed)
    bar.update()
    sweep_demo = record_demonstration("optimal", "transitions", seed + TABLE_DEMO_SEED["optimal"], 60)
    data_sweep, md_sweep = sweep_alpha(sweep_demo, [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0], seed=seed)
    bar.update()
    bar.close()
    figure_md = "\n".join(f"![{p.stem}]({p.name})" for p in paths)
    sections = [
        "# lor_sim: the paper's experiments, reproduced (symbolic world)",
        md1,
        "## Figures 3-6: total reward during learning, optimal demonstration\n\n" + figure_md,
        md2,
        md3,
        "## Imitation metric (§4.4): the confidence parameter alpha\n\n" + md_sweep
        + "\n\nA low confidence gives a policy further from the demonstration (the paper's claim, measured).",
        "## Taxonomy (§4.3, §6)\n\n" + taxonomy_markdown(),
        DIFFERENCES,
    ]
    atomic_write_json(
        out_dir / "report.json",
        {"table1": data1, "table2": data2, "table3": data3, "sweep_alpha": data_sweep, "methods": taxonomy_json()},
    )
    return write_report(out_dir, sections)
