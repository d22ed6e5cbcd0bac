"""``reproduce tasks`` in Markdown, its figure (matplotlib) and its finding, from the run's numbers."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.reports.scaling import METHOD_NAMES
from lor_sim.experiments.reports.text import and_list, ci_text

IRL_NAMES = {"4.2.2": "4.2.2 (MAP, the paper's)", "4.2.2 mean": "4.2.2 (posterior mean)",
             "maxent-causal": "max. causal entropy IRL"}
KNOWN = ("4.1.1", "4.1.2", "4.1.3", "4.1.4")


def _stat(stat: dict, scale: float = 100.0, digits: int = 1, unit: str = "") -> str:
    return "-" if stat["mean"] is None else ci_text(stat, scale, digits, unit)


def _speedup(result: dict, method: str, expert: str, suffix: str = "") -> str:
    value, bound = result["speedup" + suffix][method][expert], result[f"speedup{suffix}_at_least"][method][expert]
    value, bound = (value, False) if value is not None else (bound, bound is not None)
    return "-" if value is None else f"{'>= ' if bound else ''}{value:.1f}x"


def _reached(steps) -> str:
    return "not reached" if steps is None else str(steps)


def task_markdown(result: dict, peer: bool) -> list[str]:
    """One task's section: Table 1 with steps to 90 % and speed-ups, Table 4's rows, the IRL table."""
    setting = result["setting"]
    starts = "uniformly over the non-terminal states" if setting["starts"] == "uniform" else "from the task's start"
    lines = [f"### {result['task']}", "",
             f"{result['states']} states, {result['actions']} actions, reward {result['reward']}; horizon "
             f"{setting['horizon']} learning steps, demonstrations of {setting['demo_steps']} expert steps starting "
             f"{starts}.  Optimal policy: {100 * result['optimal_share']:.2f} % of the horizon at a goal state "
             f"({100 * result['ceiling']:.2f} % in the long run); the steps to 90 % and 50 % of the long-run share "
             f"are those at which the share of runs at a goal, averaged over a tenth of the horizon, gets there.", "",
             "| Table 1: % of steps at a goal | optimal expert | steps to 90 % / 50 % | speed-up at 90 % / 50 % "
             "| suboptimal expert | steps to 90 % / 50 % | speed-up at 90 % / 50 % |", "|---|---|---|---|---|---|---|"]
    for method, row in result["table1"].items():
        cells = []
        for expert in ("optimal", "suboptimal"):
            cells += [_stat(row[expert], digits=2),
                      f"{_reached(result['steps_to_90'][method][expert])} / "
                      f"{_reached(result['steps_to_50'][method][expert])}",
                      "" if method == "pure-rl" else
                      f"{_speedup(result, method, expert)} / {_speedup(result, method, expert, '_50')}"]
        lines.append(f"| {METHOD_NAMES[method]} | " + " | ".join(cells) + " |")
    lines += ["", f"Table 4's rows (the {result['preference_states']} non-terminal states with a preference; the "
                  f"styled expert takes the highest optimal action):", "",
              "| method | optimal share of the states | goal share of the optimal | demonstrated actions reproduced "
              "| the expert's tie choices kept |", "|---|---|---|---|---|"]
    for method, name in (("4.2.1", "4.2.1 (emulation)"), ("4.2.2", "4.2.2 (imitation)")):
        row = result["table4"][method]
        lines.append(f"| {name} | " + " | ".join(_stat(row[k]) for k in
                                                 ("optimal_share", "goal_share_of_optimal", "reproduced",
                                                  "style_kept")) + " |")
    learners = [m for m in IRL_NAMES if m in next(iter(result["irl"].values()))]
    lines += ["", "Inverse RL on the same optimal pairs (uniform starts): % of the states with a preference where "
                  "the recovered reward's optimal policy is optimal / return from the start relative to the optimal "
                  "policy's (a random policy 0) / seconds:", "",
              "| pairs | states seen | " + " | ".join(IRL_NAMES[m] for m in learners) + " |",
              "|---|---|" + "---|" * len(learners)]
    for length, row in result["irl"].items():
        cells = [f"{_stat(row[m]['optimal_share'], digits=0)} / {_stat(row[m]['relative_return'], 1, 2)} / "
                 f"{row[m]['wall_s']['mean']:.2f} s" for m in learners]
        lines.append(f"| {length} | {row['states_seen']['mean']:.0f} | " + " | ".join(cells) + " |")
    if not peer:
        lines += ["", "(The field's IRL did not run: install the `peer` extra, `pip install -e '.[peer]'`.)"]
    elif not result["peer"]:
        lines += ["", f"(The field's IRL did not run on this task's {result['states']} states: it takes minutes per "
                      "demonstration at this size; `scripts/bench_irl.py` times it.)"]
    return lines


def tasks_markdown(data: dict) -> str:
    lines = [f"## The methods on other tasks (beyond the paper: {data['seeds']} runs per Table 1 cell, "
             f"{data['runs']} demonstrations per row and length)", "", data["finding"], ""]
    for result in data["results"]:
        lines += task_markdown(result, data["peer"]) + [""]
    lines.append(f"Method 4.2.2: PolicyWalk of {data['settings']['chain_steps']} steps, alpha "
                 f"{data['settings']['alpha']:g}; the peer: {data['settings']['peer']}.")
    return "\n".join(lines)


def _above(a: dict, b: dict) -> bool:
    """Whether statistic ``a``'s 95 % interval lies above ``b``'s."""
    return a["ci95"][0] > b["ci95"][1]


def tasks_finding(data: dict) -> str:
    """Per task, where the paper's ordering of Table 1 holds and where not -- every method that is
    shown the expert ahead of pure RL, each method as good with the optimal expert as with the
    suboptimal one, 4.1.2 (which copies actions) hurt most by the suboptimal expert -- and how
    Method 4.2.2 fares against the peer IRL, all read from the numbers."""
    parts = []
    for result in data["results"]:
        rows = result["table1"]
        pure = rows["pure-rl"]["optimal"]
        ahead = [m for m in KNOWN if _above(rows[m]["optimal"], pure)]
        behind = [m for m in KNOWN if _above(pure, rows[m]["optimal"])]
        text = f"on {result['task']}: "
        text += ("every informed method is ahead of pure RL with the optimal expert, as in the paper"
                 if len(ahead) == len(KNOWN) else
                 f"{and_list([METHOD_NAMES[m] for m in ahead]) if ahead else 'no informed method'} ahead of pure "
                 f"RL ({100 * pure['mean']:.2f} %) with the optimal expert, unlike the paper's Table 1"
                 + (f", {and_list([METHOD_NAMES[m] for m in behind])} behind it" if behind else ""))
        drop = {m: rows[m]["optimal"]["mean"] - rows[m]["suboptimal"]["mean"] for m in KNOWN}
        worst = max(drop, key=drop.get)
        hurt = [m for m in KNOWN if _above(rows[m]["optimal"], rows[m]["suboptimal"])]
        text += (f"; the suboptimal expert costs {and_list([METHOD_NAMES[m] for m in hurt])} (95 % intervals apart), "
                 f"{METHOD_NAMES[worst]} most ({100 * drop[worst]:.2f} points"
                 + ("; in the paper too, 4.1.2 loses most" if worst == "4.1.2" else "; in the paper 4.1.2 loses most")
                 + ")" if hurt else "; the suboptimal expert costs no method a measurable share")
        best = max(KNOWN, key=lambda m: rows[m]["optimal"]["mean"])
        text += (f"; {METHOD_NAMES[best]} learns most ({100 * rows[best]['optimal']['mean']:.2f} % of the "
                 f"{100 * result['optimal_share']:.2f} % the optimal policy reaches in the horizon)")
        if result["peer"]:
            worse = [length for length, row in result["irl"].items()
                     if row["4.2.2"]["optimal_share"]["mean"] < row["maxent-causal"]["optimal_share"]["mean"]
                     or row["4.2.2"]["relative_return"]["mean"] < row["maxent-causal"]["relative_return"]["mean"]]
            speed = [row["maxent-causal"]["wall_s"]["mean"] / max(row["4.2.2"]["wall_s"]["mean"], 1e-9)
                     for row in result["irl"].values()]
            text += ("; Method 4.2.2's MAP reward is at least the peer IRL's at every length"
                     if not worse else f"; the peer IRL is ahead of Method 4.2.2's MAP at {and_list(worse)} pairs")
            text += f" and {min(speed):.0f}-{max(speed):.0f}x faster"
        parts.append(text)
    return "\n".join(f"- {part[0].upper()}{part[1:]}." for part in parts)


def tasks_png(data: dict, path: str | Path) -> Path:
    """Per task, a panel of Table 1 (the share each method reaches, optimal expert, with its 95 %
    interval, against the optimal policy's) and a panel of the IRL methods' optimal share of the
    states with a preference against the demonstration's length.  Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lor_sim.io import atomic_path

    results = data["results"]
    fig, axes = plt.subplots(2, len(results), figsize=(3.6 * len(results), 6.4), constrained_layout=True,
                             squeeze=False)
    for column, result in enumerate(results):
        top, bottom = axes[0, column], axes[1, column]
        methods = list(result["table1"])
        for k, expert in enumerate(("optimal", "suboptimal")):
            means = [100 * result["table1"][m][expert]["mean"] for m in methods]
            err = [[means[i] - 100 * result["table1"][m][expert]["ci95"][0] for i, m in enumerate(methods)],
                   [100 * result["table1"][m][expert]["ci95"][1] - means[i] for i, m in enumerate(methods)]]
            top.bar([i + 0.4 * k - 0.2 for i in range(len(methods))], means, 0.4, yerr=err, capsize=2,
                    label=f"{expert} expert", color=f"C{k}")
        top.axhline(100 * result["optimal_share"], color="k", linewidth=0.8, linestyle="--", label="optimal policy")
        top.set_xticks(range(len(methods)), ["pure RL" if m == "pure-rl" else m for m in methods], fontsize=8)
        top.set_title(result["task"], fontsize=9)
        top.set_ylabel("% of steps at a goal" if column == 0 else "")
        if column == 0:
            top.legend(fontsize=7)
        lengths = [int(n) for n in result["irl"]]
        for j, method in enumerate(m for m in IRL_NAMES if m in result["irl"][str(lengths[0])]):
            stats = [result["irl"][str(n)][method]["optimal_share"] for n in lengths]
            means = [100 * s["mean"] for s in stats]
            err = [[m - 100 * s["ci95"][0] for m, s in zip(means, stats)],
                   [100 * s["ci95"][1] - m for m, s in zip(means, stats)]]
            bottom.errorbar(lengths, means, yerr=err, marker="o", capsize=3, color=f"C{j + 2}",
                            label=IRL_NAMES[method])
        bottom.set_xscale("log")
        bottom.set_ylim(0, 105)
        bottom.set_xlabel("demonstrated pairs")
        bottom.set_ylabel("% of states optimal" if column == 0 else "")
        if column == 0:
            bottom.legend(fontsize=7)
    fig.suptitle(f"The methods on other tasks ({data['seeds']} runs per Table 1 cell; IRL over "
                 f"{data['runs']} demonstrations per length)")
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)
