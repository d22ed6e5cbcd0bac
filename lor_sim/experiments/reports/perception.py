"""Perception's reports, written from the numbers of ``perception-eval`` and ``perception-sweep``.

Pure: a result dict in (:func:`lor_sim.experiments.commands.perception.perception_eval`'s
summary, :func:`lor_sim.experiments.commands.perception.perception_sweep`'s levels), Markdown,
sentences or a figure out; nothing here films, watches or learns.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lor_sim.experiments.reports.text import pct
from lor_sim.io import atomic_path

# ------------------------------------------------------------------ perception-eval


def plot_confusions(summary: dict, path: Path) -> Path:
    """Both confusion matrices side by side (rows: truth; columns: what the watcher said)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(15, 7), gridspec_kw={"width_ratios": [2.2, 1]})
    for ax, name in zip(axes, ("states", "actions")):
        c = summary[name]["confusion"]
        grid = np.array([[c["matrix"][t][s] for s in c["columns"]] for t in c["labels"]], float)
        shown = grid / np.maximum(grid.sum(axis=1, keepdims=True), 1)
        ax.imshow(shown, cmap="Blues", vmin=0, vmax=1)
        ax.set_xticks(range(len(c["columns"])), c["columns"], rotation=90, fontsize=8)
        ax.set_yticks(range(len(c["labels"])), c["labels"], fontsize=8)
        for (i, j), v in np.ndenumerate(grid):
            if v:
                ax.text(j, i, f"{int(v)}", ha="center", va="center", fontsize=7,
                        color="white" if shown[i, j] > 0.5 else "black")
        acc = summary[name]["accuracy"]
        ax.set_title(f"{name}: {100 * acc:.2f}% of {summary[name]['n']} correct" if acc is not None else name)
        ax.set_xlabel("seen")
        ax.set_ylabel("truth")
    return _save(fig, path, dpi=110)


def _save(fig, path: Path, dpi: int) -> Path:
    """Lay out ``fig``, write it to ``path`` atomically as PNG, close it."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=dpi)
    plt.close(fig)
    return path


def summary_markdown(summary: dict) -> str:
    """The headline numbers of an evaluation as Markdown."""
    st, ac, pr, sg = summary["states"], summary["actions"], summary["probes"], summary["segmentation"]
    t = summary["timings"]
    s = summary["settings"]
    lines = [
        f"Perception, {s['episodes']} episodes x {s['steps']} primitives, camera {s['camera']!r} at "
        f"{s['width']}x{s['height']}, filmed at {t.get('fps', s['fps']):g} frames/s, seed {s['seed']}.", "",
        "| | n | correct | unknown | wrong | accuracy | accuracy of the known |", "|---|---|---|---|---|---|---|",
        f"| states | {st['n']} | {st['correct']} | {st['unknown']} | {st['wrong']} | {pct(st['accuracy'], 2)} | "
        f"{pct(st['accuracy_of_known'], 2)} |",
        f"| actions | {ac['n']} | {ac['correct']} | {ac['unknown']} | {ac['wrong']} | {pct(ac['accuracy'], 2)} | "
        f"{pct(ac['accuracy_of_known'], 2)} |",
        f"| arm in front, mostly visible | {pr['mostly_visible']['n']} | {pr['mostly_visible']['correct']} | "
        f"{pr['mostly_visible']['unknown']} | {pr['mostly_visible']['wrong']} | {pct(pr['mostly_visible']['accuracy'], 2)} "
        f"| {pct(pr['mostly_visible']['accuracy_of_known'], 2)} |",
        f"| arm in front, mostly hidden | {pr['mostly_hidden']['n']} | {pr['mostly_hidden']['correct']} | "
        f"{pr['mostly_hidden']['honest'] - pr['mostly_hidden']['correct']} | {pr['mostly_hidden']['wrong']} | - | - |",
        "",
        f"Segmentation: {sg['motions_seen']} motions seen for {sg['primitives']} primitives "
        f"({sg['missed']} missed, {sg['spurious']} spurious).  Registration corrected "
        f"{summary['registration']['corrected']}/{summary['registration']['episodes']} cameras, median residual "
        f"{summary['registration']['median_residual_px']:.1f} px.",
        f"Wall {t['wall_s']:.0f} s for {t['frames_filmed']} frames: filming {t.get('film_s', 0):.0f} s "
        f"(rendering {t.get('render_s', 0):.0f} s), watching {t.get('watch_s', 0):.0f} s (summed over workers).",
    ]
    return "\n".join(lines)


# ------------------------------------------------------------------ perception-sweep


def _mean_accuracy(level: dict, name: str) -> float | None:
    values = [e[name]["correct"] for e in level["experts"].values() if name in e]
    totals = [e[name]["n"] for e in level["experts"].values() if name in e]
    return sum(values) / sum(totals) if sum(totals) else None


def _correlation(a: list[float], b: list[float]) -> float | None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 3 or a.std() == 0 or b.std() == 0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def _losses(level: dict) -> dict[str, float]:
    """What the camera took from the demonstrations at one level, as shares (0..1)."""
    experts = [e for e in level["experts"].values() if "states" in e]
    if not experts:
        return {"states": 1.0, "actions": 1.0, "steps": 1.0, "wrong": 0.0}
    share = lambda name: 1 - sum(e[name]["correct"] for e in experts) / max(1, sum(e[name]["n"] for e in experts))
    steps = 1 - sum(e["demo_steps"] for e in experts) / max(1, sum(e["states"]["n"] - 1 for e in experts))
    wrong = sum(e[n]["wrong"] for e in experts for n in ("states", "actions"))
    readings = sum(e[n]["n"] for e in experts for n in ("states", "actions"))
    return {"states": share("states"), "actions": share("actions"), "steps": max(0.0, steps),
            "wrong": wrong / max(1, readings)}


READS = {"4.1.1": "the path of states only", "4.1.2": "which action was taken in which state",
         "4.1.3": "the transitions, as a model", "4.1.4": "the transitions with their rewards, replayed in order"}
"""What each known-task method reads of a demonstration (§4.1)."""


def finding(levels: dict[str, dict], truth: dict, pure: float) -> list[str]:
    """Sentences comparing each method's result at every level with its result from the
    ground-truth demonstrations, with pure RL's ``pure`` (no demonstration), and with what the
    camera lost at that level (all from numbers)."""
    sentences = []
    count = lambda field: sum(e[n][field] for lv in levels.values() for e in lv["experts"].values() if "states" in e
                              for n in ("states", "actions"))
    wrong, unknown, seen = count("wrong"), count("unknown"), count("n")
    sentences.append(f"Over all levels the watcher gave {wrong} wrong labels ({100 * wrong / max(1, seen):.1f} %) and "
                     f"{unknown} unknowns ({100 * unknown / max(1, seen):.1f} %) in {seen} readings; unknown steps are "
                     "left out, so "
                     + ("a worse camera mostly gives a shorter demonstration rather than a false one."
                        if wrong * 5 < unknown else "a worse camera gives a demonstration both shorter and partly false."))
    for axis in dict.fromkeys(k.split("/")[0] for k in levels):
        keys = [k for k in levels if k.startswith(axis + "/")]
        broken = next((k for k in keys if _losses(levels[k])["states"] > 0.05 or _losses(levels[k])["actions"] > 0.05),
                      None)
        sentences.append(f"{axis}: recognition holds (at most 5 % lost) up to {keys[-1].split('/', 1)[1]}" if broken
                         is None else f"{axis}: recognition first loses more than 5 % at {broken.split('/', 1)[1]} "
                         f"({100 * (1 - _losses(levels[broken])['states']):.0f} % of states and "
                         f"{100 * (1 - _losses(levels[broken])['actions']):.0f} % of actions right).")
    t1 = truth["table1"]
    methods = list(t1)  # Methods 4.1.1-4.1.4
    drops = {m: [] for m in methods}
    losses = {k: _losses(level) for k, level in levels.items()}
    for key, level in levels.items():
        for m in methods:
            cells = level["learning"]["table1"][m]
            drops[m].append(np.mean([t1[m][e]["mean"] - cells[e]["mean"] for e in cells]))
    mean_drop = {m: float(np.mean(d)) for m, d in drops.items()}
    for m in methods:
        worst = int(np.argmax(drops[m]))
        r = {name: _correlation(drops[m], [losses[k][name] for k in levels])
             for name in ("states", "actions", "steps", "wrong")}
        best = max((n for n in r if r[n] is not None), key=lambda n: r[n], default=None)
        what = {"states": "states lost", "actions": "actions lost", "steps": "steps left out",
                "wrong": "wrong labels"}
        why = (f"; its losses follow the {what[best]} most closely (r = {r[best]:.2f} across levels; states lost "
               f"{_r(r['states'])}, actions lost {_r(r['actions'])}, steps left out {_r(r['steps'])}, wrong labels "
               f"{_r(r['wrong'])})" if best else "")
        sentences.append(f"Method {m} reads {READS[m]}: {100 * mean_drop[m]:.1f} points of Table 1's goal fraction "
                         f"lost on average over the levels, at most {100 * drops[m][worst]:.1f} (at "
                         f"{list(levels)[worst]}){why}.")
    order = sorted(methods, key=lambda m: mean_drop[m])
    below = {m: [k for k, lv in levels.items() if np.mean([c["mean"] for c in lv["learning"]["table1"][m].values()])
                 < pure - 0.005] for m in methods}
    lowest = {m: min(b, key=lambda k: np.mean([c["mean"] for c in levels[k]["learning"]["table1"][m].values()]))
              for m, b in below.items() if b}
    text = (f"Of the known-task methods {order[0]} degrades most gracefully and {order[-1]} least.  With no "
            f"demonstration left every one of them falls back to pure RL ({100 * pure:.1f} %)")
    if lowest:
        text += ("; " + "; ".join(f"{m} falls below it at {len(below[m])} level{'s' if len(below[m]) > 1 else ''} "
                                  f"(lowest at {k})" for m, k in lowest.items())
                 + ": a step left out costs a method only part of its head start, a misread step is believed and "
                   "can cost more than no demonstration at all.")
    else:
        text += ", and none falls below it."
    sentences.append(text)
    for name, table in (("Method 4.2.1 (Table 2)", "table2"), ("Method 4.2.2 (Table 3)", "table3")):
        base = truth[table]
        empty = sum(1 for lv in levels.values() for v in lv["learning"][table].values() if v is None)
        worse = [(v - base[c], k, c, v) for k, lv in levels.items() for c, v in lv["learning"][table].items()
                 if v is not None and base.get(c) is not None and v > base[c]]
        cells = sum(len(lv["learning"][table]) for lv in levels.values())
        if not worse:
            sentences.append(f"{name} learns a policy as good as from the truth in every cell where a demonstration "
                             f"is left ({empty} of {cells} cells have none).")
            continue
        delta, key, column, value = max(worse)
        sa, aa = 1 - losses[key]["states"], 1 - losses[key]["actions"]
        sentences.append(f"{name} is worse than from the truth in {len(worse)} of {cells} cells ({empty} have no "
                         f"demonstration left); worst at {key} ({column}: {value} non-optimal states against "
                         f"{base[column]}), where {100 * sa:.0f} % of states and {100 * aa:.0f} % of actions are "
                         f"recognised and {100 * losses[key]['steps']:.0f} % of the steps are left out.")
    return sentences


def _r(value) -> str:
    return "-" if value is None else f"{value:.2f}"


def plot_sweep(summary: dict, path: Path) -> Path:
    """Recognition, Table 1 goal fraction and Table 3 non-optimal states against each axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = summary["settings"]["axes"]
    fig, grid = plt.subplots(3, len(axes), figsize=(4 * len(axes), 10), squeeze=False)
    truth = summary["truth"]["learning"]
    for col, axis in enumerate(axes):
        keys = [k for k in summary["levels"] if k.startswith(axis + "/")]
        labels = [k.split("/", 1)[1] for k in keys]
        xs = np.arange(len(keys))
        top, mid, low = grid[0, col], grid[1, col], grid[2, col]
        for name in ("states", "actions"):
            top.plot(xs, [100 * (_mean_accuracy(summary["levels"][k], name) or 0) for k in keys], "o-", label=name)
        top.set_ylim(0, 102)
        top.set_title(axis)
        top.set_ylabel("recognised correctly (%)" if col == 0 else "")
        for method in truth["table1"]:
            line = mid.plot(xs, [100 * summary["levels"][k]["learning"]["table1"][method]["optimal"]["mean"]
                                 for k in keys], "o-", label=method)[0]
            mid.axhline(100 * truth["table1"][method]["optimal"]["mean"], color=line.get_color(), ls=":", lw=0.8)
        mid.set_ylabel("Table 1 goal fraction (%),\noptimal demonstration" if col == 0 else "")
        for column in truth["table3"]:
            values = [summary["levels"][k]["learning"]["table3"][column] for k in keys]
            low.plot(xs, [np.nan if v is None else v for v in values], "o-", label=column)
        low.set_ylim(-0.5, 16.5)
        low.set_ylabel("Table 3 non-optimal states\n(Method 4.2.2)" if col == 0 else "")
        for ax in (top, mid, low):
            ax.set_xticks(xs, labels, rotation=30, fontsize=8)
        if col == 0:
            for ax in (top, mid, low):
                ax.legend(fontsize=7)
    fig.suptitle("Learning from a degraded camera (dotted: from the ground-truth demonstration)")
    return _save(fig, path, dpi=100)


def sweep_markdown(summary: dict) -> str:
    """Per level: recognition and what the methods learn, as a Markdown table, then the finding."""
    t = summary["truth"]["learning"]
    head = ("| level | states | actions | 4.1.1 | 4.1.2 | 4.1.3 | 4.1.4 | 4.2.1 non-opt. (opt/sub) | "
            "4.2.2 non-opt. (opt/sub/no-model) |")
    lines = [head, "|" + "---|" * 9]

    def row(name, learning, states, actions):
        cells = [f"{100 * learning['table1'][m]['optimal']['mean']:.1f}" for m in t["table1"]]
        t2 = "/".join("-" if learning["table2"][e] is None else str(learning["table2"][e]) for e in ("optimal", "suboptimal"))
        t3 = "/".join("-" if learning["table3"][c] is None else str(learning["table3"][c]) for c in t["table3"])
        return f"| {name} | {states} | {actions} | " + " | ".join(cells) + f" | {t2} | {t3} |"

    lines.append(row("ground truth", t, "-", "-"))
    for key, level in summary["levels"].items():
        lines.append(row(key, level["learning"], pct(_mean_accuracy(level, "states"), 0),
                         pct(_mean_accuracy(level, "actions"), 0)))
    return "\n".join(lines + ["", "Table 1 columns: % of the 200 steps at the goal from the optimal demonstration."]
                     + [""] + summary["finding"])


__all__ = ["READS", "finding", "plot_confusions", "plot_sweep", "summary_markdown", "sweep_markdown"]
