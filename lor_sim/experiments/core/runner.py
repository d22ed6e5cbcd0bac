"""Deterministic, resumable work over local processes or a Ray cluster.

A long command (``estimate-model``, ``reproduce --world physics``, a sweep) is a set of
independent *units*, each with a string key and a JSON-serialisable result that depends
only on the key (its randomness is seeded from the key, never from the order of work).
:func:`run_units` runs the missing ones on an executor chosen by name
(:mod:`lor_sim.experiments.core.executors`: ``local`` -- this process or ``workers``
processes -- or ``ray``) with a progress bar, and after each batch rewrites a checkpoint
file atomically.  With ``resume=True`` a checkpoint left by an interrupted run is read
back and only the missing units run, so the final result is the same as an
uninterrupted run's, whatever the worker count or executor.  Checkpoints are named by
:func:`checkpoint_path` and removed, once the result is written, by :func:`remove_checkpoint`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Sequence

from lor_sim.experiments.core import executors
from lor_sim.io import atomic_write_json

CHECKPOINT_FORMAT = "lor-checkpoint"


class CheckpointError(ValueError):
    """A checkpoint file is unreadable or belongs to another run."""


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def checkpoint_path(output: str | Path) -> Path:
    """The checkpoint of the run whose result is ``output``: ``OUTPUT.partial.json`` beside it.

    The one naming scheme of checkpoints.  A command that writes one file keeps its
    partial results beside it (``estimate-model --json model.json``:
    ``model.json.partial.json``, the CLI's documented default for ``--checkpoint``); a run
    of several stages in one folder names each stage's result there
    (``checkpoint_path(out_dir / "table1")``: ``out_dir/table1.partial.json``).
    """
    return Path(f"{output}.partial.json")


def remove_checkpoint(path: str | Path | None) -> None:
    """The run finished and its result is safe (written): its checkpoint goes.

    Call it after the result is written, never before (an interrupted write must leave the
    partial results to resume from).  ``None`` (a run without a checkpoint) and a missing
    file are no-ops."""
    if path is not None:
        Path(path).unlink(missing_ok=True)


def finish_study(data: dict, *, folder: Path, name: str, json: Path | None, checkpoint: Path | None,
                 finding: Callable[[dict], str], markdown: Callable[[dict], str],
                 figure: Callable[[dict, Path], Path]) -> dict:
    """A study's result made whole, in the order that loses nothing: its ``finding`` and ``markdown``
    written from its numbers, its figure drawn to ``folder/NAME.png`` (``figure``: the path), the
    result written to ``json`` if given, and only then its checkpoint removed."""
    data["finding"] = finding(data)
    data["markdown"] = markdown(data)
    data["figure"] = str(figure(data, Path(folder) / f"{name}.png"))
    if json is not None:
        atomic_write_json(json, data)
    remove_checkpoint(checkpoint)
    return data


def load_checkpoint(path: Path, signature: dict) -> dict[str, Any]:
    """Results saved by an earlier run with the same ``signature`` (``{}`` if none)."""
    path = Path(path)
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise CheckpointError(f"{path}: unreadable checkpoint ({err}); delete it to start afresh") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT or not isinstance(data.get("results"), dict):
        raise CheckpointError(f"{path}: not a lor_sim checkpoint; delete it to start afresh")
    if data.get("signature") != signature:
        raise CheckpointError(
            f"{path}: checkpoint of a different run (saved {data.get('signature')}, now {signature}); "
            "delete it or drop --resume"
        )
    return data["results"]


def save_checkpoint(path: Path, signature: dict, results: dict[str, Any]) -> None:
    atomic_write_json(path, {"format": CHECKPOINT_FORMAT, "signature": signature, "results": results})


def check_positive_integers(**settings) -> None:
    """``ValueError`` naming the first setting that is not a positive integer (booleans refused)."""
    for name, value in settings.items():
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")


def run_units(
    keys: Sequence[str],
    work: Callable[[str], Any],
    *,
    workers: int = 1,
    checkpoint: Path | None = None,
    signature: dict | None = None,
    resume: bool = False,
    progress: bool = True,
    description: str = "runs",
    checkpoint_every: int = 1,
    executor: str = "local",
    ray_address: str | None = None,
) -> dict[str, Any]:
    """Results of ``work(key)`` for every key, in key order.

    ``work`` must be a module-level function (or a ``functools.partial`` of one): it
    is sent to worker processes.  ``executor`` is ``"local"`` or ``"ray"``
    (``ray_address``: ``None`` starts a local instance of ``workers`` CPUs, ``"auto"``
    or ``HOST:PORT`` joins a cluster); see :mod:`lor_sim.experiments.core.executors`.
    Without ``resume`` an existing checkpoint is overwritten.
    """
    from tqdm import tqdm

    signature = signature or {}
    done: dict[str, Any] = {}
    if checkpoint is not None and resume:
        done = {k: v for k, v in load_checkpoint(checkpoint, signature).items() if k in set(keys)}
    todo = [k for k in keys if k not in done]
    executors.check_executor(executor, ray_address)
    results = executors.run(executor, work, todo, workers, ray_address) if todo else iter(())
    bar = tqdm(total=len(keys), initial=len(keys) - len(todo), desc=description, unit="run", disable=not progress)
    since_save = 0
    try:
        for key, value in results:
            done[key] = value
            bar.update()
            since_save += 1
            if checkpoint is not None and since_save >= checkpoint_every:
                save_checkpoint(checkpoint, signature, done)
                since_save = 0
    finally:
        if hasattr(results, "close"):
            results.close()  # cancels what is still in flight
        bar.close()
        if checkpoint is not None and since_save:
            save_checkpoint(checkpoint, signature, done)
    return {k: done[k] for k in keys}
