"""What a learner returns (:class:`LearnReport`) and Method 4.2.2's entry point (:func:`infer_reward`),
shared by the single methods (:mod:`lor_sim.lor.methods`) and the combinations
(:mod:`lor_sim.lor.combined`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.lor.experts import true_optimal_actions
from lor_sim.task import Task, as_task, task_record


ESTIMATES = ("map", "mean")
"""Which point of Method 4.2.2's posterior the learnt policy is optimal for: the MAP reward (the
paper's) or the posterior mean of the chain."""


def policy_dict(policy: np.ndarray, task: Task | None = None) -> dict[str, str]:
    task = as_task(task)
    return {task.states[x]: task.actions[int(a)] for x, a in enumerate(policy)}


def non_optimal_states(policy: np.ndarray, gamma: float, task: Task | None = None) -> list[str]:
    task = as_task(task)
    mask = true_optimal_actions(gamma, task=task)
    return [task.states[x] for x, a in enumerate(policy) if not mask[x, int(a)]]


@dataclass(frozen=True)
class LearnReport:
    """A learnt policy and what the learner reports; ``to_json`` records the task when it is
    not the paper's game (so that the file is a policy file of that task)."""

    method: str
    policy: np.ndarray
    data: dict[str, Any] = field(default_factory=dict)
    task: Task | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "task", as_task(self.task))

    def to_json(self) -> dict[str, Any]:
        return {"method": self.method, **task_record(self.task), "policy": policy_dict(self.policy, self.task),
                **self.data}



# ------------------------------------------------------------------ Method 4.2.2

BIRL_MAX_STATES = 1024
"""The largest task Method 4.2.2 takes: its PolicyWalk reads the dense ``P`` (126 MB for the
recycling game at five slots, 2.4 GB at six)."""
BIRL_DEFAULTS = {"alpha": 1.0, "n_steps": 20_000, "r_max": 10.0, "delta": 1.0}
"""PolicyWalk settings used by ``learn``, Table 3 and ``sweep-alpha`` unless overridden."""


def infer_reward(x, a, y, rng: np.random.Generator, *, P: np.ndarray | None, alpha: float | None = None,
                 n_steps: int | None = None, gamma: float = GAMMA, reward: str = "state",
                 task: Task | None = None):
    """Method 4.2.2's Bayesian IRL on the states and actions of ``task`` with :data:`BIRL_DEFAULTS`
    (``alpha``, ``n_steps`` override them); ``P=None`` estimates the model from the
    transitions (Table 3's "No Model").  Returns the :class:`~lor_sim.mdp.birl.BIRLResult`."""
    from lor_sim.mdp.birl import birl_from_transitions

    task = as_task(task)
    return birl_from_transitions(
        np.asarray(x), np.asarray(a), np.asarray(y), gamma, BIRL_DEFAULTS["alpha"] if alpha is None else alpha, rng,
        P=P, n_states=task.n_states, n_actions=task.n_actions,
        n_steps=BIRL_DEFAULTS["n_steps"] if n_steps is None else n_steps,
        r_max=BIRL_DEFAULTS["r_max"], delta=BIRL_DEFAULTS["delta"], reward=reward)
