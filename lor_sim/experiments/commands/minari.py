"""Expert episodes on the robot as a Minari dataset (``lor-sim export-minari``).

The dataset is written by Minari's own writer (``minari.DataCollector`` around
``gymnasium.make("lor_sim/RecyclingPhysics-v0", max_episode_steps=steps)``), so
``minari.load_dataset(ID)`` with ``MINARI_DATASETS_PATH=DIR`` loads it and
``dataset.recover_environment()`` rebuilds the env (its spec, ``max_episode_steps``
included, is stored in the dataset).

Episode ``e`` resets the env with seed ``episode_seed(seed, e)`` and draws the expert's
actions from ``SeedSequence([seed, e, 1])``, so the same arguments write the same
observations, actions and rewards.

Spaces and fields (Minari's, per episode of ``T = steps`` primitives):

* ``observations`` ``[T + 1]`` in ``Discrete(16)``: the state read off the physics,
  index ``4 * left + right`` of ``lor_sim.game.labels.STATES``;
* ``actions`` ``[T]`` in ``Discrete(6)``: ``TL, TR, KL, KR, GL, GR``, each a motion
  primitive run to completion;
* ``rewards`` ``[T]``: ``r(x_t)`` of the state acted in (+10 at the empty table, -1
  elsewhere); ``terminations`` all false (the game never ends); ``truncations`` true at
  the last step (the env's time limit);
* ``infos`` ``[T + 1]`` (index 0 from ``reset``): ``label`` (the state's name, e.g.
  ``"(c, b)"``), ``sim_time`` (simulated seconds), ``fault`` (``""``, or the physics
  fault after which the scene restarted), ``primitive`` (index ``k`` of the step in its
  trajectory's ``primitive_*`` arrays, ``-1`` at reset) and ``trajectory`` (the episode's
  continuous recording, a :mod:`lor_sim.recording` ``.npz``, relative to the dataset's
  folder, ``""`` when ``trajectories=False``) -- replayable with ``lor-sim replay``.

The dataset is built under a temporary folder in ``DIR`` and renamed into place only
when complete; an existing id, a missing extra or a bad argument raise
:class:`MinariExportError` (a ``ValueError``) before any work.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from lor_sim.experiments.core.world import WorldSpec

MINARI_INSTALL_HINT = 'pip install -e ".[minari]"'
DEFAULT_STEPS = 200
"""Primitives per episode: the env's registered time limit, the paper's horizon."""
TRAJECTORY_FOLDER = "trajectories"


class MinariExportError(ValueError):
    """The dataset cannot be written: a missing extra, an existing id, a bad argument."""


def import_minari():
    """``minari``, with its HDF5 backend, or :class:`MinariExportError` saying what to install."""
    try:
        import h5py  # noqa: F401  (Minari's default storage)
        import minari
    except ImportError as err:
        raise MinariExportError(f"export-minari needs Minari with HDF5 ({err.name} is not installed): "
                                f"{MINARI_INSTALL_HINT}") from None
    return minari


def episode_seed(seed: int, episode: int) -> int:
    """The ``reset`` seed of episode ``episode`` (stored by Minari with the episode)."""
    return int(np.random.SeedSequence([seed, episode]).generate_state(1, np.uint32)[0])


@contextlib.contextmanager
def _datasets_root(path: Path):
    """Minari reads its root folder from ``MINARI_DATASETS_PATH``; point it at ``path``."""
    saved = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = saved


def check_dataset_id(dataset_id: str, out: Path) -> Path:
    """The dataset's folder under ``out``; refuses a malformed or an existing id."""
    from minari.dataset.minari_dataset import parse_dataset_id

    try:
        parse_dataset_id(dataset_id)
    except (ValueError, TypeError):  # Minari 0.5 raises TypeError when the version is missing
        raise MinariExportError(f"malformed Minari dataset id {dataset_id!r}: expected (namespace/)name-vN, "
                                "e.g. lor_sim/recycling-optimal-v0") from None
    folder = Path(out) / dataset_id
    if folder.exists():
        raise MinariExportError(f"a Minari dataset with id {dataset_id!r} already exists in {out} ({folder}); "
                                "choose another id or version")
    return folder


def _info(info: dict, primitive: int, trajectory: str) -> dict:
    """The infos documented above from the env's (``fault`` as text)."""
    fault = info.get("fault")
    return {"label": str(info["label"]), "sim_time": float(info["sim_time"]),
            "fault": "" if fault is None else str(fault), "primitive": primitive, "trajectory": trajectory}


def play_episode(env, policy_cdf: np.ndarray, seed: int, episode: int, trajectory: str | None):
    """Episode ``episode`` of the expert (``policy_cdf[x]``: cumulative action
    probabilities) on ``env`` until it truncates; ``(EpisodeBuffer, recording or None, faults)``."""
    from minari.data_collector import EpisodeBuffer

    from lor_sim.experiments.episodes.play import TrajectoryRecorder

    rng = np.random.default_rng(np.random.SeedSequence([seed, episode, 1]))
    reset_seed = episode_seed(seed, episode)
    x, info = env.reset(seed=reset_seed)
    scene = env.unwrapped.scene
    actions, empty = scene.game.actions, scene.game.empty_index
    steps = {"observations": [int(x)], "actions": [], "rewards": [], "terminations": [], "truncations": []}
    infos = [_info(info, -1, trajectory or "")]
    recorder = TrajectoryRecorder(scene, reset_seed, phase="minari") if trajectory else None
    game, total, faults, done = 0, 0.0, 0, False
    with recorder if recorder is not None else contextlib.nullcontext():
        while not done:
            a = int(min((policy_cdf[x] <= rng.random()).sum(), len(actions) - 1))
            if recorder is not None:
                recorder.begin(game, len(steps["actions"]), scene.label, actions[a], total)
            y, reward, terminated, truncated, info = env.step(a)
            fault = "fault" in info
            if recorder is not None:
                recorder.end(None if fault else info["label"])
            for key, value in (("observations", int(y)), ("actions", a), ("rewards", float(reward)),
                               ("terminations", bool(terminated)), ("truncations", bool(truncated))):
                steps[key].append(value)
            infos.append(_info(info, len(steps["actions"]) - 1, trajectory or ""))
            total, faults = total + reward, faults + fault
            game += int(x == empty or fault)
            x, done = y, terminated or truncated
    buffer = EpisodeBuffer(id=episode, seed=reset_seed, **steps,
                           infos={key: [i[key] for i in infos] for key in infos[0]})
    return buffer, (None if recorder is None else recorder.recording), faults


def export_minari(*, expert: str = "optimal", episodes: int = 10, seed: int = 0, dataset_id: str,
                  out: str | Path, steps: int = DEFAULT_STEPS, suboptimal_prob: float | None = None,
                  jitter: float | None = None, randomize: bool = False, trajectories: bool = True,
                  progress: bool = True, slots: int = 2) -> dict:
    """Write ``episodes`` expert episodes of ``steps`` primitives on the robot as the Minari
    dataset ``dataset_id`` under ``out`` (module docstring); returns the JSON-ready summary
    ``{"dataset_id", "path", "env_id", "episodes", "steps", "total_steps", "expert", "seed",
    "observation_space", "action_space", "trajectories", "faults", "mean_return",
    "minari_version"}``.  ``jitter`` (metres, default the env's) and ``randomize`` (every
    game its own masses, frictions, sizes and gains; the trajectories hold them) are passed
    to the env and so stored in the dataset's env spec: ``recover_environment()`` rebuilds
    the same world; so is ``slots``, the robot's table's size, when it is not two."""
    from lor_sim.lor.experts import DEFAULT_SUBOPTIMAL_PROB, check_expert

    try:
        world = WorldSpec("physics", jitter, randomize, slots)
        check_expert(expert, task=world.table_game)  # a name, or policy:FILE read now
    except ValueError as err:
        raise MinariExportError(str(err)) from None
    for name, value in (("episodes", episodes), ("steps", steps)):
        if type(value) is not int or value < 1:
            raise MinariExportError(f"{name} must be a positive integer, got {value!r}")
    jitter = world.jitter
    if suboptimal_prob is not None and not 0.0 <= float(suboptimal_prob) <= 1.0:
        raise MinariExportError(f"suboptimal_prob must be a probability in [0, 1], got {suboptimal_prob!r}")
    minari = import_minari()
    out = Path(out)
    if not out.is_dir() and not out.parent.is_dir():
        raise MinariExportError(f"output folder {out}: its parent folder {out.parent} does not exist")
    final = check_dataset_id(dataset_id, out)
    suboptimal_prob = DEFAULT_SUBOPTIMAL_PROB if suboptimal_prob is None else float(suboptimal_prob)
    created = not out.exists()
    try:
        out.mkdir(exist_ok=True)
        # Absolute: Minari joins the datasets root (MINARI_DATASETS_PATH) to the paths it
        # makes under it, so a relative root would be joined twice.
        staging = Path(tempfile.mkdtemp(prefix=".tmp-minari-", dir=out.absolute()))
    except OSError as err:
        raise MinariExportError(f"output folder {out} is not writable ({err.strerror or err})") from None
    try:
        with _datasets_root(staging):
            env_kwargs = {} if jitter is None else {"jitter": float(jitter)}
            if randomize:
                env_kwargs["randomize"] = True
            if slots != 2:
                env_kwargs["slots"] = int(slots)
            summary = _collect(minari, expert, episodes, seed, dataset_id, steps, suboptimal_prob, env_kwargs,
                               trajectories, progress, staging / dataset_id, world.table_game)
        _move_into_place(staging, out, dataset_id)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if created and not any(out.iterdir()):
            out.rmdir()  # a failed export leaves no trace
    return {**summary, "path": str(final)}


def _collect(minari, expert, episodes, seed, dataset_id, steps, suboptimal_prob, env_kwargs, trajectories,
             progress, folder: Path, game) -> dict:
    import gymnasium as gym
    from tqdm import tqdm

    from lor_sim.envs import PHYSICS_ID, register_envs
    from lor_sim.lor.experts import expert_policy
    from lor_sim.recording import save_recording

    policy_cdf = np.cumsum(expert_policy(expert, suboptimal_prob=suboptimal_prob, task=game), axis=-1)
    register_envs()
    env = gym.make(PHYSICS_ID, max_episode_steps=steps, **env_kwargs)
    # Each recording is saved as soon as its episode ends (it is large); Minari makes the
    # dataset's folder itself, so they wait beside it and move in once it exists.
    waiting = folder.parent / ".trajectories"
    buffers, names, faults = [], [], 0
    try:
        for e in tqdm(range(episodes), desc="export-minari", unit="episode", disable=not progress):
            name = f"{TRAJECTORY_FOLDER}/episode_{e:04d}.npz" if trajectories else None
            buffer, recording, episode_faults = play_episode(env, policy_cdf, seed, e, name)
            buffers.append(buffer)
            faults += episode_faults
            if recording is not None:
                (waiting / name).parent.mkdir(parents=True, exist_ok=True)
                save_recording(recording, waiting / name)
                names.append(name)
        dataset = minari.create_dataset_from_buffers(
            dataset_id=dataset_id, buffer=buffers, env=env, eval_env=env.spec,
            algorithm_name=f"lor_sim {expert} expert", author="lor_sim", author_email="-",
            code_permalink="lor_sim.experiments.commands.minari",
            description=(f"{episodes} episodes of {steps} primitives by the {expert} expert on the MuJoCo "
                         f"robot of the recycling game (seed {seed}); infos carry the state label, simulated "
                         "time, faults and the path of each episode's continuous trajectory"),
            requirements=["lor_sim"])
    finally:
        env.close()
    if names:
        os.replace(waiting / TRAJECTORY_FOLDER, folder / TRAJECTORY_FOLDER)
    if waiting.is_dir() and not any(waiting.iterdir()):
        waiting.rmdir()  # it held the recordings while Minari made the dataset's folder; nothing is left in it
    returns = [float(np.sum(ep.rewards)) for ep in dataset.iterate_episodes()]
    return {"dataset_id": dataset_id, "env_id": PHYSICS_ID, "episodes": episodes, "steps": steps,
            "total_steps": int(dataset.total_steps), "expert": expert, "seed": seed,
            "suboptimal_prob": suboptimal_prob if expert == "suboptimal" else None,
            "observation_space": str(dataset.observation_space), "action_space": str(dataset.action_space),
            "env_kwargs": env_kwargs, "trajectories": names, "faults": faults,
            "mean_return": float(np.mean(returns)), "minari_version": minari.__version__}


def _move_into_place(staging: Path, out: Path, dataset_id: str) -> None:
    """Rename the finished dataset (and its namespace folder, if new) from ``staging`` to ``out``."""
    parts = Path(dataset_id).parts
    for depth in range(1, len(parts) + 1):
        target = out.joinpath(*parts[:depth])
        if not target.exists():
            os.replace(staging.joinpath(*parts[:depth]), target)
            return
    raise MinariExportError(f"a Minari dataset with id {dataset_id!r} appeared in {out} while it was written")
