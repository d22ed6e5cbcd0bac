"""Names of the recycling game's states and actions (paper §5, Table 2).

A state is the pair ``(left, right)`` of slot contents, each one of

* ``0`` -- the slot is empty,
* ``B`` -- a large ball,
* ``c`` -- a box (the paper's "cube"),
* ``b`` -- a small ball.

The state index is ``4 * left + right`` with the slot contents in the order
``0, B, c, b``, so the 16 states run ``(0, 0), (0, B), (0, c), (0, b), (B, 0), ...,
(b, b)`` exactly as the rows of the paper's Tables 2 and 3.  The actions are
``TL, TR, KL, KR, GL, GR`` (Touch/Kick/Grasp x Left/Right) in that order.

This module is the single source of these names; everything else reads them from
here.
"""

from __future__ import annotations

from typing import Final

OBJECTS: Final[tuple[str, ...]] = ("0", "B", "c", "b")
"""Slot contents in index order: empty, large ball, box, small ball."""

OBJECT_NAMES: Final[dict[str, str]] = {
    "0": "empty",
    "B": "large ball",
    "c": "box",
    "b": "small ball",
}

ACTIONS: Final[tuple[str, ...]] = ("TL", "TR", "KL", "KR", "GL", "GR")
"""Actions in index order: Touch/Kick/Grasp x Left/Right."""

SLOTS: Final[tuple[str, ...]] = ("left", "right")

N_STATES: Final[int] = len(OBJECTS) ** 2
N_ACTIONS: Final[int] = len(ACTIONS)


def state_label(left: str, right: str) -> str:
    """The printed label of a state, e.g. ``state_label("c", "b") == "(c, b)"``."""
    for slot, obj in (("left", left), ("right", right)):
        if obj not in OBJECTS:
            raise ValueError(
                f"unknown object {obj!r} in the {slot} slot; expected one of {OBJECTS}"
            )
    return f"({left}, {right})"


STATES: Final[tuple[str, ...]] = tuple(
    state_label(left, right) for left in OBJECTS for right in OBJECTS
)
"""The 16 state labels in index order."""

EMPTY_TABLE: Final[str] = STATES[0]
"""The goal state ``(0, 0)``: both slots empty."""

EMPTY_INDEX: Final[int] = 0

_STATE_INDEX: Final[dict[str, int]] = {label: i for i, label in enumerate(STATES)}
_ACTION_INDEX: Final[dict[str, int]] = {name: i for i, name in enumerate(ACTIONS)}


def state_index(label: str) -> int:
    """Index of a state label; raises ``KeyError`` naming the label if unknown.

    Accepts the canonical form ``"(c, b)"`` and tolerates missing or extra blanks
    (``"(c,b)"``).
    """
    if not isinstance(label, str):
        raise KeyError(f"state label must be a string like '(c, b)', got {label!r}")
    key = label.strip()
    if key not in _STATE_INDEX:
        compact = key.replace(" ", "")
        if len(compact) == 5 and compact[0] == "(" and compact[2] == "," and compact[4] == ")":
            key = f"({compact[1]}, {compact[3]})"
    try:
        return _STATE_INDEX[key]
    except KeyError:
        raise KeyError(
            f"unknown state label {label!r}; expected one of {', '.join(STATES)}"
        ) from None


def action_index(name: str) -> int:
    """Index of an action name; raises ``KeyError`` naming the action if unknown."""
    if not isinstance(name, str) or name.strip().upper() not in _ACTION_INDEX:
        raise KeyError(f"unknown action {name!r}; expected one of {', '.join(ACTIONS)}")
    return _ACTION_INDEX[name.strip().upper()]


def slots_of(state: int | str) -> tuple[str, str]:
    """The ``(left, right)`` slot contents of a state given by index or label."""
    index = state_index(state) if isinstance(state, str) else int(state)
    if not 0 <= index < N_STATES:
        raise KeyError(f"state index {index} out of range 0..{N_STATES - 1}")
    return OBJECTS[index // len(OBJECTS)], OBJECTS[index % len(OBJECTS)]


def state_of(left: str, right: str) -> int:
    """Index of the state with the given slot contents."""
    state_label(left, right)  # validates
    return OBJECTS.index(left) * len(OBJECTS) + OBJECTS.index(right)
