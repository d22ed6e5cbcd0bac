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

These are the names of :data:`~lor_sim.game.spec.PAPER_GAME`, the default game; a game of
another size has its own (:class:`~lor_sim.game.spec.Game`).
"""

from __future__ import annotations

from typing import Final

from lor_sim.game.spec import KIND_NAMES, PAPER_GAME

OBJECTS: Final[tuple[str, ...]] = PAPER_GAME.objects
"""Slot contents in index order: empty, large ball, box, small ball."""

OBJECT_NAMES: Final[dict[str, str]] = KIND_NAMES

ACTIONS: Final[tuple[str, ...]] = PAPER_GAME.actions
"""Actions in index order: Touch/Kick/Grasp x Left/Right."""

SLOTS: Final[tuple[str, ...]] = ("left", "right")

N_STATES: Final[int] = PAPER_GAME.n_states
N_ACTIONS: Final[int] = PAPER_GAME.n_actions


def state_label(left: str, right: str) -> str:
    """The printed label of a state, e.g. ``state_label("c", "b") == "(c, b)"``."""
    for slot, obj in (("left", left), ("right", right)):
        if obj not in OBJECTS:
            raise ValueError(
                f"unknown object {obj!r} in the {slot} slot; expected one of {OBJECTS}"
            )
    return f"({left}, {right})"


STATES: Final[tuple[str, ...]] = PAPER_GAME.states
"""The 16 state labels in index order."""

EMPTY_TABLE: Final[str] = STATES[0]
"""The goal state ``(0, 0)``: both slots empty."""

EMPTY_INDEX: Final[int] = 0



def state_index(label: str) -> int:
    """Index of a state label of the paper's game; raises ``KeyError`` naming the label if unknown.

    Accepts the canonical form ``"(c, b)"`` and tolerates missing or extra blanks
    (``"(c,b)"``).
    """
    return PAPER_GAME.state_index(label)


def action_index(name: str) -> int:
    """Index of an action name of the paper's game; raises ``KeyError`` naming the action if unknown."""
    return PAPER_GAME.action_index(name)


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
