"""The value types of the command line's options: each turns the command line's text into a value
or raises ``ValueError`` saying what it expected (the parser turns that into one ``error:`` line)."""

from __future__ import annotations

from lor_sim.game.spec import KIND_NAMES, KINDS as OBJECT_KINDS, MAX_SLOTS, MIN_SLOTS
from lor_sim.lor.experts import EXPERT_NAMES
from lor_sim.lor.policy_file import POLICY_PREFIX
from lor_sim.lor.registry import learner



def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise ValueError(f"expected a non-negative integer, got {value}")
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value == 0:
        raise ValueError("expected a positive integer, got 0")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value != value or value == float("inf"):
        raise ValueError(f"expected a positive finite number, got {text}")
    return value


def _unit_interval(text: str, what: str, upper_open: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"expected {what}, got {text!r}") from None
    if not (0.0 <= value < 1.0 if upper_open else 0.0 <= value <= 1.0):
        raise ValueError(f"expected {what}, got {text}")
    return value


def discount(text: str) -> float:
    return _unit_interval(text, "a discount factor in [0, 1)", upper_open=True)


def probability(text: str) -> float:
    return _unit_interval(text, "a probability in [0, 1]", upper_open=False)


def metres(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"expected a length in metres, got {text!r}") from None


def slot_count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a number of slots from {MIN_SLOTS} to {MAX_SLOTS}, got {text!r}") from None
    if not MIN_SLOTS <= value <= MAX_SLOTS:
        raise ValueError(f"expected a number of slots from {MIN_SLOTS} to {MAX_SLOTS}, got {value}")
    return value


def object_kind(text: str) -> str:
    if text not in OBJECT_KINDS:
        raise ValueError(f"unknown object kind {text!r}; expected one of "
                         f"{', '.join(f'{k} ({KIND_NAMES[k]})' for k in OBJECT_KINDS)}")
    return text


def method_id(text: str) -> str:
    """A learner's id: a registered method, or a combination (``4.2.2+4.1.1``), as the registry
    writes it (:func:`lor_sim.lor.registry.learner`)."""
    return learner(text).id


def expert_spec(text: str) -> str:
    """An expert name or ``policy:FILE`` (the file is read when the command runs)."""
    if text in EXPERT_NAMES or (text.startswith(POLICY_PREFIX) and len(text) > len(POLICY_PREFIX)):
        return text
    raise ValueError(f"unknown expert {text!r}; expected one of {', '.join(EXPERT_NAMES)} or {POLICY_PREFIX}FILE")
