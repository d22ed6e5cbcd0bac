"""The Table 3 sweep in Markdown, its heatmap (matplotlib) and its finding, from the sweep's numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _cell_text(cell: dict) -> str:
    lo, hi = cell["ci95"]
    return f"{cell['mean']:.2f} [{lo:.2f}, {hi:.2f}]"


def reaches(cell: dict, paper: int) -> bool:
    """The paper's number lies in the cell's 95% interval, or below its mean."""
    return cell["ci95"][0] <= paper <= cell["ci95"][1] or cell["mean"] >= paper


def sweep_markdown(data: dict) -> str:
    lines = [
        f"Table 3 as a distribution: non-optimal states of Method 4.2.2's MAP policy, mean [95% CI] over "
        f"{data['seeds']} seeds per cell, {data['chain_steps']} PolicyWalk steps per chain; rows: demonstration "
        "length before the cut at the last goal visit (mean length after it, states shown), columns: alpha.",
    ]
    for column, grid in data["cells"].items():
        alphas = list(next(iter(grid.values())))
        lines += ["", f"**{column}** (paper: {data['paper'][column]})", "",
                  "| length | steps after cut | states shown | " + " | ".join(f"alpha {a}" for a in alphas) + " |",
                  "|---|---|---|" + "---|" * len(alphas)]
        for length, row in grid.items():
            first = next(iter(row.values()))
            lines.append(f"| {length} | {first['demo_steps']:.0f} | {first['states_visited']:.1f} | "
                         + " | ".join(_cell_text(row[a]) for a in alphas) + " |")
    if data["probes"]:
        lines += ["", f"Probes (alpha = {data['probes']['alpha']:g}, {data['seeds']} seeds each):", "",
                  "| column | probe | non-optimal states | largest run | runs at or above the paper |",
                  "|---|---|---|---|---|"]
        for column in ("no-model", "suboptimal"):
            for name, cell in data["probes"][column].items():
                lines.append(f"| {column} | {name} | {_cell_text(cell)} | {cell['max']} | "
                             f"{100 * cell['share_at_least_paper']:.0f} % |")
    lines += ["", "Finding:", ""] + [f"* {s}" for s in data["finding"]]
    return "\n".join(lines)


def _best(grid: dict) -> tuple[str, str, dict]:
    return max(((n, a, c) for n, row in grid.items() for a, c in row.items()), key=lambda t: t[2]["mean"])


def sweep_finding(data: dict) -> list[str]:
    out = []
    for column, grid in data["cells"].items():
        paper = data["paper"][column]
        hit = [(n, a) for n, row in grid.items() for a, c in row.items() if reaches(c, paper)]
        n, a, cell = _best(grid)
        largest = max(c["max"] for row in grid.values() for c in row.values())
        share = max(c["share_at_least_paper"] for row in grid.values() for c in row.values())
        lengths = list(grid)
        trend = {a2: (grid[lengths[0]][a2]["mean"], grid[lengths[-1]][a2]["mean"]) for a2 in grid[lengths[0]]}
        text = f"**{column}** (paper {paper}): "
        if hit:
            text += "the paper's number falls in cells " + ", ".join(f"length {h[0]}, alpha {h[1]}" for h in hit)
        else:
            text += f"no cell reaches the paper's {paper}"
        text += (f"; the highest mean is {_cell_text(cell)} (length {n}, alpha {a}), the largest single run "
                 f"{largest}, and at most {100 * share:.0f} % of a cell's runs reach {paper}.  From length "
                 f"{lengths[0]} to {lengths[-1]} the mean goes " + ", ".join(
                     f"{lo:.2f} -> {hi:.2f} (alpha {a2})" for a2, (lo, hi) in trend.items()) + ".")
        if len(grid[lengths[0]]) > 1 and all(len({c["mean"] for c in row.values()}) == 1 for row in grid.values()):
            text += ("  Every length gives the same count for every alpha: the confidence does not move this column, "
                     "the states the demonstration shows do.")
        out.append(text)
    probes = data["probes"]
    for column in ("no-model", "suboptimal") if probes else ():
        paper = data["paper"][column]
        hits = [name for name, c in probes[column].items() if reaches(c, paper)]
        parts = ", ".join(f"{name}: {_cell_text(c)} (largest run {c['max']}, {100 * c['share_at_least_paper']:.0f} % "
                          f"of runs at {paper} or more)" for name, c in probes[column].items())
        verdict = (f"reach {paper}: " + ", ".join(hits)) if hits else f"none reaches {paper} on average"
        out.append(f"What would reach the {column} column's {paper} (alpha {probes['alpha']:g}): {parts}; {verdict}.")
    return out


def heatmap_png(data: dict, path: str | Path) -> Path:
    """Two panels (suboptimal, no-model): mean non-optimal states over length x alpha, each
    cell annotated with its mean and 95% interval; cells the paper's number falls in are
    outlined.  Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from lor_sim.io import atomic_path

    columns = list(data["cells"])
    fig, axes = plt.subplots(1, len(columns), figsize=(5.2 * len(columns), 4.4), constrained_layout=True)
    axes = np.atleast_1d(axes)
    vmax = max(max(data["paper"].values()), max(c["mean"] for g in data["cells"].values()
                                                for row in g.values() for c in row.values()))
    for ax, column in zip(axes, columns):
        grid = data["cells"][column]
        lengths, alphas = list(grid), list(next(iter(grid.values())))
        means = np.array([[grid[n][a]["mean"] for a in alphas] for n in lengths])
        image = ax.imshow(means, cmap="viridis", vmin=0, vmax=vmax, origin="lower", aspect="auto")
        paper = data["paper"][column]
        for i, n in enumerate(lengths):
            for j, a in enumerate(alphas):
                cell = grid[n][a]
                lo, hi = cell["ci95"]
                colour = "white" if cell["mean"] < 0.6 * vmax else "black"
                ax.text(j, i, f"{cell['mean']:.2f}\n[{lo:.2f}, {hi:.2f}]", ha="center", va="center",
                        fontsize=8, color=colour)
                if reaches(cell, paper):
                    ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", linewidth=2))
        hit = any(reaches(grid[n][a], paper) for n in lengths for a in alphas)
        ax.set_xticks(range(len(alphas)), [f"{float(a):g}" for a in alphas])
        ax.set_yticks(range(len(lengths)), lengths)
        ax.set_xlabel("alpha (confidence, §4.4)")
        ax.set_ylabel("demonstration length (steps)")
        ax.set_title(f"{column}: paper {paper} ({'outlined' if hit else 'no cell reaches it'})")
    fig.colorbar(image, ax=axes, label="non-optimal states (mean)")
    fig.suptitle(f"Table 3 as a distribution: Method 4.2.2, {data['seeds']} seeds per cell, "
                 f"{data['chain_steps']} PolicyWalk steps")
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)
