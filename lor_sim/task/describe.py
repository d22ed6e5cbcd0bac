"""What a task is, in numbers a person reads before learning on it (``lor-sim task describe``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lor_sim.mdp.solvers import optimal_actions, value_iteration
from lor_sim.mdp.sparse import SparseModel
from lor_sim.task.task import Task

TIE_TOLERANCE = 1e-6
"""Actions within this of ``max_a Q*(x, a)`` count as tied (as the experts count them)."""
SHOWN = 12
"""At most this many terminal and goal states are named; the counts are always given."""


def describe(task: Task) -> dict[str, Any]:
    """Sizes, the reward's form, the terminal and goal states, the start distribution's support,
    ``V*`` from the start (``start · V*``) and the share of non-terminal states where more than
    one action is optimal (where a styled expert can show a way of its own)."""
    V, Q = value_iteration(task.model(), task.reward, task.gamma)
    tied = optimal_actions(Q, atol=TIE_TOLERANCE).sum(axis=1) > 1
    live = list(task.non_terminal_states)

    def named(states) -> list[str]:
        return [task.states[x] for x in list(states)[:SHOWN]]

    return {
        "task": task.describe(), "source": task.to_dict(), "states": task.n_states, "actions": task.n_actions,
        "action_names": list(task.actions), "gamma": task.gamma, "reward": task.reward_kind,
        "reward_range": [float(np.min(task.reward)), float(np.max(task.reward))],
        "model": "sparse" if isinstance(task.model(), SparseModel) else "dense",
        "stochastic_moves": bool(_stochastic(task)),
        "terminal_states": len(task.terminal), "terminal": named(task.terminal),
        "goal_states": len(task.goal), "goal": named(task.goal),
        "start_states": len(task.start_states), "start": named(task.start_states),
        "optimal_value_from_start": float(task.start @ V),
        "tied_share": float(tied[live].mean()) if live else 0.0,
        "tied_states": int(tied[live].sum()),
        "notes": list(task.notes),
    }


def _stochastic(task: Task) -> bool:
    P = task.model()
    live = list(task.non_terminal_states)
    if isinstance(P, SparseModel):
        rows = P.rows
        lengths = np.diff(rows.indptr).reshape(task.n_actions, task.n_states)
        return bool((lengths[:, live] > 1).any())
    return bool(((np.asarray(P)[:, live] > 0).sum(axis=-1) > 1).any())


def describe_text(data: dict[str, Any]) -> str:
    more = lambda n, shown: "" if n <= len(shown) else f" (+{n - len(shown)} more)"  # noqa: E731
    lines = [
        f"{data['task']}: {data['states']} states, {data['actions']} actions ({', '.join(data['action_names'])}), "
        f"gamma {data['gamma']:g}",
        f"  reward: {data['reward']} r{'(x)' if data['reward'] == 'state' else '(x, a)'} in "
        f"[{data['reward_range'][0]:g}, {data['reward_range'][1]:g}]; moves "
        f"{'stochastic' if data['stochastic_moves'] else 'deterministic'}; {data['model']} model",
        f"  start: {data['start_states']} states: {', '.join(data['start'])}{more(data['start_states'], data['start'])}",
        f"  terminal (restart from the start): {data['terminal_states']}: "
        f"{', '.join(data['terminal']) or 'none'}{more(data['terminal_states'], data['terminal'])}",
        f"  goal (counted by the success share): {data['goal_states']}: "
        f"{', '.join(data['goal'])}{more(data['goal_states'], data['goal'])}",
        f"  optimal value from the start: {data['optimal_value_from_start']:.4g}",
        f"  tied optimal actions in {data['tied_states']} of the non-terminal states "
        f"({100 * data['tied_share']:.1f}%)",
    ]
    lines += [f"  {note}" for note in data["notes"]]
    return "\n".join(lines)
