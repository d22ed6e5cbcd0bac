"""What the API's functions share: the :class:`Report` they return, the checks of their outputs
and the reading of their demonstration, game and task arguments."""

from __future__ import annotations

import os
from pathlib import Path

PathLike = str | os.PathLike


class Report(dict):
    """A command's result: the dict its ``--json`` writes; ``text`` is what it prints."""

    def __init__(self, data: dict | None = None, text: str = ""):
        super().__init__(data or {})
        self.text = text

    def __repr__(self) -> str:
        return f"Report({dict.__repr__(self)})"


def writable(path: PathLike | None) -> Path | None:
    if path is None:
        return None
    from lor_sim.io import check_writable

    return check_writable(path)


def finish(data: dict, text: str, json: Path | None) -> Report:
    """Write ``data`` to ``json`` (if given) atomically; the text says where it went."""
    if json is not None:
        from lor_sim.io import atomic_write_json

        atomic_write_json(json, data)
        text = f"{text}\nwrote {json}" if text else f"wrote {json}"
    return Report(data, text)


def demonstration_of(demo, task=None):
    """A ``Demonstration`` from a path, a parsed demonstration dict, or itself; ``task`` (a
    :class:`~lor_sim.task.task.Task`) resolves a demonstration of a task file and is checked
    against any other task's."""
    from lor_sim.lor.demonstration import Demonstration, demonstration_from_dict, load_demonstration

    if isinstance(demo, Demonstration):
        return demo
    if isinstance(demo, dict):
        return demonstration_from_dict(demo, task=task)
    return load_demonstration(demo, task)


def resolve_task(task, slots=None, kinds=None, demo=None):
    """The task a command works on: ``task`` (a ``--task`` string, a ``Task`` or a ``Game``) when
    given, else the recycling game of ``slots`` and ``kinds`` (:func:`game_of`); one ``ValueError``
    when both are given."""
    from lor_sim.task import as_task, parse_task

    if task is None:
        return as_task(game_of(slots, kinds, demo))
    from lor_sim.game.spec import KINDS

    if (slots is not None and slots != 2) or (kinds is not None and tuple(kinds) != KINDS):
        raise ValueError("give `task` or `slots`/`kinds`, not both (`task='recycling:slots=N'` poses the game)")
    return parse_task(task) if isinstance(task, str) else as_task(task)


def policy_table(policy: dict[str, str]) -> str:
    width = max(7, *(len(label) for label in policy))
    return "\n".join(f"  {label:{width}s} {action}" for label, action in policy.items())


# ------------------------------------------------------------------ the game and its learners


def game_of(slots, kinds, demo=None):
    """The game of ``slots`` and ``kinds``, each ``None`` taken from the demonstration's game (else
    the paper's); the learner refuses a demonstration of another game
    (:func:`lor_sim.lor.methods.task_of`).  A demonstration of another task than a recycling game
    stands for its own task."""
    from lor_sim.game.spec import PAPER_GAME, Game

    if demo is not None and demo.task.game is None:
        if slots is not None or kinds is not None:
            raise ValueError(f"the demonstration is of {demo.task.describe()}; `slots` and `kinds` pose the "
                             f"recycling game")
        return demo.task
    base = PAPER_GAME if demo is None else demo.game
    return Game(base.slots if slots is None else slots, base.kinds if kinds is None else tuple(kinds))
