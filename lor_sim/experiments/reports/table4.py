"""Table 4 in Markdown and its finding, written from :func:`lor_sim.experiments.tables.table4.compare`'s numbers.

Every sentence of the finding quotes numbers of the result's ``rows``, ``summaries``
and ``model``: what each behaviour class copies (the goal, the route, the choice
among equals) and what it does not.
"""

from __future__ import annotations

from lor_sim.game.labels import N_ACTIONS, N_STATES
from lor_sim.experiments.reports.text import and_list, ci_text, pct
from lor_sim.lor.registry import method_label

TIE_COLUMNS = 6
"""Above this many tie states the table shows the share of tie choices copied, not a column each."""
FOLLOWS, IGNORES = 0.9, 0.1
"""A choice among equals is *followed* when the learner copies it in at least this
share of runs for every demonstrator, *not followed* at or below ``IGNORES``."""


def table4_markdown(data: dict) -> str:
    """Table 4 with its legend and the finding below it."""
    all_ties = data["model"]["tie_states"]
    ties = all_ties if len(all_ties) <= TIE_COLUMNS else []
    n_states, task = data.get("n_states", N_STATES), data.get("task")
    errors = any(row["errors_copied"] is not None for row in data["rows"] if row["method"] != "demonstrator")
    head = ["demonstrator", "method", "behaviour", "agreement"] + [f"copies {s}" for s in ties]
    head += [f"tie choices copied (of {len(all_ties)})"] if all_ties and not ties else []
    head += (["errors copied"] if errors else []) + ["optimal states", "goal share", "steps to clear"]
    lines = [
        f"Table 4 (beyond the paper): what each method copies from each demonstrator, "
        f"{'on ' + task if task else data['world'] + ' world'}; "
        f"{data['seeds']} runs per row (demonstrations of {data['demo_steps']} steps), the same "
        f"{data['held_out']} held-out starts for every row; mean [95% CI] over runs.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for row in data["rows"]:
        cells = [row["expert"], row["label"], row["behaviour"], ci_text(row["agreement"], 100, 0, " %")]
        cells += [pct(row["ties"][s], 0) for s in ties]
        if all_ties and not ties:
            cells.append(ci_text(row["ties_copied"]))
        if errors:
            cells.append("-" if row["errors_copied"] is None else ci_text(row["errors_copied"], 100, 0, " %"))
        cells += [ci_text(row["optimal_states"]), ci_text(row["goal_fraction"], 100, 1, " %"),
                  f"{row['steps_to_clear']['mean']:.2f} ({pct(row['cleared'], 0)} cleared)"]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        f"agreement: share of the {n_states} states where the learnt action is the demonstrator's; copies (x): "
        "share of runs in which the learnt action in tie state x (optimal actions tie there) is the demonstrator's "
        f"choice; optimal states: of {n_states}, for the true task; goal share: expected share of 200 steps at "
        f"{'a goal state' if task else 'the empty table'} following the policy; steps to clear: "
        f"{'actions' if task else 'primitives'} per held-out game (a game not cleared in "
        f"{data['max_game_steps']} counts as {data['max_game_steps']}).",
        "",
        "Finding (from the numbers above and in the JSON):",
        "",
    ]
    lines += [f"* {sentence}" for sentence in data["finding"]]
    return "\n".join(lines)


def _list(states: list[str], rates: dict[str, float]) -> str:
    if len(states) > TIE_COLUMNS:
        return f"{pct(sum(rates[s] for s in states) / len(states), 0)} on average over {len(states)} states"
    return ", ".join(f"{s} {pct(rates[s], 0)}" for s in states) if states else "none"


def _knows(method: str) -> tuple[str, ...]:
    from lor_sim.lor.registry import method as registered

    return registered(method).knows


def _verdict(states: list[str], rates: dict[str, float]) -> str:
    """``"yes"`` when every state's rate is at least FOLLOWS, ``"no"`` when all are at most IGNORES."""
    if not states:
        return "none"
    if all(rates[s] >= FOLLOWS for s in states):
        return "yes"
    if all(rates[s] <= IGNORES for s in states):
        return "no"
    return "part"


def _method_sentence(summary: dict, data: dict) -> tuple[str, tuple[str, ...]]:
    """What one method copies: the goal (is it optimal for the true task), the route (the
    choice among equals where the tied actions lead to different states) and the action
    (where they have the same effect).  Returns the sentence and the names of what it copies."""
    method = summary["method"]
    mine = [r for r in data["rows"] if r["method"] == method]
    follows = summary["follows_ties"]
    blind = data["model"]["indistinguishable_by_state_reward"]
    route = [s for s in data["model"]["tie_states"] if s not in blind]
    optimal = min(r["optimal_states"]["mean"] for r in mine)
    goal = min(r["goal_fraction"]["mean"] for r in mine)
    knows = _knows(method)
    told = f"told {' and '.join(knows)}" if knows else "told nothing"
    n_states = data.get("n_states", N_STATES)
    text = (f"**{method_label(method)}** ({summary['behaviour']}; {told}): optimal in at least "
            f"{optimal:.1f}/{n_states} states, goal share at least {100 * goal:.1f} %")
    copies, not_copied, partly, names = [], [], [], []
    if "reward" not in knows:
        (copies if optimal >= n_states - 0.5 else partly).append("the goal")
        names += ["the goal"] if optimal >= n_states - 0.5 else []
    for name, states in (("the route", route), ("the action among equals", blind)):
        verdict = _verdict(states, follows)
        bucket = {"yes": copies, "no": not_copied, "part": partly}.get(verdict)
        if bucket is not None:
            bucket.append(f"{name} ({_list(states, follows)})")
        names += [name] if verdict == "yes" else []
    if copies:
        text += "; copies " + " and ".join(copies)
    if not_copied:
        text += ("; but not " if copies else "; copies neither ") + " nor ".join(not_copied)
    if partly:
        text += "; in part " + " and ".join(partly)
    same = summary["same_policy_across_experts"]
    if same is not None:
        text += (f"; its policies from the {len(data['experts'])} demonstrators agree in "
                 f"{same['mean']:.1f}/{data.get('n_states', N_STATES)} states")
    return text + ".", tuple(names)


def _state_vs_action(data: dict) -> str | None:
    """§6: what the state-action reward copies that the state reward cannot."""
    by = {s["method"]: s for s in data["summaries"]}
    if "4.2.2" not in by or "4.2.2:state-action" not in by:
        return None
    blind = data["model"]["indistinguishable_by_state_reward"]
    seen = [s for s in data["model"]["tie_states"] if s not in blind]
    state, action = by["4.2.2"]["follows_ties"], by["4.2.2:state-action"]["follows_ties"]
    return (f"Action level against program level (§6): in {', '.join(blind) or 'no state'} the equally optimal "
            f"actions lead to the same next states (read off the model), so no state reward can tell them apart; "
            f"4.2.2 with r(x) follows the demonstrator there in {_list(blind, state)} of runs, and where they lead "
            f"to different states in {_list(seen, state)}; with r(x, a) it follows it in {_list(blind, action)} "
            f"and {_list(seen, action)}.  The price: PolicyWalk over "
            f"{data.get('n_states', N_STATES) * data.get('n_actions', N_ACTIONS)} reward coordinates "
            f"instead of {data.get('n_states', N_STATES)}, "
            f"{by['4.2.2:state-action']['learn_s']:.2f} s against {by['4.2.2']['learn_s']:.2f} s of learning per "
            f"run here (steps/s in scripts/bench.py).")


def _errors(data: dict) -> str | None:
    rows = [r for r in data["rows"] if r["method"] != "demonstrator" and r["errors_copied"] is not None]
    if not rows:
        return None
    parts = [f"{r['label']} {pct(r['errors_copied']['mean'], 0)}" for r in rows]
    return ("Where a demonstrator's action is not optimal, the share of those states in which the learner "
            "copies it: " + "; ".join(f"{e}: " + ", ".join(p for p, r in zip(parts, rows) if r["expert"] == e)
                                      for e in dict.fromkeys(r["expert"] for r in rows)) + ".")


def finding(data: dict) -> list[str]:
    """Sentences, each quoting the numbers it rests on."""
    said = [_method_sentence(s, data) for s in data["summaries"]]
    groups: dict[tuple[str, ...], list[str]] = {}
    for summary, (_, names) in zip(data["summaries"], said):
        groups.setdefault(names, []).append(method_label(summary["method"]))
    sentences = ["Copied from the demonstrations -- " + "; ".join(
        f"{and_list(names) if names else 'nothing'}: {', '.join(methods)}" for names, methods in groups.items())
        + " (pure RL and the 4.1.x learners are told the reward, so they have the goal without copying it; a "
        f"choice among equals counts as copied when, in at least {pct(FOLLOWS, 0)} of the runs, the learner makes "
        f"each demonstrator's own choice from that demonstrator's demonstration; the percentages quoted below are "
        f"these shares of runs that follow every demonstrator at once, so a learner that ignores the "
        f"demonstration and always picks one side scores 0 % even where the table shows it agreeing with "
        f"one demonstrator)."]
    sentences += [text for text, _ in said]
    for extra in (_state_vs_action(data), _errors(data)):
        if extra:
            sentences.append(extra)
    visited = data["demonstrations"]
    sentences.append("Every demonstration showed all tie states in " + ", ".join(
        f"{pct(v['all_tie_states_visited'], 0)} of the {e} runs" for e, v in visited.items()) + ".")
    return sentences
