"""The paper's Tables 1-3 as Markdown beside its numbers, and where ours differ and why.

Pure: each function takes the data of :mod:`lor_sim.experiments.tables.table1` or
:mod:`lor_sim.experiments.tables.policies` and returns text.
"""

from __future__ import annotations

from lor_sim.experiments.core.paper import PAPER_TABLE1, PAPER_TABLE2, PAPER_TABLE3
from lor_sim.experiments.reports.text import pct
from lor_sim.game.labels import STATES, action_index
from lor_sim.game.rules import GAMMA
from lor_sim.lor.experts import true_optimal_actions
from lor_sim.lor.registry import KNOWN_TASK_METHODS


def table1_markdown(table: dict) -> str:
    if "paper" not in table:
        return task_table1_markdown(table)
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
            cells.append(f"{pct(cell['mean'])} [{100 * lo:.1f}, {100 * hi:.1f}]")
            cells.append(pct(PAPER_TABLE1[method][expert]))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append(f"| ceiling (optimal policy, long run) | {pct(table['ceiling'])} | | {pct(table['ceiling'])} | |")
    s = table["settings"]
    lines += [
        "",
        f"gamma = {s['gamma']}, epsilon {s['epsilon_start']} -> {s['epsilon_end']} (geometric), "
        f"alpha = n^-{s['lr_exponent']}, demonstrations of {s['demo_steps']} expert steps "
        f"(suboptimal: p = {s['suboptimal_prob']}).",
    ]
    return "\n".join(lines)


def task_table1_markdown(table: dict) -> str:
    """Table 1 on a task that is not the paper's game: no paper column; the optimal policy's share
    over the horizon is the reference."""
    lines = [
        f"Table 1 on {table['task']}: % of the {table['steps']} learning steps at a goal state, "
        f"mean [95% CI] over {table['seeds']} runs.",
        "",
        "| | optimal expert | suboptimal expert |",
        "|---|---|---|",
    ]
    for method in KNOWN_TASK_METHODS:
        cells = [f"{pct(table['rows'][method][e]['mean'])} [{100 * table['rows'][method][e]['ci95'][0]:.1f}, "
                 f"{100 * table['rows'][method][e]['ci95'][1]:.1f}]" for e in ("optimal", "suboptimal")]
        lines.append(f"| {'Pure RL' if method == 'pure-rl' else 'Method ' + method} | " + " | ".join(cells) + " |")
    lines.append(f"| optimal policy over the {table['steps']} steps | {pct(table['optimal_share'])} | "
                 f"{pct(table['optimal_share'])} |")
    lines.append(f"| ceiling (optimal policy, long run) | {pct(table['ceiling'])} | {pct(table['ceiling'])} |")
    s = table["settings"]
    lines += ["", f"gamma = {s['gamma']}, epsilon {s['epsilon_start']} -> {s['epsilon_end']} (geometric), "
                  f"alpha = n^-{s['lr_exponent']}, demonstrations of {s['demo_steps']} expert steps "
                  f"(suboptimal: p = {s['suboptimal_prob']})"
                  + (f", starting uniformly over the non-terminal states." if s.get("demo_starts") == "uniform"
                     else ".")]
    return "\n".join(lines)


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


def _columns(data: dict, paper: dict) -> dict[str, list[str]]:
    return {c: [data[c][label] for label in STATES] for c in paper}


def table2_markdown(data: dict) -> str:
    return policy_table_markdown("Table 2: policies learnt with Method 4.2.1 (value iteration, known model).",
                                 _columns(data, PAPER_TABLE2), PAPER_TABLE2)


def table3_markdown(data: dict) -> str:
    markdown = policy_table_markdown(
        f"Table 3: policies learnt with Method 4.2.2 (Bayesian IRL, MAP reward, alpha = "
        f"{data['settings']['alpha']:g}, {data['settings']['n_steps']} PolicyWalk steps).",
        _columns(data, PAPER_TABLE3),
        PAPER_TABLE3,
    )
    return markdown + "\n\nStates visited by each demonstration: " + ", ".join(
        f"{c} {n}/16" for c, n in data["coverage"].items()
    )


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


def alpha_sweep_markdown(data: dict) -> str:
    """The alpha sweep's table (:mod:`lor_sim.experiments.tables.alpha_sweep`) and its finding."""
    rows, demo = data["rows"], data["demo"]
    lines = [
        f"alpha sweep (Method 4.2.2, {data['model']} model, {demo['expert']} demonstration of {demo['steps']} steps "
        f"visiting {demo['states_visited']} states; means over {data['chains']} chains)",
        "",
        "| alpha | demo actions reproduced [range] | log-likelihood | non-optimal states | goal share | acceptance |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        lo, hi = row["agreement_range"]
        lines.append(
            f"| {row['alpha']:g} | {100 * row['agreement']:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}] "
            f"| {row['log_likelihood']:.2f} | {row['non_optimal_states']:.1f} "
            f"| {100 * row['goal_fraction']:.1f}% | {row['acceptance_rate']:.2f} |"
        )
    lines += ["", f"Finding: {data['finding']}."]
    return "\n".join(lines)
