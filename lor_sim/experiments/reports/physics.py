"""The physics reproduction as Markdown and figures: paper, symbolic and physics side by side.

Pure: every function takes the results the physics tables computed
(:mod:`lor_sim.experiments.tables.physics`, :mod:`~lor_sim.experiments.tables.physics_policies`,
:mod:`~lor_sim.experiments.perception.camera_tables`) and returns text or writes figures;
:mod:`lor_sim.experiments.commands.physics` runs the experiments and writes
``report.md`` (:func:`report_markdown`), ``report.json`` and the figures.  The
"differences" section is generated from the numbers: every sentence in it is a comparison
the code made, never a fixed claim.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lor_sim.experiments.core.paper import PAPER_TABLE1, PAPER_TABLE2, PAPER_TABLE3
from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.experiments.reports.figures import FIGURE_OF_METHOD
from lor_sim.experiments.reports.text import ci_text, pct
from lor_sim.game.labels import EMPTY_INDEX, STATES, action_index
from lor_sim.game.rules import GAMMA, NON_EMPTY_STATES, transition_matrix
from lor_sim.io import atomic_path, prepare_folder
from lor_sim.lor.experts import EXPERTS, true_optimal_actions
from lor_sim.lor.registry import KNOWN_TASK_METHODS

PAPER_OF = {"table2": PAPER_TABLE2, "table3": PAPER_TABLE3}


def _cell(c: dict) -> str:
    return ci_text(c, 100, unit=" %")


def _name(method: str) -> str:
    return "Pure RL" if method == "pure-rl" else f"Method {method}"


# ------------------------------------------------------------------ Table 1


def world_text(settings: dict) -> str:
    """``settings`` (a run's ``describe()``) as words: the jitter and the physics."""
    physics = ("each game with its own object masses, frictions, sizes and actuator gains"
               if settings.get("randomize") else "nominal physics")
    return f"objects placed within {1000 * settings['jitter_m']:g} mm of the slot centres, {physics}"


def _agree_cell(a: dict) -> str:
    if a["agree"] is None:
        return "n/a (one run)"
    lo, hi = a["difference_ci95"]
    return (f"{'yes' if a['agree'] else '**no**'} ({100 * a['difference']:+.1f} "
            f"[{100 * lo:+.1f}, {100 * hi:+.1f}])")


def _table1_rows(data: dict, expert: str) -> list[str]:
    direct, rnd = data.get("physics_direct"), data.get("randomized")
    lines = []
    for m in KNOWN_TASK_METHODS:
        row = [_name(m), pct(PAPER_TABLE1[m][expert]), _cell(data["symbolic"]["rows"][m][expert]),
               _cell(data["rows"][m][expert])]
        row += [_cell(direct["rows"][m][expert]), _agree_cell(data["agreement"][m][expert])] if direct else ["", ""]
        if rnd:
            rdirect = rnd.get("physics_direct")
            row += [_cell(rnd["rows"][m][expert]), _cell(rdirect["rows"][m][expert]) if rdirect else ""]
        lines.append("| " + " | ".join(row) + " |")
    ceiling = f"| ceiling (optimal policy, long run) | | {pct(data['symbolic_ceiling'])} | {pct(data['ceiling'])} | | |"
    lines.append(ceiling + (f" {pct(rnd['ceiling'])} | |" if rnd else ""))
    return lines


def table1_markdown(data: dict) -> str:
    """Per expert: paper | symbolic | physics model | physics direct | agreement, and the
    randomised robot's model and direct columns when the report ran them."""
    direct, rnd = data.get("physics_direct"), data.get("randomized")
    s = data["settings"]["physics"]
    lines = [
        f"Table 1 on the robot: % of the {data['steps']} learning steps at the goal (empty table), mean "
        f"[95% CI].  Symbolic: {data['symbolic']['seeds']} runs on the game's model.  Physics model: "
        f"{data['seeds']} runs on the model estimated from {s['rollouts']} physics rollouts per pair, "
        f"demonstrations from a pool of {s['demo_pool']} physics demonstrations per expert.  Physics direct: "
        + (f"{direct['seeds']} runs per cell learning on the robot, every step a primitive." if direct
           else "not run (--physics-seeds 0).") + f"  The robot: {world_text(s)}."]
    if rnd:
        lines[0] += (f"  Randomised model and direct: the same runs on the randomised robot "
                     f"({world_text(rnd['settings'])}), with its own estimated model, demonstrations and "
                     "direct learning.")
    header = "| | paper | symbolic | physics model | physics direct | agree (direct - model [95% CI]) |"
    rule = "|---|---|---|---|---|---|"
    if rnd:
        header, rule = header + " randomised model | randomised direct |", rule + "---|---|"
    for expert in EXPERTS:
        lines += ["", f"**{expert} demonstration**", "", header, rule] + _table1_rows(data, expert)
    for name, run in (("", data), ("randomised ", rnd)):
        if run and run.get("physics_direct"):
            d = run["physics_direct"]
            lines += ["", f"Physics faults during the {name}direct runs: {sum(d['faults'].values())} in "
                          f"{d['seeds'] * (2 * len(KNOWN_TASK_METHODS) - 1) * data['steps']} primitives."]
    for name, run in (("Demonstration pool", data), ("Randomised demonstration pool", rnd)):
        if run:
            lines += ["", f"{name}: " + "; ".join(
                f"{e} {p['size']} demonstrations, {p['mean_length']:.1f} steps on average, {p['faults']} faults"
                for e, p in run["demo_pool"].items()) + "."]
    return "\n".join(lines)


# ------------------------------------------------------------------ Tables 2 and 3


def policy_markdown(name: str, data: dict, symbolic: dict) -> str:
    """States x (paper, symbolic, physics) per column, non-optimal actions in bold and
    counted; then each physics policy on the robot beside the expert."""
    paper = PAPER_OF[name]
    columns = list(paper)
    mask = true_optimal_actions(GAMMA)

    def cell(x: int, action: str) -> str:
        return action if mask[x, action_index(action)] else f"**{action}**"

    def actions(table: dict, c: str) -> list[str]:
        return [table[c][s] for s in STATES]

    title = ("Table 2: Method 4.2.1 (goal-state reward, value iteration on the physics-estimated model)"
             if name == "table2" else
             f"Table 3: Method 4.2.2 (Bayesian IRL, alpha = {data['settings']['alpha']:g}, "
             f"{data['settings']['n_steps']} PolicyWalk steps; optimal/suboptimal with the physics-estimated model, "
             "no-model with the model estimated from the demonstration)")
    header = "| state | " + " | ".join(f"{c}: paper | symbolic | physics" for c in columns) + " |"
    lines = [title + ", from physics demonstrations.", "", header, "|---|" + "---|" * (3 * len(columns))]
    for x, label in enumerate(STATES):
        cells = [f"{cell(x, paper[c][x])} | {cell(x, symbolic[c][label])} | {cell(x, data[c][label])}"
                 for c in columns]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    counts = []
    for c in columns:
        n = [sum(not mask[x, action_index(a)] for x, a in enumerate(acts))
             for acts in (paper[c], actions(symbolic, c), actions(data, c))]
        counts.append(" | ".join(str(v) for v in n))
    lines.append("| non-optimal | " + " | ".join(counts) + " |")
    lines += ["", "Bold: not optimal for the true task (the paper's bold).  Physics demonstrations visit "
              + ", ".join(f"{c} {data['coverage'][c]}/16" for c in columns) + " states."]
    lines += ["", robot_markdown(data["robot"], data["robot"]["expert"]["games"])]
    return "\n".join(lines)


def robot_markdown(robot: dict, games: int) -> str:
    lines = [f"On the robot, {games} games from the same starts per policy (at most the step limit each):", "",
             "| policy | cleared | mean steps per cleared game | steps beyond the expert's (same games) | faults |",
             "|---|---|---|---|---|"]
    for name, s in robot.items():
        steps = "-" if s["mean_steps"] is None else f"{s['mean_steps']:.2f}"
        extra = "-" if s.get("extra_steps") is None else f"{s['extra_steps']:+.2f}"
        lines.append(f"| {name} | {pct(s['success_rate'])} | {steps} | {extra} | {s['faults']} |")
    return "\n".join(lines)


# ------------------------------------------------------------------ the camera


def camera_markdown(table1: dict | None = None, tables: dict | None = None, truth_tables: dict | None = None) -> str:
    """Ground truth and camera side by side: Table 1 (``table1``) and whichever of Tables 2-3
    ``tables`` holds (``truth_tables``: the same tables from the ground truth)."""
    lines = []
    if table1 is not None:
        r = table1["recognition"]
        lines += [f"Table 1 on the physics model from {table1['pool']} demonstrations per expert, filmed at "
                  f"{table1['fps']:g} frames/s and watched ({r['states']['correct']}/{r['states']['n']} states and "
                  f"{r['actions']['correct']}/{r['actions']['n']} actions recognised, {r['dropped_steps']} steps "
                  "left out); ground truth: the same demonstrations as the abstraction reads them.", "",
                  "| | ground truth (optimal) | camera (optimal) | ground truth (suboptimal) | camera (suboptimal) |",
                  "|---|---|---|---|---|"]
        for m in KNOWN_TASK_METHODS:
            cells = []
            for e in EXPERTS:
                for rows in (table1["ground_truth_rows"], table1["rows"]):
                    cells.append(_cell(rows[m][e]))
            lines.append(f"| {_name(m)} | " + " | ".join(cells) + " |")
    if tables is not None:
        r = tables["recognition"]
        lines += ["", f"Tables 2-3 from the two 300-step demonstrations filmed and watched "
                      f"({r['states']['correct']}/{r['states']['n']} states, {r['actions']['correct']}/"
                      f"{r['actions']['n']} actions recognised):", "",
                  "| policy | non-optimal states, ground truth | non-optimal states, camera | cells that differ |",
                  "|---|---|---|---|"]
        for name, columns in (("table2", EXPERTS), ("table3", ("optimal", "suboptimal", "no-model"))):
            if name not in tables:
                continue
            for c in columns:
                truth, cam = truth_tables[name], tables[name]
                differ = sum(truth[c][s] != cam[c][s] for s in STATES)
                lines.append(f"| {name} {c} | {len(truth['non_optimal'][c])} | {len(cam['non_optimal'][c])} | "
                             f"{differ} |")
    return "\n".join(lines)


# ------------------------------------------------------------------ figures


def write_physics_figures(out_dir: Path, symbolic, model, direct=None) -> list[Path]:
    """Figs. 3-6 in each world: per method, panels symbolic | physics model | physics direct
    (each a Table 1 result with ``steps``, ``seeds`` and ``total_reward[(method, expert)]``),
    each the mean total reward (95% band) of the method against pure RL, optimal demonstration."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    prepare_folder(out_dir)
    worlds = [("symbolic", symbolic), ("physics model", model)] + ([("physics direct", direct)] if direct else [])
    paths = []
    for method, number in FIGURE_OF_METHOD.items():
        fig, axes = plt.subplots(1, len(worlds), figsize=(4.2 * len(worlds), 3.8), dpi=100, sharey=True)
        for ax, (world, results) in zip(np.atleast_1d(axes), worlds):
            t = np.arange(1, results.steps + 1)
            for name, colour in (("pure-rl", "tab:gray"), (method, "tab:blue")):
                mean, lo, hi = mean_ci95(results.total_reward[(name, "optimal")], axis=0)
                ax.plot(t, mean, color=colour, label=_name(name), linewidth=1.6)
                ax.fill_between(t, lo, hi, color=colour, alpha=0.25, linewidth=0)
            ax.set_title(f"{world} ({results.seeds} runs)", fontsize=10)
            ax.set_xlabel("learning step")
            ax.grid(alpha=0.3)
        np.atleast_1d(axes)[0].set_ylabel("total reward")
        np.atleast_1d(axes)[0].legend(loc="upper left")
        fig.suptitle(f"Fig. {number}: Method {method}, optimal demonstration", fontsize=11)
        fig.tight_layout()
        path = out_dir / f"figure{number}_method_{method.replace('.', '_')}_physics.png"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png")
        plt.close(fig)
        paths.append(path)
    return paths


# ------------------------------------------------------------------ differences


def _se(cell: dict) -> float:
    lo, hi = cell["ci95"]
    return (hi - lo) / (2 * 1.96)


def _diff(a: dict, b: dict) -> tuple[float, float, float]:
    """``b - a`` and its 95% interval, treating the cells as independent (conservative
    under the common random numbers that make them positively correlated)."""
    d = b["mean"] - a["mean"]
    half = 1.96 * float(np.hypot(_se(a), _se(b)))
    return d, d - half, d + half


def model_differences(P: np.ndarray) -> dict:
    """How the physics-estimated model departs from the game's: largest gap on the 90
    non-empty pairs, and the restart distribution's total-variation distance from uniform."""
    game = transition_matrix()
    rows = list(NON_EMPTY_STATES)
    restart = P[:, EMPTY_INDEX, :].mean(axis=0)
    return {"max_gap_non_empty": float(np.abs(P[:, rows] - game[:, rows]).max()),
            "restart_tv_from_uniform": float(0.5 * np.abs(restart - game[0, EMPTY_INDEX]).sum())}


def table1_differences(data: dict, P: np.ndarray) -> list[str]:
    out = []
    worlds = [("physics model", data["rows"])]
    if data.get("physics_direct"):
        worlds.append(("physics direct", data["physics_direct"]["rows"]))
    for world, rows in worlds:
        for expert in EXPERTS:
            pure = rows["pure-rl"][expert]
            above, flat, below = [], [], []
            for m in KNOWN_TASK_METHODS[1:]:
                d, lo, hi = _diff(pure, rows[m][expert])
                (above if lo > 0 else below if hi < 0 else flat).append(f"{m} ({100 * d:+.1f})")
            text = f"**Table 1, {world}, {expert} demonstration.** "
            text += (f"Above pure RL beyond the 95% interval: {', '.join(above)}. " if above else
                     "No method is above pure RL beyond the 95% interval. ")
            if flat:
                text += f"Within the interval of pure RL: {', '.join(flat)}" + (
                    f" -- {data['physics_direct']['seeds']} runs per cell resolve only gaps of about "
                    f"{100 * 1.96 * np.hypot(_se(pure), _se(pure)):.0f} points. " if world == "physics direct"
                    else ". ")
            if below:
                text += f"Below pure RL: {', '.join(below)}. "
            out.append(text.strip())
    gaps = model_differences(P)
    sym = data["symbolic"]["rows"]
    diffs = [(m, e, *_diff(sym[m][e], data["rows"][m][e])) for m in KNOWN_TASK_METHODS for e in EXPERTS]
    outside = [f"{m}/{e} ({100 * d:+.1f})" for m, e, d, lo, hi in diffs if lo > 0 or hi < 0]
    text = (f"**Physics model against symbolic.** The physics-estimated model differs from the game's by at most "
            f"{gaps['max_gap_non_empty']:.3f} in any probability of a non-empty state (mode matches "
            f"{data['model']['agreement']['mode_matches']}/{data['model']['agreement']['pairs']}, primitive "
            f"success rate {data['model']['agreement']['success_rate']:.3f}), and its restart distribution is "
            f"{gaps['restart_tv_from_uniform']:.3f} (total variation) from uniform, being sampled from "
            f"{6 * data['model']['rollouts']} restarts.  The ceiling moves from {pct(data['symbolic_ceiling'])} "
            f"to {pct(data['ceiling'])}.  ")
    text += ("Cells whose difference from the symbolic cell leaves its 95% interval: " + ", ".join(outside) +
             " -- the learners see the same exploration draws in both (the same learner streams), so the gap "
             "comes from the model's sampled restarts and from demonstrations recorded on the robot"
             " (a pool of " + str(data["settings"]["physics"]["demo_pool"]) + " reused across runs) instead of "
             "one per run." if outside else
             "Every cell lies within the 95% interval of its symbolic counterpart: the robot's primitives do "
             "what the game's rules say, so the model-based learner meets the same world.")
    out.append(text)
    if data.get("agreement"):
        disagree = [(m, e, a) for m in KNOWN_TASK_METHODS for e in EXPERTS if (a := data["agreement"][m][e])["agree"] is False]
        faults = sum(data["physics_direct"]["faults"].values())
        if disagree:
            cells = ", ".join(f"{m}/{e} ({100 * a['difference']:+.1f} points)" for m, e, a in disagree)
            text = (f"**Direct physics learning against the physics model.** The difference's 95% interval "
                    f"excludes 0 in {len(disagree)} of {2 * len(KNOWN_TASK_METHODS)} cells: {cells}.  ")
            shift = data["ceiling"] - data["symbolic_ceiling"]
            direct_rows = data["physics_direct"]["rows"]
            vs_sym = [(m, e, *_diff(sym[m][e], direct_rows[m][e])) for m, e, _ in disagree]
            like_game = [f"{m}/{e}" for m, e, d, lo, hi in vs_sym if lo <= 0 <= hi or abs(d) <= abs(shift)]
            below_game = [f"{m}/{e} ({100 * d:+.1f})" for m, e, d, lo, hi in vs_sym
                          if hi < 0 and abs(d) > abs(shift)]
            text += (f"The model's restart row is sampled ({gaps['restart_tv_from_uniform']:.3f} from uniform), which "
                     f"moves its ceiling by {100 * shift:+.1f} points; the robot restarts uniformly, as the game "
                     "does.  ")
            if like_game:
                text += ("Against the symbolic cell instead, " + ", ".join(like_game) + " differ by no more than "
                         "that shift or lie within the interval: there the gap is the model's sampled restarts, "
                         "not the robot.  ")
            if below_game:
                text += (f"Below the symbolic cell as well: {', '.join(below_game)}.  The model was estimated from "
                         "freshly arranged, settled starts, while on the robot a state follows the previous motion "
                         f"(objects pushed within their slot), and {faults} physics faults restarted games mid-way; "
                         "an explorer that tries every action meets more of both.")
            text = text.strip()
        else:
            text = (f"**Direct physics learning against the physics model.** All {2 * len(KNOWN_TASK_METHODS)} cells agree "
                    f"(the difference's 95% interval contains 0), with {faults} physics faults in the direct runs: "
                    "learning on the robot and learning on the model estimated from it give the same Table 1.")
        out.append(text)
    paper_gap = [(m, e, data["rows"][m][e]["mean"] - PAPER_TABLE1[m][e]) for m in KNOWN_TASK_METHODS for e in EXPERTS]
    biggest = max(paper_gap, key=lambda g: abs(g[2]))
    out.append(f"**Against the paper.** The physics-model cells are within {100 * max(abs(g[2]) for g in paper_gap):.1f} "
               f"points of the paper's (largest gap: {biggest[0]}/{biggest[1]}, {100 * biggest[2]:+.1f}); the "
               "paper's own schedule, step sizes and demonstration lengths are unknown (see the symbolic report).")
    return out


def model_agreement_text(m: dict) -> str:
    """A model's agreement with the game, with its Wilson interval where it has one."""
    a = m["agreement"]
    text = (f"{a['mode_matches']}/{a['pairs']} pairs' most frequent outcome is the game's, "
            f"primitive success rate {a['success_rate']:.3f}")
    if "wilson95" in a:
        text += f" [95% {a['wilson95'][0]:.3f}, {a['wilson95'][1]:.3f}] over {a['trials']} rollouts"
    faults = m.get("faulted_rollouts", int(np.sum(m.get("faults", 0))))
    return text + f", {faults} faulted rollouts."


def randomized_differences(data: dict) -> list[str]:
    """Sentences comparing Table 1 on the randomised robot with the nominal one (generated)."""
    rnd = data.get("randomized")
    if not rnd:
        return []
    diffs = [(m, e, *_diff(data["rows"][m][e], rnd["rows"][m][e])) for m in KNOWN_TASK_METHODS for e in EXPERTS]
    outside = [f"{m}/{e} ({100 * d:+.1f})" for m, e, d, lo, hi in diffs if lo > 0 or hi < 0]
    text = (f"**Table 1 on the randomised robot** ({world_text(rnd['settings'])}).  Its estimated model: "
            + model_agreement_text(rnd["model"]) + f"  The ceiling moves from {pct(data['ceiling'])} to "
            f"{pct(rnd['ceiling'])}.  ")
    text += ("Randomised-model cells whose difference from the nominal model's leaves the 95% interval: "
             + ", ".join(outside) + "." if outside else
             "Every randomised-model cell lies within the 95% interval of the nominal model's: the learners meet "
             "the same world.")
    out = [text]
    for world, rows in (("randomised model", rnd["rows"]),
                        ("randomised direct", (rnd.get("physics_direct") or {}).get("rows"))):
        if rows is None:
            continue
        above = [m for m in KNOWN_TASK_METHODS[1:] for e in ("optimal",) if _diff(rows["pure-rl"][e], rows[m][e])[1] > 0]
        out.append(f"**Table 1, {world}, optimal demonstration.** Above pure RL beyond the 95% interval: "
                   + (", ".join(above) if above else "none") + ".")
    if rnd.get("agreement"):
        agree = sum(1 for m in KNOWN_TASK_METHODS for e in EXPERTS if rnd["agreement"][m][e]["agree"])
        faults = sum(rnd["physics_direct"]["faults"].values())
        out.append(f"**Randomised direct against randomised model.** The difference's 95% interval contains 0 in "
                   f"{agree} of {2 * len(KNOWN_TASK_METHODS)} cells, with {faults} physics faults in the randomised direct runs.")
    return out


def _explain_state(x: int, ours: str, sym: str, data: dict, column: str) -> str:
    """Why the physics policy plays ``ours`` at state ``x`` where the symbolic one plays ``sym``."""
    true_mask = true_optimal_actions(GAMMA)
    label = STATES[x]
    a, b = action_index(ours), action_index(sym)
    if true_mask[x, a] and true_mask[x, b]:
        return f"{label}: {ours} for {sym}, both optimal (a tie the physics model's values break differently)"
    if not true_mask[x, a] and label not in data["non_optimal_physics_model"][column]:
        return f"{label}: {ours} for {sym}, optimal under the physics-estimated model though not in the game"
    if label in data.get("uncovered", {}).get(column, []):
        return f"{label}: {ours} for {sym}, a state the physics demonstration never shows"
    if not true_mask[x, a]:
        return f"{label}: {ours} (non-optimal) for {sym}, the action the inferred reward favours there"
    return f"{label}: {ours} (optimal) for {sym} (non-optimal)"


def policy_differences(name: str, data: dict, symbolic: dict) -> list[str]:
    paper = PAPER_OF[name]
    out = []
    for column in paper:
        diff = [x for x, s in enumerate(STATES) if data[column][s] != symbolic[column][s]]
        n_phys, n_paper = len(data["non_optimal"][column]), sum(
            not true_optimal_actions(GAMMA)[x, action_index(a)] for x, a in enumerate(paper[column]))
        text = (f"**Table {name[-1]}, {column}.** Physics policy: {n_phys} non-optimal "
                f"states (paper {n_paper}).  ")
        if diff:
            text += "It differs from the symbolic policy in " + "; ".join(
                _explain_state(x, data[column][STATES[x]], symbolic[column][STATES[x]], data, column)
                for x in diff) + ".  "
        else:
            text += "It is the symbolic policy, state for state.  "
        robot, expert = data["robot"][column], data["robot"]["expert"]
        text += f"On the robot it cleared {pct(robot['success_rate'])} of {robot['games']} games"
        if robot["mean_steps"] is not None:
            text += f" in {robot['mean_steps']:.2f} steps on average (expert {expert['mean_steps']:.2f})"
        extra = robot.get("extra_steps")
        if extra is not None and abs(extra) < 1e-9 and robot["success_rate"] >= expert["success_rate"]:
            text += ": as fast as the expert in every game both cleared."
        elif extra is not None:
            slow = [g[0] for g, e in zip(robot["per_game"], expert["per_game"]) if g[2] and e[2] and g[1] > e[1]]
            text += (f": {extra:+.2f} steps per game against the expert"
                     + (f", slower from {', '.join(sorted(set(slow)))}" if slow else "") + ".")
        else:
            text += "."
        if robot["success_rate"] < 1:
            stuck = sorted({g[0] for g in robot["per_game"] if not g[2]})
            text += f"  Not cleared from {', '.join(stuck)} within the step limit"
            text += (" (a loop: its action there changes nothing)." if n_phys else ".")
        out.append(text)
    return out


# ------------------------------------------------------------------ the report


def _strip_timings(obj):
    if isinstance(obj, dict):
        return {k: _strip_timings(v) for k, v in obj.items() if k != "timings"}
    return obj


def timings_markdown(seconds: dict) -> str:
    lines = ["| part | wall seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.1f} |" for k, v in seconds.items()]
    return "\n".join(lines)


def report_markdown(data: dict, model_rebuilt: bool) -> str:
    """``report.md`` of ``reproduce all --world physics`` from its ``report.json`` data
    (``model_rebuilt``: whether the run estimated the model or read it from the cache)."""
    m, randomized, camera = data["model"], data["table1"].get("randomized"), data.get("camera")
    model_md = (f"Model: {m['rollouts']} physics rollouts per state and action from seed {m['seed']} "
                f"({'estimated now' if model_rebuilt else 'read from the cache'} {m['path']}, scene hash "
                f"{m['model_hash'][:12]}..., {world_text(m)}): " + model_agreement_text(m))
    if randomized is not None:
        model_md += ("  Randomised robot's model (" + world_text(randomized["model"]) + ", "
                     f"{randomized['model']['path']}): " + model_agreement_text(randomized["model"]))
    sections = [
        "# lor_sim: the paper's experiments on the physics robot",
        "Paper, symbolic game and simulated robot side by side.  Demonstrations are played by the expert "
        "on the robot; where a method assumes the model is known it uses the model estimated from physics "
        "rollouts; Table 1 also learns directly on the robot, and every policy of Tables 2-3 is played there.",
        model_md,
        "## Table 1: known task (Methods 4.1.1-4.1.4)\n\n" + table1_markdown(data["table1"]),
        "## Figures 3-6: total reward during learning, optimal demonstration\n\n"
        + "\n".join(f"![{Path(name).stem}]({name})" for name in data["figures"]),
        "## Table 2: Method 4.2.1\n\n" + policy_markdown("table2", data["table2"], data["symbolic"]["table2"]),
        "## Table 3: Method 4.2.2\n\n" + policy_markdown("table3", data["table3"], data["symbolic"]["table3"]),
        *(["## Learning from the camera (ground truth and camera side by side)\n\n" + camera_markdown(
            camera["table1"], camera, data)] if camera else []),
        "## Differences, and why\n\n" + "\n".join(f"* {d}" for d in data["differences"]),
        f"## Timings ({data['workers']} worker processes)\n\n" + timings_markdown(data["timings"]),
    ]
    return "\n\n".join(sections) + "\n"


def comparable(data: dict) -> str:
    """The report's JSON without timings and worker count (what must not depend on them)."""
    stripped = _strip_timings(data)
    stripped.pop("workers", None)
    return json.dumps(stripped, sort_keys=True)


def estimate_summary(data: dict) -> str:
    """What ``estimate-model`` prints: agreement with Wilson intervals, the pairs that failed."""
    agreement = data["agreement"]
    lo, hi = agreement["wilson95"]
    world = (f"jitter {1000 * data['jitter_m']:g} mm, " +
             ("randomised physics" if data["randomize"] else "nominal physics"))
    if "game" in data:
        world = f"the table of {data['game']['slots']} slots, {world}"
    if "sample" in data:
        world += f"; a stratified sample of {data['sample']['pairs']} of the {data['sample']['of']} pairs"
    lines = [f"{agreement['mode_matches']}/{agreement['pairs']} pairs match the game ({world}); "
             f"{agreement['successes']}/{agreement['trials']} rollouts succeed, "
             f"{agreement['success_rate']:.4f} [95% {lo:.4f}, {hi:.4f}]"]
    population = data.get("sample", {}).get("population")
    if population is not None:
        lo, hi = population["bounds95"]
        lines.append(f"over all the pairs, each stratum weighted by its pairs: {population['success_rate']:.4f} "
                     f"[the strata's Wilson 95% bounds weighted alike: {lo:.4f}, {hi:.4f}]")
    for action, stats in data["per_action"].items():
        lo, hi = stats["wilson95"]
        lines.append(f"  {action}: {stats['success_rate']:.3f} [{lo:.3f}, {hi:.3f}]")
    failing = [p for p in data["pairs"] if p["successes"] < p["rollouts"]]
    if failing:
        lines.append(f"pairs with failed rollouts ({len(failing)}):")
        for p in failing:
            lo, hi = p["wilson95"]
            seen = ", ".join(f"{label} x{n}" for label, n in p["counts"].items())
            lines.append(f"  {p['state']} {p['action']}: {p['successes']}/{p['rollouts']} [{lo:.2f}, {hi:.2f}] "
                         f"(expected {p['expected']}; seen {seen or 'nothing'}; {p['faults']} faults)")
    return "\n".join(lines)
