"""Experts that demonstrate the recycling game (§4.1, §5), and batched rollouts.

An expert is a stochastic policy matrix ``pi[x, a]``:

* ``optimal`` -- greedy in ``Q*`` of the true task (eq. 1c), ties to the lowest
  action index, so the expert is deterministic;
* ``suboptimal`` -- the optimal action with probability ``1 - p``, otherwise a
  uniformly random *other* action (default ``p = 0.3``);
* ``optimal-left-first`` / ``optimal-right-first`` -- optimal for the true task,
  with a *style*: where optimal actions tie (:func:`tied_states`; in the paper's game the
  empty table, ``(B, B)``, ``(c, c)``, ``(b, c)``) they act on the leftmost, resp.
  rightmost, slot among them (then the lowest action index).  ``optimal`` breaks ties to
  the lowest action index, which in the paper's game is always a left action, so there it
  plays as ``optimal-left-first``;
* ``policy:FILE`` -- any policy file (:mod:`lor_sim.lor.policy_file`, the JSON of
  ``lor-sim learn``) as a deterministic demonstrator.

Every expert plays a given task (:class:`~lor_sim.task.task.Task`; a recycling
:class:`~lor_sim.game.spec.Game` stands for its task; the paper's game by default).
A demonstration starts in a state drawn from the task's start distribution (the recycling
game: uniformly over its non-empty states) or, with ``starts="uniform"``, uniformly over every
non-terminal state, follows the expert for ``steps`` actions, and is cut after its last visit
to a goal state (the empty table), so it always ends at the goal (the paper's Method 4.2.1
reads the goal off the last state).

On a task that is not a recycling game the styled experts break ties by the action index:
``optimal-left-first`` takes the lowest optimal action, ``optimal-right-first`` the highest.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import PAPER_GAME
from lor_sim.lor.demonstration import Demonstration, DemonstrationError, from_transitions
from lor_sim.task import Task, as_task
from lor_sim.mdp.qlearning import next_state_sampler
from lor_sim.mdp.solvers import greedy_policy, optimal_actions, value_iteration

EXPERTS = ("optimal", "suboptimal")
"""The paper's two demonstrators (the columns of Tables 1-3)."""
STYLED_EXPERTS = ("optimal-left-first", "optimal-right-first")
EXPERT_NAMES = EXPERTS + STYLED_EXPERTS
"""Every named expert; ``policy:FILE`` names a policy file besides these."""
TIE_TOLERANCE = 1e-6
"""Actions within this of ``max_a Q*(x, a)`` count as equally optimal."""
DEFAULT_SUBOPTIMAL_PROB = 0.3
DEFAULT_DEMO_STEPS = 100
ROLLOUT_UNIFORMS = 3
"""Uniform draws per demonstrated step: action choice, transition, (spare)."""
MAX_DEMO_STEPS = {"symbolic": 1_000_000, "physics": 20_000}
"""The longest demonstration each world records: about 10 s of numpy for a symbolic
one (and a 50 MB file), about 10 minutes of robot time on 2 cores for a physics one."""


def check_demo_steps(steps: int, world: str = "symbolic") -> None:
    """Refuse a demonstration length that is not positive or above ``MAX_DEMO_STEPS[world]``."""
    limit = MAX_DEMO_STEPS[world]
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps!r}")
    if steps > limit:
        raise ValueError(f"steps {steps} is above the limit of {limit} for a {world} demonstration; "
                         f"record several shorter demonstrations instead")


def optimal_q(task: Task | None = None, gamma: float = GAMMA) -> np.ndarray:
    """``Q*[x, a]`` of the true task (read-only, solved once per task and gamma; a recycling
    ``Game`` stands for its task)."""
    return _optimal_q(as_task(task), gamma)


@lru_cache(maxsize=16)
def _optimal_q(task: Task, gamma: float) -> np.ndarray:
    _, Q = value_iteration(task.model(), task.reward, gamma)
    Q.flags.writeable = False
    return Q


def optimal_policy(gamma: float = GAMMA, task: Task | None = None) -> np.ndarray:
    """The true task's optimal deterministic policy (ties to the lowest index)."""
    return greedy_policy(optimal_q(task, gamma))


def true_optimal_actions(gamma: float = GAMMA, atol: float = TIE_TOLERANCE, task: Task | None = None) -> np.ndarray:
    """Boolean ``[x, a]``: the actions optimal for the true task (within ``atol`` of ``Q*``)."""
    return optimal_actions(optimal_q(task, gamma), atol=atol)


def tied_states(gamma: float = GAMMA, atol: float = TIE_TOLERANCE, task: Task | None = None) -> tuple[int, ...]:
    """States where more than one action is optimal for the true task, from the solved ``Q*``."""
    return tuple(int(x) for x in np.flatnonzero(true_optimal_actions(gamma, atol, task).sum(axis=1) > 1))


def side_first_policy(side: str, gamma: float = GAMMA, atol: float = TIE_TOLERANCE,
                      task: Task | None = None) -> np.ndarray:
    """The optimal policy that, among equally optimal actions, acts first on the leftmost
    (``side="L"``) or the rightmost (``"R"``) slot among them, then takes the lowest action
    index there (two slots: the lowest-index optimal action on that slot, else the
    lowest-index optimal action).  On a task that is not a recycling game: the lowest
    (``"L"``) or the highest (``"R"``) optimal action index."""
    if side not in ("L", "R"):
        raise ValueError(f"side must be 'L' or 'R', got {side!r}")
    task = as_task(task)
    optimal = true_optimal_actions(gamma, atol, task)
    if task.game is None:
        return np.argmax(optimal, axis=1) if side == "L" else task.n_actions - 1 - np.argmax(optimal[:, ::-1], axis=1)
    slots = task.game.slots
    slot = np.arange(task.n_actions) % slots  # the slot each action acts on
    rank = slot if side == "L" else slots - 1 - slot
    ranked = np.where(optimal, rank[None, :], slots)
    preferred = optimal & (ranked == ranked.min(axis=1, keepdims=True))
    return np.argmax(preferred, axis=1)


def check_expert(expert: str, gamma: float = GAMMA, task: Task | None = None) -> str:
    """``expert`` if it names an expert (:data:`EXPERT_NAMES`) or a readable policy file
    (``policy:FILE``) of ``task``; else one ``ValueError`` (a ``PolicyFileError`` for a bad file)."""
    expert_policy(expert, gamma, task=task)
    return expert


def one_hot_policy(policy: np.ndarray, n_actions: int = PAPER_GAME.n_actions) -> np.ndarray:
    """``pi[x, a]`` of a deterministic policy given as one action index per state."""
    pi = np.zeros((len(policy), n_actions))
    pi[np.arange(len(policy)), policy] = 1.0
    return pi


def expert_policy(
    expert: str, gamma: float = GAMMA, suboptimal_prob: float = DEFAULT_SUBOPTIMAL_PROB, task: Task | None = None
) -> np.ndarray:
    """``pi[x, a]``: the action probabilities of the named expert (or ``policy:FILE``) in ``task``."""
    from lor_sim.lor.policy_file import load_policy_file, policy_file_of

    task = as_task(task)
    if not isinstance(expert, str):
        raise ValueError(f"an expert is a name or policy:FILE, got {expert!r}")
    path = policy_file_of(expert)
    if path is not None:
        return one_hot_policy(load_policy_file(path, task), task.n_actions)
    if expert not in EXPERT_NAMES:
        raise ValueError(
            f"unknown expert {expert!r}; expected one of {', '.join(EXPERT_NAMES)} or policy:FILE"
        )
    if not 0.0 <= suboptimal_prob <= 1.0:
        raise ValueError(f"suboptimal probability must lie in [0, 1], got {suboptimal_prob!r}")
    if expert in STYLED_EXPERTS:
        side = "L" if expert == "optimal-left-first" else "R"
        return one_hot_policy(side_first_policy(side, gamma, task=task), task.n_actions)
    pi = one_hot_policy(optimal_policy(gamma, task), task.n_actions)
    if expert == "suboptimal":
        pi = (1.0 - suboptimal_prob) * pi + suboptimal_prob * (1.0 - pi) / (task.n_actions - 1)
    return pi


@dataclass(frozen=True)
class Rollouts:
    """A batch of padded paths: ``x, a, r, y [run, t]`` and ``length[run]`` (after the cut)."""

    x: np.ndarray
    a: np.ndarray
    r: np.ndarray
    y: np.ndarray
    length: np.ndarray

    @property
    def mask(self) -> np.ndarray:
        return np.arange(self.x.shape[1])[None, :] < self.length[:, None]

    def demonstration(self, run: int, kind: str, expert: str, seed: int | None, world: str = "symbolic",
                      task: Task | None = None) -> Demonstration:
        task = as_task(task)
        n = int(self.length[run])
        if n == 0:
            goal = "the empty table" if task.game is not None else "a goal state"
            raise DemonstrationError(
                f"the expert never reached {goal} in the steps allowed; "
                "a demonstration must end there (give it more steps)"
            )
        return from_transitions(
            kind, self.x[run, :n], self.a[run, :n], self.r[run, :n], self.y[run, :n], expert, world, seed,
            task=task,
        )


def rollout_batch(
    pi: np.ndarray,
    start_states: np.ndarray,
    uniforms: np.ndarray,
    P: np.ndarray | None = None,
    r: np.ndarray | None = None,
    goal_state: int | tuple[int, ...] = PAPER_GAME.empty_index,
) -> Rollouts:
    """Follow ``pi[x, a]`` in the task for every run at once, then cut at the last goal visit.

    ``uniforms[run, t, 0]`` picks the action (inverse CDF of ``pi[x]``),
    ``uniforms[run, t, 1]`` the transition.  ``length[run]`` is the number of
    steps up to and including the last one that lands on ``goal_state`` (one state or
    several; 0 if none).  ``P`` and ``r`` (``r[x]`` or ``R[x, a]``) default to the paper's
    game; ``P`` may be a :class:`~lor_sim.mdp.sparse.SparseModel` (the same draws).
    """
    P = PAPER_GAME.transition_matrix() if P is None else P
    r = PAPER_GAME.reward_vector() if r is None else r
    n_runs, steps = uniforms.shape[:2]
    pi_cdf = np.cumsum(pi, axis=-1)
    sample = next_state_sampler(P)
    x = np.asarray(start_states, dtype=int).copy()
    xs, acts, ys = (np.empty((n_runs, steps), dtype=int) for _ in range(3))
    for t in range(steps):
        a = np.minimum((pi_cdf[x] <= uniforms[:, t, 0:1]).sum(-1), pi.shape[1] - 1)
        y = sample(a, x, uniforms[:, t, 1])
        xs[:, t], acts[:, t], ys[:, t] = x, a, y
        x = y
    hits = ys == goal_state if np.ndim(goal_state) == 0 else np.isin(ys, goal_state)
    length = np.where(hits.any(axis=1), steps - np.argmax(hits[:, ::-1], axis=1), 0)
    return Rollouts(xs, acts, r[xs] if r.ndim == 1 else r[xs, acts], ys, length)


def draw_starts(rngs: list[np.random.Generator], task: Task | None = None, starts: str = "task") -> np.ndarray:
    """A start state per run: from the task's start distribution (the recycling game: uniform
    over the non-empty states, 15 in the paper's), or ``starts="uniform"`` over every
    non-terminal state (:meth:`~lor_sim.task.task.Task.draw_start`)."""
    task = as_task(task)
    return np.array([task.draw_start(rng, starts) for rng in rngs], dtype=int)


def record_demonstration(
    expert: str,
    kind: str,
    seed: int,
    steps: int = DEFAULT_DEMO_STEPS,
    gamma: float = GAMMA,
    suboptimal_prob: float = DEFAULT_SUBOPTIMAL_PROB,
    rng: np.random.Generator | None = None,
    task: Task | None = None,
    starts: str = "task",
) -> Demonstration:
    """One symbolic demonstration of ``kind`` by ``expert`` in ``task`` from ``seed`` (or from
    the Generator ``rng`` when given; ``seed`` is then only recorded), its start drawn as
    :func:`draw_starts` says (``starts``: ``"task"`` or ``"uniform"``, recorded when not the task's)."""
    check_demo_steps(steps, "symbolic")
    task = as_task(task)
    rng = np.random.default_rng(seed) if rng is None else rng
    start = draw_starts([rng], task, starts)
    uniforms = rng.random((1, steps, ROLLOUT_UNIFORMS))
    pi = expert_policy(expert, gamma, suboptimal_prob, task)
    batch = rollout_batch(pi, start, uniforms, task.model(), task.reward, task.goal)
    demo = batch.demonstration(0, kind, expert, seed, task=task)
    if expert == "suboptimal":
        demo.extra["suboptimal_prob"] = suboptimal_prob
    if starts != "task":
        demo.extra["starts"] = starts
    return demo
