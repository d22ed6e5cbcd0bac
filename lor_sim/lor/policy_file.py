"""Policy files: a deterministic policy ``policy[x]`` read from JSON.

A policy file is any JSON object with a ``"policy"`` field mapping every state
label to an action name -- what ``lor-sim learn --json`` writes -- or a
``"learnt_policy"`` field (``lor-sim demo``'s report)::

    {"method": "4.2.2", "policy": {"(0, 0)": "TL", "(0, B)": "TR", ...}, ...}

It is the demonstrator ``--expert policy:FILE`` and the policy ``lor-sim render
--policy FILE`` plays.  Anything else raises :class:`PolicyFileError` naming the
file and the field.
"""

from __future__ import annotations

import os

import numpy as np

from lor_sim.task import Task, TaskError, as_task, task_from_record

POLICY_PREFIX = "policy:"
"""``--expert policy:FILE`` names a policy file as the demonstrator."""


class PolicyFileError(ValueError):
    """A policy file is missing, not JSON, or not a policy; the message names the file."""


def load_policy_file(path: str | os.PathLike, task: Task | None = None) -> np.ndarray:
    """``policy[x]``: an action index for each state of ``task``, from a policy file.

    A file that records its game (``"game": {...}``, as ``lor-sim learn`` writes for a game
    other than the paper's) or its task (``"task": {...}``) must record ``task``'s; one
    without either is of the paper's game."""
    from lor_sim.io import read_json_file

    data = read_json_file(path, PolicyFileError)
    policy = data.get("policy", data.get("learnt_policy")) if isinstance(data, dict) else None
    if not isinstance(policy, dict):
        raise PolicyFileError(f"{path}: expected an object with a 'policy' field {{state label: action}}")
    task = as_task(task)
    try:
        recorded = task_from_record(data, str(path), given=task if "task" in data else None)
    except TaskError as err:
        raise PolicyFileError(str(err)) from None
    if recorded != task:
        raise PolicyFileError(f"{path}: the policy is of {recorded.describe()}, not of {task.describe()}")
    out = np.full(task.n_states, -1, dtype=int)
    for label, action in policy.items():
        try:
            out[task.state_index(label)] = task.action_index(action)
        except KeyError as err:
            raise PolicyFileError(f"{path}: field 'policy' entry {label!r}: {err.args[0]}") from None
    if (out < 0).any():
        raise PolicyFileError(f"{path}: field 'policy' has no action for state {task.states[int(np.argmax(out < 0))]}")
    return out


def policy_file_of(expert: str) -> str | None:
    """The file named by an expert ``policy:FILE``, or ``None`` for a named expert."""
    if not expert.startswith(POLICY_PREFIX):
        return None
    path = expert[len(POLICY_PREFIX):]
    if not path:
        raise PolicyFileError(f"expert {expert!r}: give a file after {POLICY_PREFIX!r} (policy:FILE.json)")
    return path
