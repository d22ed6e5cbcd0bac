"""The methods, once: every learner's id, the demonstration it reads, its behaviour class (§4.3, §6).

One :class:`Method` per learner the commands accept: ``pure-rl`` (the baseline), the
paper's Methods 4.1.1-4.2.2 and the variant ``4.2.2:state-action`` (Method 4.2.2 with
a reward ``r(x, a)``, §6's action level).  Each says which kind of demonstration the
method reads (§4.1 (i)-(iv), §4.2 (i)-(ii)), what the learner knows beforehand, how
the demonstration enters learning, and the behaviour of §2 it models.  The CLI's
choices, the API, the comparison, the demo and the taxonomy table all read
:data:`REGISTRY`; the learners themselves are dispatched by :func:`lor_sim.lor.methods.learn`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Method:
    id: str
    name: str
    behaviour: str
    demo_kind: str | None
    """The demonstration kind the method reads; ``None``: none (pure RL)."""
    knows: tuple[str, ...]
    uses_demo_as: str
    true_imitation: bool
    section: str
    why: str
    task: str
    """``"known"``: Q-learning from an informed ``Q0`` (§4.1); ``"unknown"``: a reward is built (§4.2)."""
    label: str
    """A short name for a caption or a table row."""
    base: str = ""
    """The paper's method this id runs (itself, unless it is a variant)."""
    reward: str = "state"
    """Method 4.2.2: what the inferred reward depends on, ``r(x)`` or ``r(x, a)``."""

    @property
    def paper(self) -> bool:
        """One of the paper's six methods (a row of the taxonomy)."""
        return self.id == self.base and self.id != "pure-rl"

    def to_dict(self) -> dict:
        return {"method": self.id, "name": self.name, "behaviour": self.behaviour, "demo_kind": self.demo_kind,
                "knows": list(self.knows), "uses_demo_as": self.uses_demo_as, "true_imitation": self.true_imitation,
                "section": self.section, "why": self.why}


def _method(id: str, *args, base: str | None = None, **kwargs) -> Method:
    return Method(id, *args, base=base or id, **kwargs)


METHODS: tuple[Method, ...] = (
    _method("pure-rl", "trial and error", "trial and error", None, ("reward",), "nothing", False, "3",
            "sees no demonstration: the baseline, not an imitation-like behaviour", task="known", label="Pure RL"),
    _method("4.1.1", "sequence of states", "emulation", "states", ("reward", "model"), "initial Q", False,
            "4.1, 4.3", "replicates the effect of the demonstrator's actions: Q0 from the value of the observed "
            "Markov chain", task="known", label="4.1.1"),
    _method("4.1.2", "sequence of state-action pairs", "stimulus enhancement", "state-actions", ("reward",),
            "initial Q", False, "4.1, 4.3", "biases exploration towards the observed actions: Q0(x_i, a_i) = 1",
            task="known", label="4.1.2"),
    _method("4.1.3", "sequence of transition triplets", "contextual learning", "transitions", ("reward",),
            "model", False, "4.1, 4.3",
            "improves the model of the world from observed transitions, then plans with the known reward",
            task="known", label="4.1.3"),
    _method("4.1.4", "sequence of transition-reward tuples", "contextual learning with response facilitation",
            "transition-rewards", ("reward",), "initial Q", False, "4.1, 4.3",
            "replays observed transitions and rewards through Q-learning: learns consequences and their worth",
            task="known", label="4.1.4"),
    _method("4.2.1", "sequence of states (goal state)", "emulation", "states", ("model",), "reward", False,
            "4.2, 4.3", "takes the last observed state as the goal: two demonstrations with one end state give one "
            "task", task="unknown", label="4.2.1"),
    _method("4.2.2", "transition triplets (Bayesian IRL)", "true imitation", "transitions", ("model",), "reward",
            True, "4.2, 4.4", "infers the reward behind the whole demonstration; the likelihood and confidence are "
            "an imitation metric", task="unknown", label="4.2.2 r(x)"),
    _method("4.2.2:state-action", "transition triplets (Bayesian IRL over r(x, a))",
            "true imitation at the action level", "transitions", ("model",), "reward", True, "4.2, 6",
            "infers a reward of state and action: two actions with one effect get different rewards (§6: "
            "action-level learning)", task="unknown", label="4.2.2 r(x, a)", base="4.2.2", reward="state-action"),
)
"""Every learner, in the paper's order.  For 4.2.2 the model may also be estimated from
the demonstration (Table 3, "No Model"), leaving ``knows`` empty."""

REGISTRY: dict[str, Method] = {m.id: m for m in METHODS}
METHOD_IDS: tuple[str, ...] = tuple(REGISTRY)
"""Every id a command takes (``compare --methods``, ``demo --method``)."""
LEARNERS: tuple[str, ...] = tuple(m.id for m in METHODS if m.id == m.base)
"""The ids ``learn --method`` takes (the variant is ``learn --method 4.2.2 --reward state-action``)."""
KNOWN_TASK_METHODS: tuple[str, ...] = tuple(m.id for m in METHODS if m.task == "known")
"""Pure RL and Methods 4.1.1-4.1.4: Q-learning from ``Q0``, the rows of Table 1."""
TAXONOMY: tuple[Method, ...] = tuple(m for m in METHODS if m.paper)


def method(id: str) -> Method:
    """The :class:`Method` of ``id``, or ``ValueError`` naming the ids there are."""
    if id not in REGISTRY:
        raise ValueError(f"unknown method {id!r}; expected one of {', '.join(METHOD_IDS)}")
    return REGISTRY[id]


def behaviour_of(id: str) -> str:
    """The behaviour class of a method (``4.1.2``, ``4.2.2:state-action``, ``pure-rl``)."""
    return method(id).behaviour


def method_label(id: str) -> str:
    """A short name for a caption: ``Pure RL``, ``4.1.2``, ``4.2.2 r(x)``, ``4.2.2 r(x, a)``."""
    return method(id).label


def caption_of(id: str) -> str:
    """``"4.2.1: emulation"``: the method and its behaviour class, for a tile or a row."""
    return f"{method_label(id)}: {behaviour_of(id)}"


def taxonomy_json() -> dict:
    """``{"methods": [{"method", "behaviour", "demo_kind", "knows", "uses_demo_as", ...}]}``."""
    return {"methods": [entry.to_dict() for entry in TAXONOMY]}


def taxonomy_markdown(methods: tuple[Method, ...] = TAXONOMY) -> str:
    """The taxonomy table: the paper's six methods, or any ``methods`` (``METHODS``: every id)."""
    lines = [
        "| method | demonstration | knows | demonstration enters as | behaviour | true imitation |",
        "|---|---|---|---|---|---|",
    ]
    for e in methods:
        lines.append(
            f"| {e.id} | {e.demo_kind or 'none'} | {', '.join(e.knows) or 'nothing'} | {e.uses_demo_as} "
            f"| {e.behaviour} | {'yes' if e.true_imitation else 'no'} |"
        )
    return "\n".join(lines)
