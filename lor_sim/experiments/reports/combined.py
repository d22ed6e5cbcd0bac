"""``reproduce combined`` in Markdown, its figure (matplotlib) and its finding, from the run's numbers."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.reports.text import and_list, ci_text

CELLS = (("optimal", "1"), ("optimal", "0.25"), ("suboptimal", "1"), ("suboptimal", "0.25"))
PLOTTED = {"4.2.1+4.1.1": ("C0", "-"), "4.2.1 plan": ("C0", ":"), "4.2.1:model-free": ("C0", "--"),
           "4.2.2+4.1.1 (mean)": ("C3", "-"), "4.2.2 plan (mean)": ("C3", ":"), "4.2.2:model-free (mean)": ("C3", "--"),
           "pure-rl": ("k", "--"), "4.1.1": ("k", "-")}
"""The rows the figure draws: the best combination of each reward, its two parts, and Table 1's
pure RL and 4.1.1, which know the task."""


def world_title(world: dict) -> str:
    name = world["world"]
    return f"{name.split('=')[1]} slots" if name.startswith("slots=") else name


def _cell_name(expert: str, factor: str) -> str:
    return f"{expert}, {'scaled length' if factor == '1' else factor + ' x length'}"


def _row(stat: dict) -> str:
    if stat.get("mean") is None:
        return "-"
    steps = stat.get("steps_to_90")
    return ci_text(stat, 100.0, 1) + ("" if "steps_to_90" not in stat else f"; {steps or 'not reached'}")


def world_markdown(world: dict) -> list[str]:
    """One world's section: every row in every cell, each combination marked where it beats its parts."""
    cells = [world["cells"][e][f] for e, f in CELLS]
    first = next((c for c in cells if c["runs"]), None)
    lines = [f"### {world_title(world)}: {world['task']}", "",
             f"{world['states']} states, {world['actions']} actions; horizon {world['horizon']} learning steps; "
             f"demonstrations of {world['demo_length']} expert steps (the scaled length) and a quarter of that; "
             f"PolicyWalk {world['chain_steps']} steps; the optimal policy's long-run share "
             f"{100 * world['ceiling']:.1f} %.  Each cell: % of the horizon at a goal, mean [95 % interval] over "
             "the demonstrations; steps to 90 % of the optimal share.  ✓: the combination's interval lies above "
             "both of its parts' (R plan, R:model-free).", ""]
    if first is None:
        return lines + ["No demonstration reached a goal: nothing to learn from.", ""]
    lines += ["| row | " + " | ".join(_cell_name(e, f) for e, f in CELLS) + " |", "|---" * (len(CELLS) + 1) + "|"]
    for label in first["rows"]:
        marks = []
        for cell in cells:
            text = _row(cell["rows"][label]) if cell["runs"] else "-"
            verdict = cell.get("combinations", {}).get(label)
            marks.append(text + (" ✓" if verdict and verdict["beats_parts"] else ""))
        lines.append(f"| {label} | " + " | ".join(marks) + " |")
    for reward in first["reward_in_world"]:
        lines.append(f"| reward of {reward}, planned on the world's model | "
                     + " | ".join(_row(c["reward_in_world"][reward]) if c["runs"] else "-" for c in cells) + " |")
    return lines + [""]


def combined_markdown(data: dict) -> str:
    lines = ["## Methods in combination (§6): neither the reward nor the model known", "",
             "`lor-sim reproduce combined`: the learner has one demonstration and the world; a combination "
             "R+S holds the reward R infers (4.2.1's goal, or 4.2.2's on the model estimated from the demonstration, "
             "its MAP point and its posterior mean) and the initial Q S builds with it, then learns by Q-learning "
             "in the world with that reward.  Its parts alone: R plan (the policy R returns, planned on the "
             "estimated model) and R:model-free (Q-learning from zero with R's reward).  pure-rl and 4.1.x know the "
             f"task (Table 1's learners).  {data['runs']} demonstrations per cell, {data['seeds']} learners each.",
             ""]
    for world in data["worlds"]:
        lines += world_markdown(world)
    lines += ["**Finding.** " + combined_finding(data)]
    return "\n".join(lines)


def _beats(world: dict, label: str) -> list[tuple[str, float]]:
    """The cells (name, margin) where ``label`` beats both its parts."""
    out = []
    for e, f in CELLS:
        verdict = world["cells"][e][f].get("combinations", {}).get(label)
        if verdict and verdict["beats_parts"]:
            out.append((_cell_name(e, f), verdict["margin"]))
    return out


def _best(world: dict, prefix: str) -> str | None:
    """The combination of reward ``prefix`` that beats its parts in most cells (then by margin)."""
    labels = [label for label in next(iter(world["cells"]["optimal"].values())).get("combinations", {})
              if label.startswith(prefix + "+")]
    if not labels:
        return None
    return max(labels, key=lambda label: (len(_beats(world, label)), sum(m for _, m in _beats(world, label))))


def _values(worlds, text) -> str:
    """One value per world, in the worlds' order: ``41.7, 38.3, 36.5``."""
    return ", ".join(text(w) for w in worlds)


def _head(world: dict) -> dict:
    """The headline cell: the optimal expert at the scaled length."""
    return world["cells"]["optimal"]["1"]


def _reward_finding(worlds: list[dict], prefix: str) -> str:
    """What the numbers say of the best combination of one reward source, over the worlds."""
    best = {w["world"]: _best(w, prefix) for w in worlds}
    names = sorted(set(best.values()), key=list(best.values()).index)
    won = {w["world"]: _beats(w, best[w["world"]]) for w in worlds}
    margins = [100 * m for cells in won.values() for _, m in cells]
    text = (f"{prefix}'s best, {' / '.join(names)}, beats both its parts in "
            f"{_values(worlds, lambda w: str(len(won[w['world']])))} of {len(CELLS)} cells")
    if margins:
        text += f" (by {min(margins):.1f}-{max(margins):.1f} points over the better part)"
    shares = _values(worlds, lambda w: f"{100 * _head(w)['rows'][best[w['world']]]['mean']:.1f}")
    pure = _values(worlds, lambda w: f"{100 * _head(w)['rows']['pure-rl']['mean']:.1f}")
    of_ref = _values(worlds, lambda w: f"{100 * _head(w)['combinations'][best[w['world']]]['of_reference']:.0f}")
    text += (f"; with the optimal expert at the scaled length it spends {shares} % of the horizon at the goal "
             f"(pure RL, which knows the task: {pure} %), {of_ref} % of what its start reaches with the true reward")
    return text


def combined_finding(data: dict) -> str:
    """What the numbers say: where a combination beats every one of its parts, which, by how much,
    and why 4.2.2's stay where they are (the worlds in the order of the run)."""
    worlds = [w for w in data["worlds"] if w["cells"]["optimal"]["1"]["runs"]]
    if not worlds:
        return "No demonstration reached a goal: nothing to learn from."
    counts = []
    for w in worlds:
        won = sum(1 for e, f in CELLS if w["cells"][e][f]["runs"]
                  and any(v["beats_parts"] for v in w["cells"][e][f]["combinations"].values()))
        counts.append(f"{world_title(w)} in {won} of {len(CELLS)} cells")
    sentences = ["A combination that knows neither the reward nor the model beats every one of its parts "
                 f"(non-overlapping 95 % intervals) at {and_list(counts)} (worlds in this order below)",
                 _reward_finding(worlds, "4.2.1")]
    cells = [w["cells"][e][f] for w in worlds for e, f in CELLS if w["cells"][e][f]["runs"]]
    if all(c["goal_reward_is_task_reward"] == 1.0 for c in cells):
        sentences.append("4.2.1's goal reward is the game's own (+10 at the goal, -1 elsewhere) in every "
                         "demonstration, so its combinations learn as the known-task methods do: 4.2.1+4.1.2 and "
                         "4.2.1+4.1.4 are 4.1.2 and 4.1.4 step for step, 4.2.1+4.1.1 is 4.1.1 with the model "
                         "estimated from the demonstration instead of known")
    text = _reward_finding(worlds, "4.2.2")
    below = [sum(1 for e, f in CELLS if w["cells"][e][f]["runs"] and not w["cells"][e][f]["combinations"][
        _best(w, "4.2.2")]["above_pure_rl"]) for w in worlds]
    if any(below):
        def in_world(w):
            estimate = " (mean)" if _best(w, "4.2.2").endswith("(mean)") else ""
            return f"{100 * _head(w)['reward_in_world']['4.2.2' + estimate]['mean']:.1f}"

        in_world = _values(worlds, in_world)
        text += (f", and it stays at or below pure RL in {', '.join(map(str, below))} of {len(CELLS)} cells: the "
                 f"reward 4.2.2 infers on the estimated model, planned on the world's own model, spends {in_world} % "
                 "of the horizon at the goal -- it explains the demonstration on a model in which every action "
                 "never shown ends the world, not the world, so what trial and error learns from it leads elsewhere")
    sentences.append(text)
    optimal = [w["cells"]["optimal"][f] for w in worlds for f in ("1", "0.25") if w["cells"]["optimal"][f]["runs"]]
    if all(c["rows"]["4.2.1 plan"] == c["rows"]["4.2.2 plan"] == c["rows"]["4.2.2 plan (mean)"] for c in optimal):
        sentences.append("From the optimal expert, who shows one action per state, every reward the demonstration "
                         "makes optimal plans the same policy on the estimated model (the demonstrated action where it "
                         "acted, the lowest action elsewhere): the rows 4.2.1 plan and 4.2.2 plan are one; what the "
                         "reward adds shows only once the learner acts in the world")
    return ".  ".join(sentences) + "."


def combined_png(data: dict, path: str | Path) -> Path:
    """Per cell (expert, length), the share of the optimal long-run share each plotted row reaches
    against the world's number of states, with its 95 % interval.  Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lor_sim.io import atomic_path

    worlds = data["worlds"]
    fig, axes = plt.subplots(1, len(CELLS), figsize=(4.0 * len(CELLS), 4.8), constrained_layout=True, sharey=True)
    positions = list(range(len(worlds)))
    for ax, (e, f) in zip(axes, CELLS):
        for label, (color, style) in PLOTTED.items():
            xs, means, lo, hi = [], [], [], []
            for i, w in enumerate(worlds):
                cell = w["cells"][e][f]
                if not cell["runs"] or label not in cell["rows"]:
                    continue
                stat, c = cell["rows"][label], 100 / w["ceiling"]
                xs.append(i)
                means.append(c * stat["mean"])
                lo.append(c * (stat["mean"] - stat["ci95"][0]))
                hi.append(c * (stat["ci95"][1] - stat["mean"]))
            ax.errorbar(xs, means, yerr=[lo, hi], color=color, linestyle=style, marker="o", markersize=3, capsize=2,
                        label=label.replace("pure-rl", "pure RL (knows the task)").replace(
                            "4.1.1", "4.1.1 (knows the task)") if label in ("pure-rl", "4.1.1") else label)
        ax.set_xticks(positions, [f"{world_title(w)}\n({w['states']} states)" for w in worlds], fontsize=7)
        ax.set_title(_cell_name(e, f), fontsize=9)
        ax.set_ylim(0, 105)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("% of the optimal long-run goal share")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=7.5)
    fig.suptitle(f"Methods in combination, neither reward nor model known ({data['runs']} demonstrations x "
                 f"{data['seeds']} learners per point)", fontsize=10)
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)
