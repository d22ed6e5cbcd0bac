"""The physics-estimated transition model, cached in a file (``reproduce --world physics``).

Where a method of the paper assumes the model is known (Method 4.1.1's ``Q0``, the
world a model-based learner samples, Method 4.2.1 with value iteration, Method 4.2.2
with a model), the physics experiments use ``P[a, x, y]`` estimated from the robot by
:func:`lor_sim.experiments.tables.model.estimate_model`, never the game's rules.

The estimate costs ``96 x rollouts`` primitives (about 45 s for the default 20
rollouts on two processes), so it is kept in a JSON file: ``estimate_model``'s whole
output.  A cached file is used only when its *signature* -- rollout count, seed,
``model_hash`` (sha256 of the scene's XML, :func:`lor_sim.sim.asset_hash`) and the
world (placement jitter, randomisation and its ranges,
:func:`lor_sim.sim.scene.world_signature`) -- matches the request; otherwise the
model is estimated again and the file rewritten atomically.  Editing the scene
therefore invalidates every cache, and a randomised model never reuses a nominal
one's file (nor the other way round).

Pairs whose rollouts all faulted have no outcome: their row of ``P`` is made a
self-loop ("the action changed nothing"), the game's own rule for an action that
does nothing, so every row is a distribution a learner can sample.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from lor_sim.io import atomic_write_json

DEFAULT_ROLLOUTS = 20
"""Physics rollouts per state and action behind the cached model."""
DEFAULT_CACHE_DIR = Path("renders/physics")
SIGNATURE_FIELDS = ("rollouts", "seed", "model_hash", "jitter_m", "randomize", "variation_ranges", "slot_radius_m")


def default_model_path(rollouts: int = DEFAULT_ROLLOUTS, seed: int = 0, folder: Path = DEFAULT_CACHE_DIR,
                       jitter: float | None = None, randomize: bool = False) -> Path:
    """``renders/physics/model_K{rollouts}_seed{seed}.json``; a jitter other than the
    default adds ``_jitter{mm}mm``, randomisation ``_randomized``."""
    from lor_sim.sim.scene import JITTER

    name = f"model_K{rollouts}_seed{seed}"
    if jitter is not None and float(jitter) != JITTER:
        name += f"_jitter{1000 * float(jitter):g}mm"
    if randomize:
        name += "_randomized"
    return Path(folder) / f"{name}.json"


def model_signature(rollouts: int, seed: int, jitter: float | None = None, randomize: bool = False) -> dict:
    """What a cached model must match to be reused: rollouts, seed and the world
    (the scene's hash, the jitter, the randomisation)."""
    from lor_sim.sim.scene import scene_jitter, world_signature

    return {"rollouts": int(rollouts), "seed": int(seed), **world_signature(scene_jitter(jitter), randomize)}


@dataclass(frozen=True)
class PhysicsModel:
    """``P[a, x, y]`` estimated from the robot, with ``estimate_model``'s report.

    ``rebuilt`` says whether this call estimated it (else it was read from ``path``);
    ``seconds`` is the time the call took (estimate or read).
    """

    P: np.ndarray
    data: dict
    path: Path
    rebuilt: bool
    seconds: float

    @property
    def signature(self) -> dict:
        return {k: self.data[k] for k in SIGNATURE_FIELDS}

    def summary(self) -> dict:
        """The JSON-ready description a table carries (no counts, no timing)."""
        out = {**self.signature, "path": str(self.path)}
        for key in ("agreement", "per_action_success", "mismatches"):
            if key in self.data:
                out[key] = self.data[key]
        if "faults" in self.data:
            out["faulted_rollouts"] = int(np.sum(self.data["faults"]))
        return out


def sampleable_model(P: np.ndarray) -> np.ndarray:
    """``P`` with every all-zero row (no outcome observed) replaced by a self-loop."""
    P = np.array(P, dtype=float)
    empty = P.sum(axis=2) == 0
    a, x = np.nonzero(empty)
    P[a, x, x] = 1.0
    return P


def _read_cache(path: Path, signature: dict) -> dict | None:
    """The cached model, ``None`` if there is none or it was made for another signature.

    A file that exists but is not a valid model (truncated, hand-edited) raises
    :class:`~lor_sim.experiments.tables.model.ModelFileError` naming the file and
    field rather than being silently overwritten.
    """
    from lor_sim.experiments.tables.model import load_model_file

    if not path.exists():
        return None
    _, data = load_model_file(path)
    if any(data.get(k) != v for k, v in signature.items()):
        return None
    return data


def load_or_estimate_model(
    path: Path | None = None,
    rollouts: int = DEFAULT_ROLLOUTS,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
    estimate: Callable[..., dict] | None = None,
    jitter: float | None = None,
    randomize: bool = False,
    executor: str = "local",
    ray_address: str | None = None,
) -> PhysicsModel:
    """The physics model of ``rollouts`` rollouts per pair from ``seed``, cached at ``path``.

    ``path`` defaults to :func:`default_model_path`.  The cache is reused only when
    its rollouts, seed and world match (module docstring); otherwise
    ``estimate(rollouts=, seed=, workers=, progress=, jitter=, randomize=, executor=, ray_address=)`` (default
    :func:`~lor_sim.experiments.tables.model.estimate_model`) runs and the file is
    rewritten atomically.
    """
    if estimate is None:
        from lor_sim.experiments.tables.model import estimate_model as estimate
    from lor_sim.sim.scene import scene_jitter

    jitter = scene_jitter(jitter)
    path = default_model_path(rollouts, seed, jitter=jitter, randomize=randomize) if path is None else Path(path)
    start = time.perf_counter()
    signature = model_signature(rollouts, seed, jitter, randomize)
    data = _read_cache(path, signature)
    rebuilt = data is None
    if rebuilt:
        data = estimate(rollouts=rollouts, seed=seed, workers=workers, progress=progress, jitter=jitter,
                        randomize=randomize, executor=executor, ray_address=ray_address)
        for key, value in signature.items():
            if data.get(key) != value:
                raise ValueError(f"estimate_model returned {key} = {data.get(key)!r}, asked for {value!r}")
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, data)
    P = sampleable_model(np.asarray(data["P"], dtype=float))
    return PhysicsModel(P, data, path, rebuilt, time.perf_counter() - start)
