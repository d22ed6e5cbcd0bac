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

from lor_sim.game.spec import PAPER_GAME, Game, GameError, game_from_dict

POLICY_PREFIX = "policy:"
"""``--expert policy:FILE`` names a policy file as the demonstrator."""


class PolicyFileError(ValueError):
    """A policy file is missing, not JSON, or not a policy; the message names the file."""


def load_policy_file(path: str | os.PathLike, game: Game = PAPER_GAME) -> np.ndarray:
    """``policy[x]``: an action index for each state of ``game``, from a policy file.

    A file that records its game (``"game": {...}``, as ``lor-sim learn`` writes for a game
    other than the paper's) must record ``game``; one without is of the paper's game."""
    from lor_sim.io import read_json_file

    data = read_json_file(path, PolicyFileError)
    policy = data.get("policy", data.get("learnt_policy")) if isinstance(data, dict) else None
    if not isinstance(policy, dict):
        raise PolicyFileError(f"{path}: expected an object with a 'policy' field {{state label: action}}")
    try:
        recorded = game_from_dict(data["game"], str(path)) if "game" in data else PAPER_GAME
    except GameError as err:
        raise PolicyFileError(str(err)) from None
    if recorded != game:
        raise PolicyFileError(f"{path}: the policy is of the game of {recorded.describe()}, "
                              f"not of the game of {game.describe()}")
    out = np.full(game.n_states, -1, dtype=int)
    for label, action in policy.items():
        try:
            out[game.state_index(label)] = game.action_index(action)
        except KeyError as err:
            raise PolicyFileError(f"{path}: field 'policy' entry {label!r}: {err.args[0]}") from None
    if (out < 0).any():
        raise PolicyFileError(f"{path}: field 'policy' has no action for state {game.states[int(np.argmax(out < 0))]}")
    return out


def policy_file_of(expert: str) -> str | None:
    """The file named by an expert ``policy:FILE``, or ``None`` for a named expert."""
    if not expert.startswith(POLICY_PREFIX):
        return None
    path = expert[len(POLICY_PREFIX):]
    if not path:
        raise PolicyFileError(f"expert {expert!r}: give a file after {POLICY_PREFIX!r} (policy:FILE.json)")
    return path
