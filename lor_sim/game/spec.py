"""The recycling game as data: N slots in a row and the object kinds in play (paper §5, §6).

The paper's game (§5) has two slots and three kinds of object; its §6 says the task is too
small to show what the methods can do.  :class:`Game` poses the same game at any size, with
rules that for two slots are exactly the paper's:

* slots in a row, numbered from the left; each holds nothing (``0``) or one object of a kind
  in play, in the order ``0, B, c, b`` (large ball, box, small ball; a kind may be left out);
* touching a large ball (``B``) empties the whole table;
* grasping a box (``c``) drops it in the container: that slot becomes empty;
* kicking a small ball (``b``) sends it off the table to the left, over the slots on its left:
  the slot becomes empty, unless an object lies on any slot to its left, which blocks the kick
  (two slots: a right kick is blocked by any object on the left);
* every other action changes nothing; from the empty table every action restarts the game in a
  non-empty state drawn uniformly; the reward is +10 at the empty table and -1 elsewhere.

States: ``(K + 1) ** N`` of them, index ``sum_i kind(slot_i) (K + 1) ** (N - 1 - i)`` (two
slots: ``4 * left + right``, the rows of the paper's Tables 2 and 3), labels like ``(B, c, 0)``.
Actions: three per slot, verb-major: ``TL, TR, KL, KR, GL, GR`` for two slots as in the paper,
``T1 .. TN, K1 .. KN, G1 .. GN`` (slots from the left) otherwise.

Arrays follow the package-wide layout: ``P[a, x, y]`` and ``r[x]``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Final

import numpy as np

KINDS: Final[tuple[str, ...]] = ("B", "c", "b")
"""The object kinds of the paper's game, in index order: large ball, box, small ball."""
KIND_NAMES: Final[dict[str, str]] = {"0": "empty", "B": "large ball", "c": "box", "b": "small ball"}
VERBS: Final[tuple[str, ...]] = ("T", "K", "G")
"""Touch, Kick, Grasp: the three actions on every slot."""
MIN_SLOTS, MAX_SLOTS = 1, 6
"""The sizes a game may have: at six slots and the three kinds the game has 4 096 states."""
DENSE_STATES = 64
"""Up to this many states (three slots) :meth:`Game.model` is the dense ``P``; above, sparse (the same
draws: one entry per row but the empty table's, so sampling it is faster from four slots on)."""
GOAL_REWARD = 10.0
STEP_REWARD = -1.0


class GameError(ValueError):
    """A game specification that cannot be played (the message says what is wrong)."""


@dataclass(frozen=True)
class Game:
    """The recycling game with ``slots`` slots and the object ``kinds`` in play (module docstring).

    ``Game()`` is the paper's game, bit for bit: 16 states, ``TL .. GR``.  Its model is built
    once per game and read-only (:meth:`transition_matrix`, :meth:`reward_vector`).
    """

    slots: int = 2
    kinds: tuple[str, ...] = KINDS

    def __post_init__(self) -> None:
        slots = self.slots
        if isinstance(slots, bool) or not isinstance(slots, (int, np.integer)) or not MIN_SLOTS <= slots <= MAX_SLOTS:
            raise GameError(f"slots must be an integer from {MIN_SLOTS} to {MAX_SLOTS}, got {slots!r}")
        kinds = tuple(k for k in self.kinds if k not in ", ") if isinstance(self.kinds, str) else tuple(self.kinds)
        unknown = [k for k in kinds if k not in KINDS]
        if unknown:
            raise GameError(f"unknown object kind {unknown[0]!r}; expected some of {', '.join(KINDS)} "
                            f"({', '.join(f'{k} {KIND_NAMES[k]}' for k in KINDS)})")
        if not kinds:
            raise GameError("a game needs at least one object kind")
        if len(set(kinds)) != len(kinds):
            raise GameError(f"object kinds repeat: {kinds}")
        object.__setattr__(self, "slots", int(slots))
        object.__setattr__(self, "kinds", tuple(k for k in KINDS if k in kinds))

    # ------------------------------------------------------------------ names

    @property
    def is_paper(self) -> bool:
        """Whether this is the paper's game (two slots, the three kinds)."""
        return self == PAPER_GAME

    @property
    def objects(self) -> tuple[str, ...]:
        """A slot's possible contents in index order: ``0`` then the kinds."""
        return ("0",) + self.kinds

    @property
    def slot_names(self) -> tuple[str, ...]:
        """``L, R`` for two slots (the paper's), else ``1 .. N`` from the left."""
        return ("L", "R") if self.slots == 2 else tuple(str(i + 1) for i in range(self.slots))

    @cached_property
    def actions(self) -> tuple[str, ...]:
        """Action names in index order, verb-major: ``TL, TR, KL, KR, GL, GR`` for two slots."""
        return tuple(verb + slot for verb in VERBS for slot in self.slot_names)

    @cached_property
    def states(self) -> tuple[str, ...]:
        """State labels in index order, ``(0, 0), (0, B), ...`` for two slots."""
        return tuple("(" + ", ".join(c) + ")" for c in itertools.product(self.objects, repeat=self.slots))

    @property
    def n_states(self) -> int:
        return len(self.objects) ** self.slots

    @property
    def n_actions(self) -> int:
        return len(VERBS) * self.slots

    @property
    def empty_index(self) -> int:
        """The goal state, the empty table: index 0."""
        return 0

    @property
    def empty_table(self) -> str:
        return self.states[0]

    @property
    def non_empty_states(self) -> tuple[int, ...]:
        """Indices of the non-empty states, over which the game restarts uniformly."""
        return tuple(range(1, self.n_states))

    def describe(self) -> str:
        """``"2 slots, kinds B c b (16 states, 6 actions)"``."""
        return (f"{self.slots} slot{'s' if self.slots != 1 else ''}, kinds {' '.join(self.kinds)} "
                f"({self.n_states} states, {self.n_actions} actions)")

    def to_dict(self) -> dict[str, Any]:
        """The specification as a file records it: ``{"slots": 2, "kinds": ["B", "c", "b"]}``."""
        return {"slots": self.slots, "kinds": list(self.kinds)}

    @cached_property
    def _state_index(self) -> dict[str, int]:
        return {label: i for i, label in enumerate(self.states)}

    @cached_property
    def _action_index(self) -> dict[str, int]:
        return {name: i for i, name in enumerate(self.actions)}

    def _where(self) -> str:
        return "" if self.is_paper else f" in the game of {self.describe()}"

    def state_index(self, label: str) -> int:
        """Index of a state label (``"(c, b)"``, blanks optional); ``KeyError`` naming it if unknown."""
        if not isinstance(label, str):
            raise KeyError(f"state label must be a string like {self.states[-1]!r}, got {label!r}")
        key = label.strip()
        if key not in self._state_index and key.startswith("(") and key.endswith(")"):
            key = "(" + ", ".join(part.strip() for part in key[1:-1].split(",")) + ")"
        try:
            return self._state_index[key]
        except KeyError:
            shown = ", ".join(self.states) if self.n_states <= 64 else f"{self.states[0]} .. {self.states[-1]}"
            raise KeyError(f"unknown state label {label!r}{self._where()}; expected one of {shown}") from None

    def action_index(self, name: str) -> int:
        """Index of an action name; ``KeyError`` naming it if unknown."""
        key = name.strip().upper() if isinstance(name, str) else None
        if key not in self._action_index:
            raise KeyError(f"unknown action {name!r}{self._where()}; expected one of {', '.join(self.actions)}")
        return self._action_index[key]

    def contents(self, state: int | str) -> tuple[str, ...]:
        """The slots' contents, left to right, of a state given by index or label."""
        index = self.state_index(state) if isinstance(state, str) else int(state)
        if not 0 <= index < self.n_states:
            raise KeyError(f"state index {index} out of range 0..{self.n_states - 1}")
        base, out = len(self.objects), []
        for _ in range(self.slots):
            index, digit = divmod(index, base)
            out.append(self.objects[digit])
        return tuple(reversed(out))

    def state_of(self, *contents: str) -> int:
        """Index of the state with the given slot contents, left to right."""
        if len(contents) != self.slots:
            raise KeyError(f"a state of this game has {self.slots} slots, got {len(contents)} contents")
        index = 0
        for slot, obj in zip(self.slot_names, contents):
            if obj not in self.objects:
                raise KeyError(f"unknown object {obj!r} in slot {slot}; expected one of {self.objects}")
            index = index * len(self.objects) + self.objects.index(obj)
        return index

    def verb_and_slot(self, action: int) -> tuple[str, int]:
        """``("K", 1)``: the verb letter and the slot (0 from the left) of an action index."""
        return VERBS[action // self.slots], action % self.slots

    # ------------------------------------------------------------------ rules

    def outcome(self, state: int, action: int) -> int | None:
        """The deterministic next state of ``action`` in a non-empty ``state`` (the rules of the
        module docstring, :meth:`successors`); ``None`` for the empty table, whose successor is
        random (uniform over :attr:`non_empty_states`)."""
        if not 0 <= state < self.n_states or not 0 <= action < self.n_actions:
            raise KeyError(f"state {state} or action {action} out of range (0..{self.n_states - 1}, "
                           f"0..{self.n_actions - 1})")
        nxt = int(self._successors[action, state])
        return None if nxt < 0 else nxt

    @cached_property
    def _successors(self) -> np.ndarray:
        """``next[a, x]``: the rules of the module docstring applied to every pair at once, the
        deterministic successor of every non-empty state (``-1`` at the empty table), in array
        arithmetic so that the largest game takes milliseconds."""
        base, n = len(self.objects), self.n_states
        x = np.arange(n)
        digits = np.stack([(x // base ** (self.slots - 1 - i)) % base for i in range(self.slots)])  # [slot, x]
        code = {k: self.objects.index(k) if k in self.objects else -1 for k in KINDS}
        occupied_left = np.cumsum(digits != 0, axis=0) - (digits != 0)  # objects strictly left of each slot
        nxt = np.empty((self.n_actions, n), dtype=np.int64)
        for a in range(self.n_actions):
            verb, slot = self.verb_and_slot(a)
            here = digits[slot]
            place = base ** (self.slots - 1 - slot)
            if verb == "T":
                nxt[a] = np.where(here == code["B"], self.empty_index, x)
            elif verb == "G":
                nxt[a] = np.where(here == code["c"], x - here * place, x)
            else:
                nxt[a] = np.where((here == code["b"]) & (occupied_left[slot] == 0), x - here * place, x)
        nxt[:, self.empty_index] = -1
        nxt.flags.writeable = False
        return nxt

    def successors(self) -> np.ndarray:
        """``next[a, x]``: :meth:`outcome` for every pair at once (``-1`` at the empty table)."""
        return self._successors

    @cached_property
    def _model(self) -> np.ndarray:
        n = self.n_states
        P = np.zeros((self.n_actions, n, n))
        non_empty = list(self.non_empty_states)
        P[:, self.empty_index, non_empty] = 1.0 / len(non_empty)
        nxt = self._successors
        a, x = np.meshgrid(np.arange(self.n_actions), np.asarray(non_empty), indexing="ij")
        P[a, x, nxt[a, x]] = 1.0
        P.flags.writeable = False
        return P

    @cached_property
    def _reward(self) -> np.ndarray:
        r = np.full(self.n_states, STEP_REWARD)
        r[self.empty_index] = GOAL_REWARD
        r.flags.writeable = False
        return r

    def restart_distribution(self) -> np.ndarray:
        """``P[a, empty, :]`` for every action: the restart, uniform over :attr:`non_empty_states`."""
        restart = np.zeros(self.n_states)
        restart[list(self.non_empty_states)] = 1.0 / (self.n_states - 1)
        return restart

    @cached_property
    def _sparse(self):
        from lor_sim.mdp.sparse import SparseModel

        return SparseModel.from_successors(self._successors, {self.empty_index: self.restart_distribution()})

    def model(self):
        """The model the learners sample and plan with: the dense ``P[a, x, y]`` up to
        :data:`DENSE_STATES` states, else :meth:`sparse_model` (the same moves, the same draws)."""
        return self.transition_matrix() if self.n_states <= DENSE_STATES else self.sparse_model()

    def sparse_model(self):
        """The same model as a :class:`~lor_sim.mdp.sparse.SparseModel` (one entry per row but
        the empty table's), for games too large for the dense ``P`` (six slots: 2.4 GB)."""
        return self._sparse

    def transition_matrix(self) -> np.ndarray:
        """``P[a, x, y]``: the game's transition probabilities (read-only, built once per game)."""
        return self._model

    def reward_vector(self) -> np.ndarray:
        """``r[x]``: +10 at the empty table, -1 elsewhere (read-only)."""
        return self._reward


PAPER_GAME: Final[Game] = Game()
"""The paper's game (§5): two slots, the large ball, the box and the small ball."""


def game_from_dict(data: Any, source: str = "<game>") -> Game:
    """The game a file records (``{"slots": N, "kinds": [...]}``); :class:`GameError` naming
    ``source`` if it cannot be played."""
    if not isinstance(data, dict):
        raise GameError(f"{source}: field 'game' must be an object like {PAPER_GAME.to_dict()}, got {data!r}")
    unexpected = sorted(set(data) - {"slots", "kinds"})
    if unexpected:
        raise GameError(f"{source}: field 'game' has an unexpected field {unexpected[0]!r}")
    kinds = data.get("kinds", list(KINDS))
    if not isinstance(kinds, list) or not all(isinstance(k, str) for k in kinds):
        raise GameError(f"{source}: field 'game.kinds' must be a list of kind letters, got {kinds!r}")
    try:
        return Game(data.get("slots", 2), tuple(kinds))
    except GameError as err:
        raise GameError(f"{source}: field 'game': {err}") from None
