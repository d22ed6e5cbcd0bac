"""``lor-sim reproduce``: the paper's Tables 1-3 and Figures 3-6, beside its numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lor_sim.experiments.reports.figures import write_figures
from lor_sim.experiments.tables.table1 import PAPER_TABLE1, KnownTaskResults, run_known_task, unseen_rule_effect
from lor_sim.lor.methods import non_optimal_states, policy_dict
from lor_sim.game.labels import ACTIONS, STATES, action_index
from lor_sim.game.rules import transition_matrix
from lor_sim.io import atomic_write_text
from lor_sim.lor.experts import record_demonstration, true_optimal_actions
from lor_sim.lor.registry import KNOWN_TASK_METHODS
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
    for method in KNOWN_TASK_METHODS:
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
    mask = true_optimal_actions(GAMMA)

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
    from lor_sim.lor.methods import BIRL_DEFAULTS, learn_birl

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


def differences(data1: dict, data2: dict, data3: dict, rules: dict | None = None) -> str:
    """The differences from the paper, found in the numbers and explained."""
    lines = ["### Where our numbers differ from the paper's, and why we think so", ""]
    rows, ceiling = data1["rows"], data1["ceiling"]
    pure_hi = rows["pure-rl"]["optimal"]["ci95"][1]
    above = [m for m in KNOWN_TASK_METHODS[1:] if rows[m]["optimal"]["ci95"][0] > pure_hi]
    over = [f"{m}/{e}" for m in KNOWN_TASK_METHODS for e in ("optimal", "suboptimal") if rows[m][e]["mean"] > ceiling]
    lines.append(
        f"* **Table 1 shape.** With an optimal demonstration {len(above)} of 4 methods are clearly above pure RL "
        f"(95% intervals apart){'' if len(above) == 4 else ' (not: ' + ', '.join(sorted(set(KNOWN_TASK_METHODS[1:]) - set(above))) + ')'}; "
        f"{'none' if not over else ', '.join(over)} above the ceiling of {100 * ceiling:.1f} % "
        "(the long-run goal share of the optimal policy, which the paper does not report)."
    )
    far = []
    for m in KNOWN_TASK_METHODS:
        for e in ("optimal", "suboptimal"):
            lo, hi = rows[m][e]["ci95"]
            paper = PAPER_TABLE1[m][e]
            if not lo <= paper <= hi:
                far.append((m, e, rows[m][e]["mean"] - paper))
    if far:
        cells = "; ".join(f"{m} {e} {100 * d:+.1f} points" for m, e, d in far)
        lines.append(
            f"* **Table 1 cells outside our intervals:** {cells}.  The paper gives neither gamma, the exploration "
            "schedule, the step sizes nor the demonstration length (ours are stated under the table), and it "
            "reports no spread, so points of difference are expected.  Pure RL is one set of runs for both "
            "columns here (it sees no demonstration), whereas the paper's two pure-RL numbers differ by chance."
        )
    if rows["4.1.2"]["optimal"]["mean"] < min(rows[m]["optimal"]["mean"] for m in ("4.1.1", "4.1.3", "4.1.4")):
        lines.append(
            "* **Method 4.1.2 is the weakest method here.**  `Q0 = 1` on demonstrated pairs is a small hint next "
            "to values of 30-40: the first -1 reward on a greedy pair wipes it out, while 4.1.1, 4.1.3 and 4.1.4 "
            "start from value estimates of the right scale."
        )
    if rules is not None:
        lines.append(
            "* **Method 4.1.3 depends on a choice the paper leaves open**, the model of pairs never demonstrated "
            f"(optimal demonstration, same runs): 'terminal' (value = immediate reward, ours) {100 * rules['terminal']:.1f} %, "
            f"'uniform' {100 * rules['uniform']:.1f} %, 'self-loop' {100 * rules['self-loop']:.1f} %, pure RL "
            f"{100 * rules['pure-rl']:.1f} %.  A self-loop makes the untried actions at the empty table a phantom "
            "+10 loop that inflates every value."
        )
    mask = true_optimal_actions(GAMMA)
    for name, data, paper in (("Table 2", data2, PAPER_TABLE2), ("Table 3", data3, PAPER_TABLE3)):
        for column, paper_actions in paper.items():
            ours = [data[column][label] for label in STATES]
            n_ours = sum(not mask[x, action_index(a)] for x, a in enumerate(ours))
            n_paper = sum(not mask[x, action_index(a)] for x, a in enumerate(paper_actions))
            ties = [STATES[x] for x, (a, b) in enumerate(zip(ours, paper_actions))
                    if a != b and mask[x, action_index(a)] and mask[x, action_index(b)]]
            text = f"* **{name}, {column}:** {n_ours} non-optimal states here, {n_paper} in the paper"
            if ties:
                text += f"; cells {', '.join(ties)} differ only between equally optimal actions (our ties go to the lowest action index)"
            if n_ours < n_paper and column == "suboptimal":
                text += (". Our suboptimal expert errs at random (30 % of its actions, uniformly among the others) over "
                         "a demonstration long enough to show every state many times, so in every state the "
                         "demonstrated majority is the optimal action and the most likely reward is the true task's; "
                         "a demonstrator who errs consistently would be imitated, which is what true imitation does")
            if n_ours < n_paper and column == "no-model":
                text += (". With a demonstration that visits every state the estimated model holds every transition "
                         "the optimal policy uses, and unseen pairs are 'terminal' (value = immediate reward), so the "
                         "demonstrated actions stay the most likely")
            if n_ours > n_paper:
                text += ". States the demonstration never visited are unconstrained by the likelihood"
            lines.append(text + ".")
    return "\n".join(lines) + "\n"


def report_all(out_dir: Path, seeds: int = 1000, seed: int = 0, steps: int = 200,
               progress: bool = True) -> tuple[Path, dict]:
    """Tables 1-3, Figures 3-6, the taxonomy, an alpha sweep and Table 4 (the behaviour classes
    told apart, :func:`lor_sim.experiments.tables.table4.compare`) in ``out_dir/report.md`` (and
    their data in ``report.json``); returns the report's path and the data."""
    from tqdm import tqdm

    from lor_sim.experiments.tables.table4 import compare
    from lor_sim.lor.methods import sweep_alpha
    from lor_sim.io import atomic_write_json
    from lor_sim.lor.registry import taxonomy_json, taxonomy_markdown

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=6, desc="reproduce all", unit="part", disable=not progress)
    results = run_known_task(seeds=seeds, seed=seed, steps=steps)
    data1, md1 = table1(results=results)
    bar.update()
    paths = figures(out_dir, results=results)
    bar.update()
    data2, md2 = table2(seed=seed)
    bar.update()
    data3, md3 = table3(seed=seed)
    bar.update()
    sweep_demo = table_demonstration("optimal", seed, "transitions")
    data_sweep, md_sweep = sweep_alpha(sweep_demo, [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0], seed=seed)
    bar.update()
    data4 = compare(seed=seed, progress=False)
    bar.update()
    bar.close()
    figure_md = "\n".join(f"![{p.stem}]({p.name})" for p in paths)
    sections = [
        "# lor_sim: the paper's experiments, reproduced (symbolic world)",
        md1,
        "## Figures 3-6: total reward during learning, optimal demonstration\n\n" + figure_md,
        md2,
        md3,
        "## Imitation metric (§4.4): the confidence parameter alpha\n\n" + md_sweep,
        "## Taxonomy (§4.3, §6)\n\n" + taxonomy_markdown(),
        "## Table 4 (beyond the paper): emulation and imitation told apart\n\n" + data4["markdown"],
        differences(data1, data2, data3, unseen_rule_effect(seeds=seeds, seed=seed, steps=steps)),
    ]
    data = {"table1": data1, "table2": data2, "table3": data3, "sweep_alpha": data_sweep,
            "methods": taxonomy_json(), "table4": data4, "figures": [str(p) for p in paths]}
    atomic_write_json(out_dir / "report.json", data)
    return write_report(out_dir, sections), data
