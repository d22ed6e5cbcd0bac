"""The methods, once: every learner's id, the demonstration it reads, its behaviour class (§4.3, §6).

One :class:`Method` per learner the commands accept: ``pure-rl`` (the baseline), the
paper's Methods 4.1.1-4.2.2 and the variant ``4.2.2:state-action`` (Method 4.2.2 with
a reward ``r(x, a)``, §6's action level).  Each says which kind of demonstration the
method reads (§4.1 (i)-(iv), §4.2 (i)-(ii)), what the learner knows beforehand, how
the demonstration enters learning, and the behaviour of §2 it models.  The CLI's
choices, the API, the comparison, the demo and the taxonomy table all read
:data:`REGISTRY`; the learners themselves are dispatched by :func:`lor_sim.lor.methods.learn`.

Methods in combination (§6: "each of them can be exploited individually or in combination"):
a :class:`Combination` takes one thing per slot -- its reward (inferred by 4.2.1 or 4.2.2, or the
known one), its initial Q (from 4.1.1-4.1.4 computed with that reward, or zero), its model (the
task's, or estimated from the demonstration's transitions as 4.1.3 does) -- and learns by
Q-learning in the world from that ``Q0``, the reward it holds replacing the world's.  An id such
as ``4.2.2+4.1.1`` or ``4.2.2:model-free`` is read by :func:`learner` (see :func:`parse_combination`
for the grammar); :data:`COMBINATIONS` are the ones ``lor-sim methods`` lists.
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


def method(id: str) -> "Method | Combination":
    """The :class:`Method` of ``id``, or the :class:`Combination` it names (``4.2.2+4.1.1``), or
    ``ValueError`` saying what is wrong with it and which ids there are."""
    return learner(id)


def learner(id: str) -> "Method | Combination":
    """:func:`method`: a registered id, else a combination (:func:`parse_combination`)."""
    if not isinstance(id, str):
        raise ValueError(f"a method id is a string, not {type(id).__name__}")
    if id in REGISTRY:
        return REGISTRY[id]
    if "+" not in id and ":" not in id:
        raise ValueError(f"unknown method {id!r}; expected one of {', '.join(METHOD_IDS)}, or a combination "
                         f"REWARD+START[:FLAG] such as 4.2.2+4.1.1 (lor-sim methods lists them)")
    return parse_combination(id)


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


def combinations_json() -> dict:
    """``{"grammar": ..., "combinations": [...]}``: the combinations of :data:`COMBINATIONS` (§6)."""
    return {"grammar": GRAMMAR, "combinations": [combination.to_dict() for combination in COMBINATIONS]}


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


def combinations_markdown(combinations: "tuple[Combination, ...] | None" = None) -> str:
    """The combinations' table (§6), and the grammar of their ids."""
    return ("Methods in combination (§6): " + GRAMMAR + "\n\n"
            + taxonomy_markdown(COMBINATIONS if combinations is None else combinations))


# ------------------------------------------------------------------ methods in combination

REWARD_SOURCES: tuple[str, ...] = ("4.2.1", "4.2.2", "4.2.2:state-action")
"""Where a combination's reward comes from, besides the known reward (``"known"``)."""
START_SOURCES: tuple[str, ...] = ("4.1.1", "4.1.2", "4.1.3", "4.1.4")
"""Where its initial Q comes from, besides ``"zero"``."""
COMBINATION_MODELS: tuple[str, ...] = ("estimated", "known")
FLAGS: dict[str, str] = {
    "model-free": "learn in the world by Q-learning (implied by a start; needed by an id of one part)",
    "estimated-model": "the model is estimated from the demonstration's transitions (4.1.3's): the default "
                       "with an inferred reward",
    "known-model": "the task's model is known (4.2.2 infers on it, 4.1.1 values its chain on it)",
}
GRAMMAR = ("an id is REWARD+START[:FLAG], REWARD one of 4.2.1, 4.2.2, 4.2.2:state-action (or none: the "
           "known reward), START one of 4.1.1-4.1.4, FLAG one of model-free, estimated-model, known-model; "
           "REWARD:model-free learns from Q0 = 0.  Every combination learns by Q-learning in the world from its "
           "Q0, with the reward it holds in place of the world's; the success measured is the world's.")


@dataclass(frozen=True)
class Combination:
    """One learner made of parts (§6): ``reward`` (:data:`REWARD_SOURCES` or ``"known"``),
    ``start`` (:data:`START_SOURCES` or ``"zero"``), ``model`` (:data:`COMBINATION_MODELS`).
    It has the attributes of a :class:`Method` that the commands read."""

    reward: str
    start: str
    model: str

    base = "combined"
    section = "6"
    paper = False

    @property
    def task(self) -> str:
        """``"known"`` with the known reward, else ``"unknown"`` (as :attr:`Method.task`)."""
        return "known" if self.reward == "known" else "unknown"

    @property
    def id(self) -> str:
        parts = [p for p in (self.reward, self.start) if p not in ("known", "zero")]
        flags = ["model-free"] if self.start == "zero" else []
        if self.model != self.default_model and self.uses_model:
            flags.append(f"{self.model}-model")
        return "+".join(parts) + "".join(f":{flag}" for flag in flags)

    @property
    def default_model(self) -> str:
        return "known" if self.reward == "known" else "estimated"

    @property
    def uses_model(self) -> bool:
        """Whether a model enters a part: 4.2.2's inference, or 4.1.1's value of the chain."""
        return self.reward.startswith("4.2.2") or self.start == "4.1.1"

    @property
    def reward_kind(self) -> str:
        """Method 4.2.2's reward: ``"state"`` (``r(x)``) or ``"state-action"`` (``r(x, a)``)."""
        return "state-action" if self.reward.endswith(":state-action") else "state"

    @property
    def fields(self) -> tuple[str, ...]:
        """The demonstration's fields the parts read, in the order of a step."""
        need = set()
        if self.reward.startswith("4.2.2"):
            need |= {"x", "a"} if self.model == "known" else {"x", "a", "y"}
        elif self.reward == "4.2.1":
            need |= {"x"}  # its last state: a path's, or a triplet's y
        need |= {"4.1.1": {"x"}, "4.1.2": {"x", "a"}, "4.1.3": {"x", "a", "y"},
                 "4.1.4": {"x", "a", "y"} | ({"r"} if self.reward == "known" else set()), "zero": set()}[self.start]
        if self.uses_model and self.model == "estimated":
            need |= {"x", "a", "y"}
        if self.reward == "4.2.1" and "a" in need:
            need |= {"y"}  # the last state shown: a path's last x, else the last triplet's y
        return tuple(f for f in ("x", "a", "r", "y") if f in need)

    @property
    def demo_kind(self) -> str:
        """The poorest demonstration kind that has every field the parts read."""
        from lor_sim.lor.demonstration import KIND_FIELDS

        return next(kind for kind, fields in KIND_FIELDS.items() if set(self.fields) <= set(fields))

    @property
    def knows(self) -> tuple[str, ...]:
        return (("reward",) if self.reward == "known" else ()) + (("model",) if self.model == "known" else ())

    @property
    def uses_demo_as(self) -> str:
        parts = [] if self.reward == "known" else ["reward"]
        parts += [] if self.start == "zero" else ["initial Q"]
        parts += ["model"] if self.uses_model and self.model == "estimated" else []
        return ", ".join(parts)

    @property
    def true_imitation(self) -> bool:
        return self.reward.startswith("4.2.2")

    @property
    def behaviour(self) -> str:
        what = "the known task" if self.reward == "known" else REGISTRY[self.reward].behaviour
        if self.start == "zero":
            return f"{what} for what to do, trial and error from Q0 = 0 for how"
        return f"{what} for what to do, {REGISTRY[self.start].behaviour} for where to start, trial and error for how"

    @property
    def label(self) -> str:
        return self.id.replace("4.2.2:state-action", "4.2.2 r(x, a)")

    @property
    def name(self) -> str:
        return f"combination: {self.behaviour}"

    @property
    def why(self) -> str:
        return ("the demonstration says what to do and where to start; trial and error in the world says how "
                "(§6)")

    def to_dict(self) -> dict:
        return {"method": self.id, "name": self.name, "behaviour": self.behaviour, "demo_kind": self.demo_kind,
                "knows": list(self.knows), "uses_demo_as": self.uses_demo_as, "true_imitation": self.true_imitation,
                "section": self.section, "why": self.why, "reward_source": self.reward, "start": self.start,
                "model": self.model, "fields": list(self.fields)}


def parse_combination(id: str) -> "Combination | Method":
    """The learner an id of parts names (:data:`GRAMMAR`), or ``ValueError`` saying which part is
    wrong: an unknown part or flag, two rewards, two starts, a flag on no part that reads it.  A
    combination that is one of the registered methods (``4.1.1:known-model``) is that method."""
    rewards, starts, models, model_free = [], [], [], False
    for token in id.split("+"):
        name, *flags = token.split(":")
        if "state-action" in flags:
            if name != "4.2.2":
                raise ValueError(f"{id!r}: ':state-action' belongs to 4.2.2, not to {name!r}")
            flags.remove("state-action")
            name = "4.2.2:state-action"
        for flag in flags:
            if flag not in FLAGS:
                raise ValueError(f"{id!r}: unknown flag {flag!r}; the flags are {', '.join(FLAGS)}")
            if flag == "model-free":
                model_free = True
            else:
                models.append(flag.split("-")[0])
        if name in REWARD_SOURCES:
            rewards.append(name)
        elif name in START_SOURCES:
            starts.append(name)
        elif name == "pure-rl":
            raise ValueError(f"{id!r}: pure-rl is a learner of its own, not a part (a combination without a "
                             "start learns from Q0 = 0: REWARD:model-free)")
        else:
            raise ValueError(f"{id!r}: unknown part {name!r}; the parts are {', '.join(REWARD_SOURCES)} (a reward) "
                             f"and {', '.join(START_SOURCES)} (an initial Q)")
    if len(rewards) > 1:
        raise ValueError(f"{id!r}: two reward sources ({', '.join(rewards)}); a combination takes one")
    if len(starts) > 1:
        raise ValueError(f"{id!r}: two initial Qs ({', '.join(starts)}); a combination takes one")
    if len(set(models)) > 1:
        raise ValueError(f"{id!r}: both a known and an estimated model")
    if not starts and not model_free:
        raise ValueError(f"{id!r}: a combination needs a start (REWARD+4.1.x) or ':model-free' (REWARD:model-free: "
                         "Q-learning from Q0 = 0)")
    reward, start = (rewards or ["known"])[0], (starts or ["zero"])[0]
    if reward == "known" and start == "zero":
        raise ValueError(f"{id!r}: neither a reward source nor a start: that is pure-rl")
    combination = Combination(reward, start, "known" if reward == "known" else "estimated")
    if models:
        if not combination.uses_model:
            raise ValueError(f"{id!r}: no part of it reads a model (4.2.2 and 4.1.1 do), so ':{models[0]}-model' "
                             "changes nothing")
        combination = Combination(reward, start, models[0])
    if reward == "known" and combination.model == "known":
        return REGISTRY[start]  # the paper's own method
    return combination


COMBINATIONS: tuple[Combination, ...] = tuple(
    Combination(reward, start, "estimated") for reward in REWARD_SOURCES for start in (*START_SOURCES, "zero"))
"""The combinations ``lor-sim methods`` lists: each reward source with each start (and with none,
``REWARD:model-free``), neither the reward nor the model known."""
