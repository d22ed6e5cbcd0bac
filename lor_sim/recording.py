"""Continuous recordings of physics episodes: one ``.npz`` file (no pickle), laid out like a
Minari episode.

Arrays (``T`` control steps):

* ``observations``   ``[T + 1, nstate]`` -- MuJoCo's integration state
  (``mj_getState(..., mjSTATE_INTEGRATION)``) before each control step and after the last;
* ``actions``        ``[T, nu + 3 nmocap]`` -- the inputs of each control step: the
  actuator controls, then the mocap bodies' positions (the table's sweeper);
* ``jumps``          ``[J]`` -- control steps before which the state was set directly
  (objects placed or parked at a restart, fallen objects collected): replay restores
  ``observations[t]`` there and integrates everywhere else;
* ``rewards``, ``terminations``, ``truncations`` ``[T]`` -- Minari's per-step fields (the
  game's reward is granted at primitive boundaries, so it sits on a primitive's first
  control step; the game has no terminal state and a recording ends by truncation);
* ``primitive_start``, ``primitive_end`` ``[K]`` -- control-step indices of each of the
  ``K`` primitives: primitive ``k`` runs over steps ``[start, end)``;
* ``primitive_state``, ``primitive_next_state`` ``[K]`` -- the abstract state read before
  and after it (indices into the 16 labels), ``primitive_action`` ``[K]`` its action index;
* ``primitive_game`` ``[K]`` -- the game number (games end at the empty table);
* ``variation_start`` ``[V]`` -- control steps from which a physical variation is in
  force (:class:`lor_sim.sim.randomization.Variation`: the first at step 0, then one
  per randomised game; each is set at a jump), and its factors ``variation_mass``,
  ``variation_friction``, ``variation_size`` ``[V, objects]`` and
  ``variation_actuator_gain`` ``[V, actuators]``; replay applies each before its step,
  so a randomised episode replays bit for bit;
* ``viewing`` (optional, a JSON string) -- the scene's viewing conditions
  (:class:`lor_sim.sim.appearance.ViewingConditions`: lights, camera poses, object
  colours) when they are not the nominal ones; replay renders its video in them.

Metadata (scalars and strings, stored as 0-d arrays): ``format`` (``lor-trajectory``),
``version``, ``model_sha256`` (hash of the compiled model's XML), ``mujoco_version``,
``control_dt``, ``physics_steps_per_control``, ``seed``, ``expert``, ``phase``.

Loading checks every field and raises :class:`TrajectoryError` naming the file and field.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lor_sim.game.spec import Game
from lor_sim.io import atomic_path

FORMAT = "lor-trajectory"
VERSION = 2
"""Version 2 added the variation arrays; version 1 files (nominal physics) still load."""
VARIATION_FIELDS = ("mass", "friction", "size", "actuator_gain")


class TrajectoryError(ValueError):
    """A trajectory file is malformed; the message names the file and the field."""


@dataclass
class Recording:
    """An episode as it is recorded (see the module docstring for the fields)."""

    model_sha256: str
    mujoco_version: str
    control_dt: float
    physics_steps_per_control: int
    seed: int
    expert: str = ""
    phase: str = "demonstration"
    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    primitive_start: list[int] = field(default_factory=list)
    primitive_end: list[int] = field(default_factory=list)
    primitive_state: list[int] = field(default_factory=list)
    primitive_next_state: list[int] = field(default_factory=list)
    primitive_action: list[int] = field(default_factory=list)
    primitive_game: list[int] = field(default_factory=list)
    jumps: list[int] = field(default_factory=list)
    variations: list[tuple[int, dict]] = field(default_factory=list)
    """``(control step, Variation.to_dict())`` from which each variation is in force."""
    viewing: dict | None = None
    """The scene's ``ViewingConditions.to_dict()``; ``None`` for the nominal look."""
    slots: int = 2
    """The table's size (the scene is rebuilt with it); stored only when it is not the paper's 2."""
    _pending_reward: float = 0.0

    @property
    def n_steps(self) -> int:
        return len(self.actions)

    def begin_primitive(self, state: int, action: int, game: int, reward: float) -> None:
        self.primitive_start.append(self.n_steps)
        self.primitive_state.append(int(state))
        self.primitive_action.append(int(action))
        self.primitive_game.append(int(game))
        self._pending_reward = float(reward)

    def end_primitive(self, next_state: int) -> None:
        start = self.primitive_start[-1]
        self.primitive_end.append(self.n_steps)
        self.primitive_next_state.append(int(next_state))
        if self.n_steps > start:
            self.rewards[start] += self._pending_reward

    def arrays(self) -> dict[str, np.ndarray]:
        if len(self.observations) != self.n_steps + 1:
            raise TrajectoryError(
                f"recording has {len(self.observations)} states for {self.n_steps} steps; "
                "the initial state must be recorded first"
            )
        T = self.n_steps
        return {
            "format": np.array(FORMAT),
            "version": np.array(VERSION),
            "model_sha256": np.array(self.model_sha256),
            "mujoco_version": np.array(self.mujoco_version),
            "control_dt": np.array(float(self.control_dt)),
            "physics_steps_per_control": np.array(int(self.physics_steps_per_control)),
            "seed": np.array(int(self.seed)),
            "expert": np.array(self.expert),
            "phase": np.array(self.phase),
            "observations": np.stack(self.observations),
            "actions": np.stack(self.actions) if T else np.zeros((0, 0)),
            "rewards": np.array(self.rewards, dtype=np.float64),
            "terminations": np.zeros(T, dtype=bool),
            "truncations": np.eye(1, T, T - 1, dtype=bool)[0] if T else np.zeros(0, dtype=bool),
            "primitive_start": np.array(self.primitive_start, dtype=np.int64),
            "primitive_end": np.array(self.primitive_end, dtype=np.int64),
            "primitive_state": np.array(self.primitive_state, dtype=np.int64),
            "primitive_next_state": np.array(self.primitive_next_state, dtype=np.int64),
            "primitive_action": np.array(self.primitive_action, dtype=np.int64),
            "primitive_game": np.array(self.primitive_game, dtype=np.int64),
            "jumps": np.array(self.jumps, dtype=np.int64),
            **self._variation_arrays(),
            **({} if self.viewing is None else {"viewing": np.array(json.dumps(self.viewing))}),
            **({} if self.slots == 2 else {"slots": np.array(int(self.slots))}),
        }

    def _variation_arrays(self) -> dict[str, np.ndarray]:
        out = {"variation_start": np.array([t for t, _ in self.variations], dtype=np.int64)}
        for name in VARIATION_FIELDS:
            rows = [v[name] for _, v in self.variations]
            out[f"variation_{name}"] = np.array(rows, dtype=np.float64) if rows else np.zeros((0, 0))
        return out


def save_recording(recording: Recording, path: str | os.PathLike) -> Path:
    """Write the recording as a compressed ``.npz`` atomically."""
    path = Path(path)
    if path.suffix != ".npz":
        raise TrajectoryError(f"{path}: a trajectory file must end in .npz")
    arrays = recording.arrays()
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
    return path


@dataclass(frozen=True)
class Trajectory:
    """A loaded, validated trajectory (arrays as in the module docstring)."""

    path: str
    meta: dict
    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    primitive_start: np.ndarray
    primitive_end: np.ndarray
    primitive_state: np.ndarray
    primitive_next_state: np.ndarray
    primitive_action: np.ndarray
    primitive_game: np.ndarray
    jumps: np.ndarray
    variations: tuple[tuple[int, dict], ...] = ()
    """``(control step, factors by field)``, as :attr:`Recording.variations`."""
    viewing: dict | None = None
    """The recorded viewing conditions (parsed JSON), or ``None`` for the nominal look."""

    @property
    def n_primitives(self) -> int:
        return len(self.primitive_start)


_META = {
    "format": str,
    "version": int,
    "model_sha256": str,
    "mujoco_version": str,
    "control_dt": float,
    "physics_steps_per_control": int,
    "seed": int,
    "expert": str,
    "phase": str,
}
_INT_ARRAYS = ("primitive_start", "primitive_end", "primitive_state", "primitive_next_state",
               "primitive_action", "primitive_game")


_META_DTYPES = {str: (np.str_, "a string"), int: (np.integer, "an integer"), float: (np.number, "a finite number")}


def _meta_value(value: np.ndarray, kind: type, key: str, fail):
    """A 0-d metadata array as ``kind``, or the error naming ``key`` and what it should be."""
    dtype, what = _META_DTYPES[kind]
    if not np.issubdtype(value.dtype, dtype) or np.issubdtype(value.dtype, np.bool_) or (
            kind is float and not np.isfinite(value)):
        raise fail(f"field {key!r} must be {what}, got {value.item()!r}")
    return kind(value.item())


def _read_archive(path: Path, fail) -> tuple[dict, dict, dict, np.ndarray | None]:
    """The raw fields of the ``.npz`` at ``path``: the metadata (each checked to be a scalar of
    its kind), the step and primitive arrays, the variation arrays present and the viewing
    field (``None`` if absent).  Every read happens here, inside the archive's ``with``, so
    that a file that is no zip, lacks a field or holds a corrupt one fails with its name."""
    try:
        if path.is_file() and not zipfile.is_zipfile(path):
            raise fail("not a .npz file (not a zip archive; a trajectory is written by record-demo --trajectory)")
        archive = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise fail("no such file") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise fail(f"not a readable .npz file ({err})") from None
    with archive:
        names = set(archive.files)
        needed = set(_META) | {"observations", "actions", "rewards", "jumps"} | set(_INT_ARRAYS)
        missing = sorted(needed - names)
        if missing:
            raise fail(f"missing field {missing[0]!r}")
        meta = {}
        try:
            for key, kind in _META.items():
                value = archive[key]
                if value.shape != ():
                    raise fail(f"field {key!r} must be a scalar, got shape {value.shape}")
                meta[key] = _meta_value(value, kind, key, fail)
            data = {k: archive[k] for k in ("observations", "actions", "rewards", "jumps") + _INT_ARRAYS}
            variation_arrays = {n: archive[n] for n in _VARIATION_ARRAYS if n in names}
            viewing = archive["viewing"] if "viewing" in names else None
            meta["slots"] = _meta_value(archive["slots"], int, "slots", fail) if "slots" in names else 2
        except (ValueError, zipfile.BadZipFile, EOFError, OSError) as err:
            raise fail(f"corrupt field ({err})") from None
    return meta, data, variation_arrays, viewing


def _check_steps(data: dict, fail) -> None:
    """The per-step arrays: ``observations`` one row longer than ``actions``, finite floats,
    one reward per step and ``jumps`` increasing step indices."""
    obs, acts = data["observations"], data["actions"]
    if obs.ndim != 2 or acts.ndim != 2 or len(obs) != len(acts) + 1:
        raise fail(f"fields 'observations' {obs.shape} and 'actions' {acts.shape} must be [T+1, n] and [T, m]")
    for name in ("observations", "actions", "rewards"):
        if not np.issubdtype(data[name].dtype, np.floating) or not np.all(np.isfinite(data[name])):
            raise fail(f"field {name!r} must hold finite floats")
    if data["rewards"].shape != (len(acts),):
        raise fail(f"field 'rewards' has shape {data['rewards'].shape}, expected ({len(acts)},)")
    jumps = data["jumps"]
    if jumps.ndim != 1 or not np.issubdtype(jumps.dtype, np.integer) or (
        len(jumps) and (jumps.min() < 0 or jumps.max() >= max(len(acts), 1) or np.any(np.diff(jumps) <= 0))
    ):
        raise fail(f"field 'jumps' must be increasing step indices inside 0..{len(acts) - 1}")


def _check_primitives(data: dict, slots: int, fail) -> None:
    """The per-primitive arrays: ``K`` integers each, ordered step ranges inside the recording,
    and states and actions inside the game of the table of ``slots`` (itself 2 to 6)."""
    n_steps = len(data["actions"])
    if data["primitive_start"].ndim != 1:
        raise fail(f"field 'primitive_start' must be a list of step indices, got shape {data['primitive_start'].shape}")
    K = len(data["primitive_start"])
    for name in _INT_ARRAYS:
        arr = data[name]
        if arr.shape != (K,) or not np.issubdtype(arr.dtype, np.integer):
            raise fail(f"field {name!r} must be {K} integers, got {arr.dtype} {arr.shape}")
    start, end = data["primitive_start"], data["primitive_end"]
    if K and (np.any(start < 0) or np.any(end > n_steps) or np.any(end < start) or np.any(start[1:] < end[:-1])):
        bad = int(np.argmax((start < 0) | (end > n_steps) | (end < start)))
        raise fail(f"primitive {bad}: steps [{start[bad]}, {end[bad]}) are not ordered inside 0..{n_steps}")
    if not 2 <= slots <= 6:
        raise fail(f"field 'slots' is {slots}; the robot's table has 2 to 6 slots")
    game = Game(slots=slots)
    for name, limit in (("primitive_state", game.n_states), ("primitive_next_state", game.n_states),
                        ("primitive_action", game.n_actions)):
        arr = data[name]
        if K and (arr.min() < 0 or arr.max() >= limit):
            bad = int(np.argmax((arr < 0) | (arr >= limit)))
            raise fail(f"primitive {bad}: field {name!r} = {arr[bad]} is outside 0..{limit - 1}")


def _viewing(viewing: np.ndarray, fail) -> dict:
    """The recorded viewing conditions: a JSON object stored as a 0-d string array."""
    if viewing.shape != () or not np.issubdtype(viewing.dtype, np.str_):
        raise fail("field 'viewing' must be a JSON string")
    try:
        viewing = json.loads(viewing.item())
    except ValueError as err:
        raise fail(f"field 'viewing' is not JSON ({err})") from None
    if not isinstance(viewing, dict):
        raise fail("field 'viewing' must be a JSON object")
    return viewing


def load_trajectory(path: str | os.PathLike) -> Trajectory:
    """Read and validate a trajectory ``.npz``; errors name the file and the field."""
    path = Path(path)

    def fail(message: str) -> TrajectoryError:
        return TrajectoryError(f"{path}: {message}")

    meta, data, variation_arrays, viewing = _read_archive(path, fail)
    if meta["format"] != FORMAT:
        raise fail(f"field 'format' is {meta['format']!r}, expected {FORMAT!r}")
    if meta["version"] not in (1, VERSION):
        raise fail(f"field 'version' is {meta['version']}; this program reads versions 1 and {VERSION}")
    _check_steps(data, fail)
    _check_primitives(data, meta["slots"], fail)
    variations = _variations(variation_arrays, fail, len(data["actions"])) if meta["version"] >= 2 else ()
    if viewing is not None:
        viewing = _viewing(viewing, fail)
    return Trajectory(str(path), meta, **data, variations=variations, viewing=viewing)


_VARIATION_ARRAYS = ("variation_start",) + tuple(f"variation_{n}" for n in VARIATION_FIELDS)


def _variations(arrays: dict, fail, n_steps: int) -> tuple[tuple[int, dict], ...]:
    """The variation records of a version-2 file, checked field by field."""
    missing = [n for n in _VARIATION_ARRAYS if n not in arrays]
    if missing:
        raise fail(f"missing field {missing[0]!r}")
    start = arrays["variation_start"]
    V = len(start) if start.ndim == 1 else 0
    if start.ndim != 1 or not np.issubdtype(start.dtype, np.integer) or (V and (
            start[0] != 0 or start.max() >= max(n_steps, 1) or np.any(np.diff(start) <= 0))):
        raise fail(f"field 'variation_start' must be increasing step indices from 0 inside 0..{n_steps - 1}")
    out = []
    for name in VARIATION_FIELDS:
        values = arrays[f"variation_{name}"]
        if V and (values.ndim != 2 or len(values) != V or not np.issubdtype(values.dtype, np.floating)
                  or not np.all(np.isfinite(values)) or np.any(values <= 0)):
            raise fail(f"field 'variation_{name}' must be {V} rows of positive finite factors")
    for k in range(V):
        out.append((int(start[k]), {name: arrays[f"variation_{name}"][k].tolist() for name in VARIATION_FIELDS}))
    return tuple(out)
