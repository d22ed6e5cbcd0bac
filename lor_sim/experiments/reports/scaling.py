"""``reproduce scaling`` in Markdown, its figure (matplotlib) and its finding, from the run's numbers."""

from __future__ import annotations

from pathlib import Path

from lor_sim.experiments.reports.text import and_list, ci_text

METHOD_NAMES = {"pure-rl": "pure RL", "4.1.1": "4.1.1 (states)", "4.1.2": "4.1.2 (state-actions)",
                "4.1.3": "4.1.3 (transitions)", "4.1.4": "4.1.4 (transition-rewards)"}


def _slots(n: int) -> str:
    return f"{n} slot{'' if n == 1 else 's'}"


def _stat(stat: dict, scale: float = 1.0, digits: int = 1, unit: str = "") -> str:
    return "-" if stat["mean"] is None else ci_text(stat, scale, digits, unit)


def _steps(value) -> str:
    return "not reached" if value is None else str(value)


def _speedup(size: dict, method: str, expert: str) -> str:
    value, bound = speedup_of(size, method, expert)
    return "-" if value is None else f"{'>= ' if bound else ''}{value:.1f}x"


def speedup_of(size: dict, method: str, expert: str) -> tuple[float | None, bool]:
    """The speed-up over pure RL and whether it is only a lower bound (pure RL not there in time)."""
    value, bound = size["speedup"][method][expert], size["speedup_at_least"][method][expert]
    return (value, False) if value is not None else (bound, bound is not None)


def on_robot(data: dict) -> bool:
    """Whether the run's Table 1 came from the robot (``reproduce scaling --world physics``)."""
    return data.get("world") == "physics"


def physics_lines(data: dict) -> list[str]:
    """What came from the robot and what from the rules, and each size's model and pool."""
    sizes = data["sizes"]
    world = f"objects within {1000 * data['jitter_m']:g} mm of the slot centres" + (
        ", every game its own masses, frictions, sizes and gains" if data["randomize"] else ", nominal physics")
    lines = [
        f"**World: the MuJoCo robot** ({world}).  *From the robot*: Table 1 and the steps to 90 % -- every "
        f"demonstration played by the expert on the robot's table (a pool of {data['physics_seeds']} per expert "
        f"and size, each the scaled demonstration length before the cut at its last clear; run i learns from "
        f"pool demonstration i mod {data['physics_seeds']}), and the model, where a method assumes it known and "
        f"as the learners' world, estimated from {data['rollouts']} physics "
        f"rollout{'' if data['rollouts'] == 1 else 's'} of every state-action pair; "
        "the optimal share (and its 90 %) is that of the policy optimal under the estimated model.  *From the "
        "game's rules*: Table 4's emulation and imitation rows and Method 4.2.2 against demonstration length "
        "(the numbers of the symbolic `reproduce scaling`).",
        "",
        "| slots | pairs x rollouts | model's agreement with the rules: success rate [Wilson 95 %] | most frequent "
        "outcome the rules' | faulted rollouts | pool, optimal / suboptimal: mean length; faults; abandoned games "
        "| optimal share: estimated model / rules |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in sizes:
        agree = s["model"]["agreement"]
        lo, hi = agree["wilson95"]
        pool = " / ".join(f"{p['mean_length']:.0f}; {p['faults']}; {p['abandoned_games']}"
                          for p in s["demo_pool"].values())
        lines.append(f"| {s['slots']} | {s['model']['pairs']} x {s['model']['rollouts']} | "
                     f"{100 * agree['success_rate']:.2f} % [{100 * lo:.2f}, {100 * hi:.2f}] | "
                     f"{agree['mode_matches']} of {agree['pairs']} pairs | {s['model']['faulted_rollouts']} | {pool} | "
                     f"{100 * s['ceiling']:.1f} % / {100 * s['rules_ceiling']:.1f} % |")
    return lines + [""]


def scaling_markdown(data: dict) -> str:
    sizes = data["sizes"]
    robot, rules = (" (on the robot: its demonstrations, its estimated model)", " (from the game's rules)") \
        if on_robot(data) else ("", "")
    lines = (physics_lines(data) if on_robot(data) else []) + [
        f"The game over its size: {len(sizes)} sizes, {data['seeds']} runs per Table 1 cell, "
        f"{data['runs']} demonstrations per imitation row and length.  Per size the learning horizon is 12.5 "
        "steps and the demonstration 6.25 steps per state (the paper's 200 and 100 for 16 states); PolicyWalk "
        "runs max(20 000, 20 n) steps.",
        "",
        "| slots | states | actions | horizon | demonstration | optimal goal share |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| {s['slots']} | {s['states']} | {s['actions']} | {s['horizon']} | {s['demo_length']} | "
              f"{100 * s['ceiling']:.1f} % |" for s in sizes]
    for expert in ("optimal", "suboptimal"):
        lines += ["", f"**Table 1 by size, {expert} expert{robot}**: share of learning steps at the empty table, mean "
                      "[95% CI]; steps to 90 % of the optimal share (speed-up over pure RL)", "",
                  "| method | " + " | ".join(f"{_slots(s['slots'])} ({s['states']})" for s in sizes) + " |",
                  "|---|" + "---|" * len(sizes)]
        for method, name in METHOD_NAMES.items():
            cells = [f"{_stat(s['table1'][method][expert], 100, 1, ' %')}; {_steps(s['steps_to_90'][method][expert])}"
                     + ("" if method == "pure-rl" else f" ({_speedup(s, method, expert)})")
                     for s in sizes]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", f"**Table 4's emulation and imitation rows by size**{rules} (the right-first expert demonstrates): "
                  "non-optimal states; goal share against the optimal policy's; demonstrated actions reproduced; "
                  "the demonstrator's choice kept at tied states", "",
              "| method | " + " | ".join(_slots(s["slots"]) for s in sizes) + " |", "|---|" + "---|" * len(sizes)]
    for method, name in (("4.2.1", "4.2.1 emulation"), ("4.2.2", "4.2.2 imitation")):
        cells = []
        for s in sizes:
            row = s["table4"][method]
            cells.append(f"{_stat(row['non_optimal'], 1, 1)}; {_stat(row['goal_share_of_optimal'], 100, 0, ' %')}; "
                         f"{_stat(row['reproduced'], 100, 0, ' %')}; {_stat(row['style_kept'], 100, 0, ' %')}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    factors = list(sizes[0]["birl_by_length"])
    lines += ["", f"**Method 4.2.2 against demonstration length**{rules} (the optimal expert, known model): "
                  "non-optimal states of the MAP policy, mean [95% CI] (steps after the cut; states shown)", "",
              "| slots | " + " | ".join(f"{f} x length" for f in factors) + " |", "|---|" + "---|" * len(factors)]
    for s in sizes:
        cells = [f"{_stat(c['non_optimal'], 1, 1)} ({c['steps']:.0f}; {_stat(c['states_visited'], 1, 0)})"
                 for c in s["birl_by_length"].values()]
        lines.append(f"| {s['slots']} ({s['states']} states) | " + " | ".join(cells) + " |")
    lines += ["", f"Finding: {scaling_finding(data)}"]
    return "\n".join(lines)


def scaling_finding(data: dict) -> str:
    """What the numbers say: which method's speed-up grows with the game, and how 4.2.2 fares."""
    sizes = data["sizes"]
    small, large = sizes[0], sizes[-1]
    where = "Table 1 from the robot, Method 4.2.2 from the game's rules: " if on_robot(data) else ""
    if small is large:
        return f"{where}one size only ({_slots(small['slots'])}); give several --slots to see a trend"
    parts = []
    grows = []
    for method in ("4.1.1", "4.1.2", "4.1.3", "4.1.4"):
        (a, a_bound), (b, b_bound) = speedup_of(small, method, "optimal"), speedup_of(large, method, "optimal")
        if a is not None and b is not None and not a_bound:
            grows.append((b / a, method, a, b, b_bound))
    if grows:
        grows.sort(reverse=True)
        ratio, method, a, b, bound = grows[0]
        weakest = grows[-1]
        more = "at least " if bound else ""
        parts.append(f"with the optimal expert, the speed-up of {METHOD_NAMES[method]} over pure RL goes from {a:.1f}x "
                     f"at {small['states']} states to {more}{b:.1f}x at {large['states']}; the least is that of "
                     f"{METHOD_NAMES[weakest[1]]} ({weakest[2]:.1f}x at {small['states']} states, "
                     f"{'at least ' if weakest[4] else ''}{weakest[3]:.1f}x at {large['states']})")
    unreached = [s["slots"] for s in sizes if s["steps_to_90"]["pure-rl"]["optimal"] is None]
    if unreached:
        parts.append(f"pure RL does not reach 90 % of the optimal share within the horizon with "
                     f"{and_list([_slots(n) for n in unreached])}")
    gap = [(s["table1"]["4.1.1"]["optimal"]["mean"] - s["table1"]["pure-rl"]["optimal"]["mean"]) for s in sizes]
    parts.append(f"the goal share a demonstration adds (4.1.1 against pure RL) is {100 * gap[0]:.1f} points at "
                 f"{_slots(small['slots'])} and {100 * gap[-1]:.1f} at {_slots(large['slots'])}")
    lengths = large["birl_by_length"]
    scaled = "1" if "1" in lengths else next(iter(lengths))
    b_small, b_large = small["birl_by_length"][scaled]["non_optimal"], lengths[scaled]["non_optimal"]
    if b_small["mean"] is not None and b_large["mean"] is not None:
        longest = max(lengths, key=float)
        parts.append(f"Method 4.2.2 leaves {b_small['mean']:.1f} of {small['states']} states non-optimal at the scaled "
                     f"length in the smallest game and {b_large['mean']:.1f} of {large['states']} in the largest "
                     f"({lengths[longest]['non_optimal']['mean']:.1f} with {longest} times the length)")
    share = large["table4"]["4.2.2"]["goal_share_of_optimal"]["mean"]
    if share is not None and share < 0.5:
        parts.append(f"a few non-optimal states are enough to trap the imitator: from the right-first expert's "
                     f"demonstration, its goal share in the largest game is {100 * share:.0f} % of the optimal "
                     f"policy's, where emulation (4.2.1) keeps "
                     f"{100 * large['table4']['4.2.1']['goal_share_of_optimal']['mean']:.0f} %")
    return where + "; ".join(parts) + "."


def scaling_png(data: dict, path: str | Path) -> Path:
    """Two panels: each method's speed-up over pure RL against the number of states (steps to 90 %
    of the optimal share, optimal expert solid, suboptimal dashed), and Method 4.2.2's non-optimal
    share of the states against the number of states per demonstration length.  Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lor_sim.io import atomic_path

    sizes = data["sizes"]
    states = [s["states"] for s in sizes]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.3), constrained_layout=True)
    for i, method in enumerate(("4.1.1", "4.1.2", "4.1.3", "4.1.4")):
        for expert, style in (("optimal", "-"), ("suboptimal", "--")):
            points = [(n, *speedup_of(s, method, expert)) for n, s in zip(states, sizes)]
            points = [p for p in points if p[1] is not None]
            left.plot([p[0] for p in points], [p[1] for p in points], style, color=f"C{i}",
                      label=f"{METHOD_NAMES[method]}" if expert == "optimal" else None)
            for n, value, bound in points:  # a lower bound is an open triangle pointing up
                left.plot(n, value, "^" if bound else "o", color=f"C{i}", markerfacecolor="none" if bound else f"C{i}")
    left.axhline(1.0, color="grey", linewidth=0.8)
    left.set_xscale("log", base=2)
    left.set_xlabel("states")
    left.set_ylabel("speed-up over pure RL (steps to 90 % of optimal)")
    left.set_title("Methods 4.1.1-4.1.4 (solid: optimal expert; dashed: suboptimal;\n"
                   "open triangles: at least, pure RL not there within the horizon)", fontsize=9)
    left.legend(fontsize=8)
    for j, factor in enumerate(sizes[0]["birl_by_length"]):
        xs, ys, err = [], [], []
        for n, s in zip(states, sizes):
            stat = s["birl_by_length"][factor]["non_optimal"]
            if stat["mean"] is not None:
                xs.append(n)
                ys.append(stat["mean"] / n)
                err.append([(stat["mean"] - stat["ci95"][0]) / n, (stat["ci95"][1] - stat["mean"]) / n])
        right.errorbar(xs, ys, yerr=list(zip(*err)) if err else None, marker="o", capsize=3, color=f"C{j + 4}",
                       label=f"{factor} x scaled length")
    right.set_xscale("log", base=2)
    right.set_xlabel("states")
    right.set_ylabel("share of states non-optimal")
    right.set_title("Method 4.2.2 (optimal expert, known model" + (", on the rules)" if on_robot(data) else ")"))
    right.legend(fontsize=8)
    robot = (f";\nTable 1 on the robot: {data['physics_seeds']} demonstration(s) per expert, its model of "
             f"{data['rollouts']} rollout(s) per pair") if on_robot(data) else ""
    fig.suptitle(f"The recycling game over its size ({data['seeds']} runs per Table 1 cell{robot})")
    with atomic_path(path) as temp:
        fig.savefig(temp, format="png", dpi=110)
    plt.close(fig)
    return Path(path)
