"""The classification of §4.3 and §6 as data: which imitation-like behaviour each method models.

Each entry says which kind of demonstration the method reads (§4.1 (i)-(iv),
§4.2 (i)-(ii)), what the learner is assumed to know beforehand, how the
demonstration enters learning, and the behaviour of §2 it models.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class MethodEntry:
    method: str
    name: str
    behaviour: str
    demo_kind: str
    knows: tuple[str, ...]
    uses_demo_as: str
    true_imitation: bool
    section: str
    why: str

    def to_dict(self) -> dict:
        out = asdict(self)
        out["knows"] = list(self.knows)
        return out


TAXONOMY: tuple[MethodEntry, ...] = (
    MethodEntry(
        "4.1.1", "sequence of states", "emulation", "states", ("reward", "model"), "initial Q",
        False, "4.1, 4.3",
        "replicates the effect of the demonstrator's actions: Q0 from the value of the observed Markov chain",
    ),
    MethodEntry(
        "4.1.2", "sequence of state-action pairs", "stimulus enhancement", "state-actions", ("reward",),
        "initial Q", False, "4.1, 4.3",
        "biases exploration towards the observed actions: Q0(x_i, a_i) = 1",
    ),
    MethodEntry(
        "4.1.3", "sequence of transition triplets", "contextual learning", "transitions", ("reward",),
        "model", False, "4.1, 4.3",
        "improves the model of the world from observed transitions, then plans with the known reward",
    ),
    MethodEntry(
        "4.1.4", "sequence of transition-reward tuples", "contextual learning with response facilitation",
        "transition-rewards", ("reward",), "initial Q", False, "4.1, 4.3",
        "replays observed transitions and rewards through Q-learning: learns consequences and their worth",
    ),
    MethodEntry(
        "4.2.1", "sequence of states (goal state)", "emulation", "states", ("model",), "reward",
        False, "4.2, 4.3",
        "takes the last observed state as the goal: two demonstrations with one end state give one task",
    ),
    MethodEntry(
        "4.2.2", "transition triplets (Bayesian IRL)", "true imitation", "transitions", ("model",), "reward",
        True, "4.2, 4.4",
        "infers the reward behind the whole demonstration; the likelihood and confidence are an imitation metric",
    ),
)
"""Methods 4.1.1-4.2.2 in the paper's order.  For 4.2.2 the model may also be
estimated from the demonstration (Table 3, "No Model"), leaving ``knows`` empty."""

BEHAVIOUR = {entry.method: entry.behaviour for entry in TAXONOMY}

PURE_RL_BEHAVIOUR = "trial and error"
"""Pure RL sees no demonstration: it is the baseline, not an imitation-like behaviour."""
VARIANTS = {
    "4.2.2:state": ("4.2.2", "r(x)", "true imitation"),
    "4.2.2:state-action": ("4.2.2", "r(x, a)", "true imitation at the action level"),
}
"""Method names with an option (the reward of 4.2.2): the method, what the label adds,
and the behaviour.  §6: with a state reward LOR cannot easily tell action-level from
program-level learning; a reward ``r(x, a)`` learns at the action level."""


def behaviour_of(method: str) -> str:
    """The behaviour class of a method name (``4.1.2``, ``4.2.2:state-action``, ``pure-rl``)."""
    if method == "pure-rl":
        return PURE_RL_BEHAVIOUR
    if method in VARIANTS:
        return VARIANTS[method][2]
    if method not in BEHAVIOUR:
        raise ValueError(f"unknown method {method!r}; expected pure-rl, one of {', '.join(BEHAVIOUR)} "
                         f"or {', '.join(VARIANTS)}")
    return BEHAVIOUR[method]


def method_label(method: str) -> str:
    """A short name for a caption: ``Pure RL``, ``4.1.2``, ``4.2.2 r(x)``, ``4.2.2 r(x, a)``."""
    if method == "pure-rl":
        return "Pure RL"
    if method in VARIANTS:
        base, extra, _ = VARIANTS[method]
        return f"{base} {extra}"
    behaviour_of(method)  # validates
    return f"{method} r(x)" if method == "4.2.2" else method


def caption_of(method: str) -> str:
    """``"4.2.1: emulation"``: the method and its behaviour class, for a tile or a row."""
    return f"{method_label(method)}: {behaviour_of(method)}"


def taxonomy_json() -> dict:
    """``{"methods": [{"method", "behaviour", "demo_kind", "knows", "uses_demo_as", ...}]}``."""
    return {"methods": [entry.to_dict() for entry in TAXONOMY]}


def taxonomy_markdown() -> str:
    lines = [
        "| method | demonstration | knows | demonstration enters as | behaviour | true imitation |",
        "|---|---|---|---|---|---|",
    ]
    for e in TAXONOMY:
        lines.append(
            f"| {e.method} | {e.demo_kind} | {', '.join(e.knows) or 'nothing'} | {e.uses_demo_as} "
            f"| {e.behaviour} | {'yes' if e.true_imitation else 'no'} |"
        )
    return "\n".join(lines)
