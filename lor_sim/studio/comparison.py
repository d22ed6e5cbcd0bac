"""The imitations compared with the person: per start and per method, in a table and in words.

The person's *way* shows where the game leaves a choice: in a *tied* state several actions are
optimal (on the paper's table ``(c, c)``: grasp the left box or the right one first), and which
one a person takes is theirs, not the task's.  A method that copies the person's way takes the
person's action there; a method that emulates reaches the same goal by any optimal route.  (At
the empty table every action is optimal -- each restarts the game -- so it is no choice.)  So
each learnt policy is scored, in every state the person acted in and in the tied ones among
them, by whether it takes the person's action (their most frequent one there), and each run
by whether it cleared the table.

A tie whose optimal actions all lead to the same state (``(B, B)``: touching either large ball
clears the table) leaves no trace in the states: a reward of states (4.2.2) cannot tell the
person's choice there from the other, a reward of state-action pairs (4.2.2:state-action) can.
Such ties are counted apart (``unseen_ties``) and the words say so.
"""

from __future__ import annotations

import numpy as np

COPIES = 0.9
"""Share of the tied states the person acted in where a method takes the person's action, from
which the words say it copied the person's way."""


def _choices(person: dict[str, dict[str, int]], state: str) -> list[str]:
    from lor_sim.studio.demonstration import persons_choices

    return persons_choices(person, state)


def compare_runs(runs: list[dict], person: dict[str, dict[str, int]], optimal: np.ndarray, learnt: dict,
                 game) -> dict:
    """``{"table", "methods", "differ", "words"}`` for the imitation ``runs`` (module docstring).

    ``person``: per state, how often the person took each action; ``optimal[x, a]``: whether ``a``
    is optimal in ``x``; ``learnt[method]["policy"]``: each method's action per state."""
    for run in runs:
        seen = [s for s in run["steps"] if s["x"] in person]
        run["same_as_person"] = sum(s["a"] in _choices(person, s["x"]) for s in seen)
        run["person_states_visited"] = len(seen)
    methods = list(dict.fromkeys(run["method"] for run in runs))
    table = []
    for start in dict.fromkeys(run["start"] for run in runs):
        table.append({"start": start, "runs": {run["method"]: {
            "actions": [s["a"] for s in run["steps"]], "cleared": run["cleared"],
            "chose_person": run["same_as_person"], "person_states": run["person_states_visited"]}
            for run in runs if run["start"] == start}})
    acted = sorted(person, key=game.state_index)
    tied = [x for x in acted if 1 < optimal[game.state_index(x)].sum() < game.n_actions]  # not where all are
    unseen = [x for x in tied if len({game.outcome(game.state_index(x), int(a))
                                      for a in np.flatnonzero(optimal[game.state_index(x)])}) == 1]
    summary = {}
    for m in methods:
        policy = learnt[m]["policy"]
        takes = {x: game.actions[int(policy[game.state_index(x)])] for x in acted}
        copied = [x for x in tied if takes[x] in _choices(person, x)]
        seen_copied = [x for x in copied if x not in unseen]
        mine = [run for run in runs if run["method"] == m]
        summary[m] = {"behaviour": learnt[m]["result"]["behaviour"], "tied_states": len(tied),
                      "copied_tied": len(copied), "copied_share": len(copied) / len(tied) if tied else None,
                      "seen_ties": len(tied) - len(unseen), "copied_seen_ties": len(seen_copied),
                      "person_states": len(acted), "copied": sum(takes[x] in _choices(person, x) for x in acted),
                      "starts": len(mine), "cleared": sum(run["cleared"] for run in mine), "takes": takes}
    differ = [{"state": x, "person": _choices(person, x), **{m: summary[m]["takes"][x] for m in methods}}
              for x in acted if len({summary[m]["takes"][x] for m in methods}) > 1]
    return {"table": table, "methods": summary, "tied": tied, "unseen_ties": unseen, "differ": differ,
            "words": _words(summary, differ, tied, unseen, game, optimal)}


def _words(summary: dict, differ: list[dict], tied: list[str], unseen: list[str], game, optimal) -> str:
    if not summary:
        return "no method imitated"
    parts = []
    for m, s in summary.items():
        where = (f"chose your action in {s['copied_tied']} of {s['tied_states']} tied states you acted in"
                 if s["tied_states"] else f"chose your action in {s['copied']} of {s['person_states']} states "
                                          "you acted in (none of them tied)")
        parts.append(f"{m} ({s['behaviour']}) {where} and cleared the table from {s['cleared']} of {s['starts']} "
                     f"start(s)")
    text = "; ".join(parts) + "."
    if tied:
        best = max(summary, key=lambda m: (summary[m]["copied_share"] or 0, summary[m]["cleared"]))
        share = summary[best]["copied_share"] or 0
        if share >= COPIES:
            text += f" {best} copied your way (your choice where the game leaves one)."
        else:
            text += f" No method copied your way in {COPIES:.0%} of the tied states; {best} came closest."
        same_goal = [m for m, s in summary.items() if s["starts"] and s["cleared"] == s["starts"]]
        if same_goal:
            text += f" {', '.join(same_goal)} reached the goal, the empty table, from every start."
    else:
        text += (" Your demonstration has no tied state (where more than one action is best), so your way "
                 "cannot be told from the task's: demonstrate a state such as two boxes to see it.")
    for x in unseen:
        both = [game.actions[a] for a in np.flatnonzero(optimal[game.state_index(x)])]
        after = game.states[game.outcome(game.state_index(x), game.action_index(both[0]))]
        text += (f" In {x} your choice leaves no trace in the states ({' and '.join(both)} both lead to {after}): "
                 "a reward of states cannot tell it, one of state-action pairs can.")
    if differ:
        shown = "; ".join(f"{d['state']}: you {'/'.join(d['person'])}, "
                          + ", ".join(f"{m} {d[m]}" for m in summary) for d in differ[:6])
        text += f" They differ in {shown}" + (f" (and {len(differ) - 6} more)" if len(differ) > 6 else "") + "."
    elif len(summary) > 1:
        text += " They take the same action in every state you acted in."
    return text


__all__ = ["COPIES", "compare_runs"]
