"""A task named in one string (``--task``) or recorded in a file (a demonstration's ``task``).

Strings: ``gym:ENV_ID`` or ``gym:ENV_ID:key=value,key=value`` (values ``true``/``false``,
numbers, or text: ``gym:FrozenLake-v1:map_name=8x8,is_slippery=false``), a task file
``FILE.npz`` (:mod:`lor_sim.task.files`), or ``recycling`` / ``recycling:slots=3,kinds=cb``
for the recycling game.

Records (:func:`task_from_record`): a file of the recycling game records ``game`` (or nothing:
the paper's game), a Gymnasium task ``{"gym": id, "kwargs": {...}}``, a task of arrays or a
task file ``{"sha256": ...}``, which only the task itself can resolve: the reader must be
given it, and its hash is checked.
"""

from __future__ import annotations

from typing import Any

from lor_sim.game.spec import PAPER_GAME, Game, GameError, game_from_dict
from lor_sim.task.task import Task, TaskError


def _value(text: str) -> Any:
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    if lowered in ("none", "null"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text.strip()


def _arguments(text: str, spec: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        key, eq, value = part.partition("=")
        if not eq or not key.strip().isidentifier():
            raise TaskError(f"`task` {spec!r}: {part!r} is not key=value (e.g. map_name=8x8,is_slippery=false)")
        out[key.strip()] = _value(value)
    return out


def parse_task(spec: str) -> Task:
    """The task a ``--task`` string names (module docstring); :class:`TaskError` saying what
    does not parse."""
    from lor_sim.task.files import load
    from lor_sim.task.sources import from_game, from_gymnasium

    if not isinstance(spec, str) or not spec.strip():
        raise TaskError(f"`task` must name a task (gym:ENV_ID[:key=value,...], FILE.npz or recycling), got {spec!r}")
    spec = spec.strip()
    head, _, rest = spec.partition(":")
    if head == "gym":
        env_id, _, args = rest.partition(":")
        if not env_id:
            raise TaskError(f"`task` {spec!r}: no env id after 'gym:' (e.g. gym:FrozenLake-v1)")
        kwargs = _arguments(args, spec)
        gamma = kwargs.pop("gamma", None)
        return from_gymnasium(env_id, **kwargs) if gamma is None else from_gymnasium(env_id, gamma=gamma, **kwargs)
    if head == "recycling":
        kwargs = _arguments(rest, spec)
        unknown = sorted(set(kwargs) - {"slots", "kinds"})
        if unknown:
            raise TaskError(f"`task` {spec!r}: the recycling game takes slots and kinds, not {unknown[0]!r}")
        try:
            return from_game(Game(kwargs.get("slots", 2), tuple(str(kwargs.get("kinds", "Bcb")))))
        except GameError as err:
            raise TaskError(f"`task` {spec!r}: {err}") from None
    if spec.endswith(".npz"):
        return load(spec)
    raise TaskError(f"`task` {spec!r} does not parse: expected gym:ENV_ID[:key=value,...], a task file FILE.npz, "
                    f"or recycling[:slots=N]")


def task_record(task: Task) -> dict[str, Any]:
    """What a demonstration or policy file records of its task: nothing for the paper's game,
    ``{"game": ...}`` for another recycling game, ``{"task": source}`` otherwise."""
    if task.game is not None:
        return {} if task.game.is_paper else {"game": task.game.to_dict()}
    return {"task": task.to_dict()}


def task_from_record(data: dict, source: str, given: Task | None = None) -> Task:
    """The task a file records (:func:`task_record`), checked against ``given`` when a reader was
    handed one; :class:`TaskError` naming ``source`` otherwise."""
    from lor_sim.task.sources import from_game, from_gymnasium

    if "task" in data and "game" in data:
        raise TaskError(f"{source}: a file records either 'game' or 'task', not both")
    if "task" not in data:
        try:
            game = game_from_dict(data["game"], source) if "game" in data else PAPER_GAME
        except GameError as err:
            raise TaskError(str(err)) from None
        recorded = from_game(game)
    else:
        record = data["task"]
        if not isinstance(record, dict):
            raise TaskError(f"{source}: field 'task' must be an object, got {record!r}")
        if "gym" in record:
            kwargs = record.get("kwargs", {})
            if not isinstance(kwargs, dict):
                raise TaskError(f"{source}: field 'task.kwargs' must be an object, got {kwargs!r}")
            gamma = record.get("gamma")
            try:
                recorded = (from_gymnasium(record["gym"], **kwargs) if gamma is None
                            else from_gymnasium(record["gym"], gamma=gamma, **kwargs))
            except TaskError as err:
                raise TaskError(f"{source}: field 'task': {err}") from None
        elif "sha256" in record:
            if given is None:
                raise TaskError(f"{source}: the file is of a task given as a file or arrays (sha256 "
                                f"{str(record['sha256'])[:12]}…); pass that task (--task FILE.npz)")
            if given.source != record:
                raise TaskError(f"{source}: the file is of another task (sha256 {str(record['sha256'])[:12]}…) "
                                f"than {given.describe()} given")
            return given
        else:
            raise TaskError(f"{source}: field 'task' names no source (expected 'gym' or 'sha256'), got {record!r}")
    if given is not None and given != recorded:
        raise TaskError(f"{source}: the file is of {recorded.describe()}, not of {given.describe()} given")
    return recorded
