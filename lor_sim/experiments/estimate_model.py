"""The recycling game's transition model estimated from the physics (paper §5).

Every state x and action a is played ``rollouts`` times from jittered starts in
:class:`lor_sim.sim.RecyclingScene`; the outcomes are tallied into
``counts[a][x][y]`` and normalised into ``P[a][x][y]`` (the package's ``P[a, x, y]``
layout).  A non-empty pair *matches* when its most frequent physics outcome is the
symbolic game's outcome (``lor_sim.game.rules.outcome``, used here for comparison
only); the 90 non-empty pairs are scored.  From the empty table the rollouts
sample the physics restart.

Rollout ``(x, a, k)`` draws its jitter from ``SeedSequence([seed, x, a, k])``, so the
result is the same whatever the number of worker processes.  A rollout that
faults (divergence, or an end state with no honest label) counts in ``faults``
and towards no outcome.

The 96 pairs are the units of :func:`lor_sim.experiments.runner.run_units`: with a
``checkpoint`` path the outcomes so far are rewritten atomically after every pair,
and ``resume=True`` reads them back and plays only the missing pairs, so an
interrupted run resumed gives the same JSON as an uninterrupted one.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from lor_sim.game.labels import ACTIONS, EMPTY_INDEX, N_ACTIONS, N_STATES, STATES, state_index
from lor_sim.game.rules import NON_EMPTY_STATES, outcome

_SCENE = None


def _scene():
    global _SCENE
    if _SCENE is None:
        from lor_sim.sim import RecyclingScene

        _SCENE = RecyclingScene(seed=0)
    return _SCENE


def _rollout_batch(seed: int, x: int, a: int, rollouts: int) -> tuple[int, int, list[int]]:
    """Outcome indices (-1 for a fault) of ``rollouts`` plays of action a from state x."""
    from lor_sim.sim.faults import PhysicsFault

    scene = _scene()
    results = []
    for k in range(rollouts):
        scene.seed(np.random.default_rng(np.random.SeedSequence([seed, x, a, k])))
        try:
            scene.arrange(STATES[x])
            results.append(state_index(scene.execute(ACTIONS[a])))
        except PhysicsFault:
            results.append(-1)
    return x, a, results


def pair_key(x: int, a: int) -> str:
    """The runner's key of the unit that plays action ``a`` from state ``x``: ``"x,a"``."""
    return f"{x},{a}"


def _rollout_unit(seed: int, rollouts: int, key: str) -> list[int]:
    """One runner unit: the outcomes of pair ``key`` (module level: sent to workers)."""
    x, a = (int(part) for part in key.split(","))
    return _rollout_batch(seed, x, a, rollouts)[2]


def _check_unit(key: str, results, rollouts: int, checkpoint) -> None:
    """Refuse a checkpointed unit that no run of ``rollouts`` rollouts could have written."""
    from lor_sim.experiments.runner import CheckpointError

    pairs = {pair_key(x, a) for x in range(N_STATES) for a in range(N_ACTIONS)}
    if key not in pairs or not isinstance(results, list) or len(results) != rollouts or any(
            type(y) is not int or not -1 <= y < N_STATES for y in results):
        raise CheckpointError(f"{checkpoint}: unit {key!r} should hold {rollouts} outcomes in "
                              f"-1..{N_STATES - 1}, holds {results!r}; delete it to start afresh")


def checkpoint_signature(rollouts: int, seed: int) -> dict:
    """What a checkpoint must match to be resumed: rollouts, seed and the scene's hash."""
    from lor_sim.sim.world import asset_hash

    return {"command": "estimate-model", "rollouts": int(rollouts), "seed": int(seed),
            "model_hash": asset_hash()}


def estimate_model(rollouts: int, seed: int = 0, workers: int = 1,
                   progress: bool = True, checkpoint: str | Path | None = None,
                   resume: bool = False, executor: str = "local",
                   ray_address: str | None = None) -> dict:
    """Runs every state x action ``rollouts`` times and tallies the physics outcomes.

    Returns the JSON-ready dict ``{"rollouts", "counts": [a][x][y], "P": [a][x][y],
    "agreement": {"pairs", "mode_matches", "success_rate"}, "per_action_success":
    {"TL": f, ...}, "faults", "mismatches", "jitter_m", "seed", "mujoco_version",
    "model_hash"}``.  ``success_rate`` is the fraction of the non-empty rollouts
    whose outcome is the symbolic one.

    ``checkpoint``: a JSON file rewritten atomically after every pair with the
    outcomes so far; with ``resume=True`` a checkpoint of the same rollouts, seed
    and scene is read back and only the missing pairs are played (one of another
    run raises :class:`~lor_sim.experiments.runner.CheckpointError`).
    """
    if rollouts < 1:
        raise ValueError(f"rollouts must be at least 1, got {rollouts}")
    from lor_sim.sim.grounding import JITTER  # chooses the GL backend, then MuJoCo
    from lor_sim.sim.world import asset_hash

    import mujoco

    from lor_sim.experiments import executors
    from lor_sim.experiments.runner import load_checkpoint, run_units

    keys = [pair_key(x, a) for x in range(N_STATES) for a in range(N_ACTIONS)]
    if resume and checkpoint is not None:  # refuse a bad checkpoint before any work
        for key, results in load_checkpoint(Path(checkpoint), checkpoint_signature(rollouts, seed)).items():
            _check_unit(key, results, rollouts, checkpoint)
    executors.start(executor, workers, ray_address)  # a missing extra or cluster: before any work
    outcomes = run_units(
        keys, functools.partial(_rollout_unit, seed, rollouts), workers=workers,
        checkpoint=None if checkpoint is None else Path(checkpoint),
        signature=checkpoint_signature(rollouts, seed), resume=resume, progress=progress,
        description="estimate-model", executor=executor, ray_address=ray_address)
    counts = np.zeros((N_ACTIONS, N_STATES, N_STATES), dtype=int)
    faults = np.zeros((N_ACTIONS, N_STATES), dtype=int)
    for key, results in outcomes.items():
        _check_unit(key, results, rollouts, checkpoint)
        x, a = (int(part) for part in key.split(","))
        for y in results:
            if y < 0:
                faults[a, x] += 1
            else:
                counts[a, x, y] += 1

    totals = counts.sum(axis=2, keepdims=True)
    P = np.divide(counts, totals, out=np.zeros(counts.shape), where=totals > 0)
    matches, successes, trials = 0, 0, 0
    per_action = {}
    mismatches = []
    for a, name in enumerate(ACTIONS):
        good = 0
        for x in NON_EMPTY_STATES:
            expected = outcome(x, a)
            good += int(counts[a, x, expected])
            if totals[a, x, 0] and int(np.argmax(counts[a, x])) == expected:
                matches += 1
            else:
                mismatches.append({"state": STATES[x], "action": name,
                                   "expected": STATES[expected],
                                   "counts": {STATES[y]: int(c) for y, c in
                                              enumerate(counts[a, x]) if c},
                                   "faults": int(faults[a, x])})
        per_action[name] = float(good / (rollouts * len(NON_EMPTY_STATES)))
        successes += good
        trials += rollouts * len(NON_EMPTY_STATES)
    return {
        "rollouts": rollouts,
        "counts": counts.tolist(),
        "P": P.tolist(),
        "agreement": {"pairs": len(NON_EMPTY_STATES) * N_ACTIONS, "mode_matches": matches,
                      "success_rate": float(successes / trials)},
        "per_action_success": per_action,
        "faults": faults.tolist(),
        "mismatches": mismatches,
        "restart_counts": counts[:, EMPTY_INDEX].sum(axis=0).tolist(),
        "jitter_m": JITTER,
        "seed": seed,
        "mujoco_version": mujoco.__version__,
        "model_hash": asset_hash(),
    }


class ModelFileError(ValueError):
    """A model file (``estimate-model --json`` output) is malformed; says the file and field."""


def check_model_data(data, source: str = "<model>") -> np.ndarray:
    """Validate ``estimate_model``'s JSON document; return its ``P[a, x, y]``.

    Raises :class:`ModelFileError` naming ``source``, the field and, for ``P`` and
    ``counts``, the action and state of the first bad row.
    """
    def fail(message: str) -> ModelFileError:
        return ModelFileError(f"{source}: {message}")

    if not isinstance(data, dict):
        raise fail(f"expected a JSON object at the top level, got {type(data).__name__}")
    for key in ("rollouts", "seed", "P", "counts", "model_hash"):
        if key not in data:
            raise fail(f"missing field {key!r}")
    for key in ("rollouts", "seed"):
        if type(data[key]) is not int or data[key] < (1 if key == "rollouts" else 0):
            raise fail(f"field {key!r} must be a {'positive' if key == 'rollouts' else 'non-negative'} "
                       f"integer, got {data[key]!r}")
    if not isinstance(data["model_hash"], str):
        raise fail(f"field 'model_hash' must be a string, got {data['model_hash']!r}")
    shape = (N_ACTIONS, N_STATES, N_STATES)
    arrays = {}
    for key in ("P", "counts"):
        try:
            value = np.array(data[key], dtype=float)
        except (TypeError, ValueError):
            raise fail(f"field {key!r} must be nested lists of numbers [a][x][y]") from None
        if value.shape != shape:
            raise fail(f"field {key!r} has shape {value.shape}, expected {shape} ([a][x][y])")
        arrays[key] = value
    P, counts = arrays["P"], arrays["counts"]
    for key, bad in (("P", ~np.isfinite(P) | (P < 0) | (P > 1)),
                     ("counts", ~np.isfinite(counts) | (counts < 0) | (counts != np.round(counts)))):
        if bad.any():
            a, x, y = (int(i) for i in np.argwhere(bad)[0])
            value = float((P if key == "P" else counts)[a, x, y])
            raise fail(f"field {key!r} [{ACTIONS[a]}][{STATES[x]}][{STATES[y]}] is {value!r}: "
                       + ("a probability must be finite, in [0, 1]" if key == "P" else
                          "a count must be a non-negative integer"))
    sums = P.sum(axis=2)
    bad = (np.abs(sums - 1) > 1e-6) & (sums != 0)
    if bad.any():
        a, x = (int(i) for i in np.argwhere(bad)[0])
        raise fail(f"field 'P' row [{ACTIONS[a]}][{STATES[x]}] sums to {sums[a, x]:.6g}, not 1 (or 0: no outcome)")
    return P


def load_model_file(path) -> tuple[np.ndarray, dict]:
    """Read and validate a model file written by ``lor-sim estimate-model --json``: ``(P, data)``."""
    from lor_sim.io import read_json_file

    data = read_json_file(path, ModelFileError)
    return check_model_data(data, str(path)), data
