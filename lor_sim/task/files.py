"""The task file: a task as ``.npz`` arrays with a small JSON header (:func:`save`, :func:`load`).

Arrays: ``P`` (dense ``P[a, x, y]``; or the CSR parts ``P_indptr``, ``P_indices``, ``P_data``
of a sparse model, row ``a * n_states + x``), ``reward`` (``r[x]`` or ``R[x, a]``), ``start``.
``header`` holds one JSON string::

    {"format": "lor-task", "version": 1, "name": "FrozenLake-v1", "gamma": 0.9,
     "n_actions": 4, "terminal": [5, 7, 11, 12, 15], "goal": [15],
     "states": ["S(0,0)", ...], "actions": ["LEFT", ...], "source": {...}, "notes": [...]}

A task read from a file is known by the sha256 of its content (:func:`content_hash`), so a
demonstration of it names the file's task whatever the file is called or where it lies.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from lor_sim.mdp.sparse import SparseModel
from lor_sim.task.task import Task, TaskError, content_hash

FORMAT = "lor-task"
VERSION = 1


def save(task: Task, path: str | os.PathLike) -> Path:
    """Write ``task`` as a task file, atomically (temp file beside it, then rename)."""
    from lor_sim.io import atomic_write_bytes

    header = {"format": FORMAT, "version": VERSION, "name": task.name, "gamma": task.gamma,
              "n_actions": task.n_actions, "terminal": list(task.terminal), "goal": list(task.goal),
              "states": list(task.states), "actions": list(task.actions), "source": task.source,
              "notes": list(task.notes)}
    arrays = {"reward": np.asarray(task.reward), "start": np.asarray(task.start)}
    P = task.model()
    if isinstance(P, SparseModel):
        arrays.update(P_indptr=P.rows.indptr, P_indices=P.rows.indices, P_data=P.rows.data)
    else:
        arrays["P"] = np.asarray(P)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, header=np.array(json.dumps(header)), **arrays)
    return atomic_write_bytes(path, buffer.getvalue())


def load(path: str | os.PathLike) -> Task:
    """Read and validate a task file; :class:`TaskError` naming the file and what is wrong."""
    from lor_sim.task.sources import from_arrays

    where = str(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except FileNotFoundError:
        raise TaskError(f"{where}: no such task file") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise TaskError(f"{where}: not a task file (.npz with a header): {err}") from None
    try:
        header = json.loads(str(arrays["header"]))
    except KeyError:
        raise TaskError(f"{where}: not a task file: it has no 'header' array") from None
    except json.JSONDecodeError as err:
        raise TaskError(f"{where}: the header is not JSON: {err}") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise TaskError(f"{where}: the header's format is {header.get('format') if isinstance(header, dict) else header!r}, "
                        f"expected {FORMAT!r}")
    if header.get("version") != VERSION:
        raise TaskError(f"{where}: task file version {header.get('version')!r}; this program reads version {VERSION}")
    missing = [k for k in ("gamma", "n_actions", "terminal", "goal", "states", "actions") if k not in header]
    missing += [k for k in ("reward", "start") if k not in arrays]
    if missing:
        raise TaskError(f"{where}: missing field {missing[0]!r}")
    try:
        if "P" in arrays:
            P = arrays["P"]
        else:
            from scipy import sparse

            n_states = len(arrays["start"])
            rows = sparse.csr_array((arrays["P_data"], arrays["P_indices"], arrays["P_indptr"]),
                                    shape=(int(header["n_actions"]) * n_states, n_states))
            P = SparseModel(rows, int(header["n_actions"]))
        reward, start = arrays["reward"], arrays["start"]
        digest = content_hash(P, reward, header["gamma"], start, header["terminal"], header["goal"],
                              header["states"], header["actions"])
        return from_arrays(P, reward, gamma=header["gamma"], start=start, terminal=header["terminal"],
                           goal=header["goal"], states=header["states"], actions=header["actions"],
                           name=str(header.get("name", Path(where).stem)), restart_terminal=False,
                           source={"sha256": digest}, notes=tuple(header.get("notes", ())))
    except KeyError as err:
        raise TaskError(f"{where}: missing array {err.args[0]!r}") from None
    except (TaskError, ValueError, TypeError) as err:
        raise TaskError(f"{where}: {err}") from None
