"""Figures 3-6 of the paper: total reward over the 200 learning steps.

One PNG per method 4.1.1-4.1.4 with an optimal demonstration, each against pure
RL: the mean cumulative reward over the runs with its 95% confidence band.
Written with matplotlib's Agg backend, atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lor_sim.experiments.core.stats import mean_ci95
from lor_sim.lor.registry import KNOWN_TASK_METHODS
from lor_sim.io import atomic_path, prepare_folder

FIGURE_OF_METHOD = dict(zip(KNOWN_TASK_METHODS[1:], range(3, 7)))


def figure_path(out_dir: Path, method: str) -> Path:
    return Path(out_dir) / f"figure{FIGURE_OF_METHOD[method]}_method_{method.replace('.', '_')}.png"


def plot_total_reward(results, method: str, path: Path, expert: str = "optimal") -> Path:
    """Plot ``method`` against pure RL (the paper's Fig. 3-6 for 4.1.1-4.1.4)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    steps = np.arange(1, results.steps + 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    for name, colour, label in (
        ("pure-rl", "tab:gray", "pure RL (Q0 = 0)"),
        (method, "tab:blue", f"Method {method}"),
    ):
        mean, lo, hi = mean_ci95(results.total_reward[(name, expert)], axis=0)
        ax.plot(steps, mean, color=colour, label=label, linewidth=1.8)
        ax.fill_between(steps, lo, hi, color=colour, alpha=0.25, linewidth=0)
    ax.set_xlabel("learning step")
    ax.set_ylabel("total reward")
    ax.set_title(
        f"Fig. {FIGURE_OF_METHOD[method]}: Method {method}, {expert} demonstration\n"
        f"mean and 95% CI over {results.seeds} runs",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return Path(path)


def write_figures(results, out_dir: Path) -> list[Path]:
    """Figures 3-6 into ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    prepare_folder(out_dir)
    return [plot_total_reward(results, m, figure_path(out_dir, m)) for m in FIGURE_OF_METHOD]
