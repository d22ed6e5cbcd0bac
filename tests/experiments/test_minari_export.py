"""``lor-sim export-minari``: a real Minari dataset of expert episodes on the robot that
``minari.load_dataset`` reads and whose env ``recover_environment()`` rebuilds; each
episode's trajectory replays to the same primitives; bad input writes nothing.

The dataset tests skip where Minari (with HDF5) is not installed: ``pip install -e ".[minari]"``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from lor_sim.cli import main

try:
    import h5py  # noqa: F401
    import minari
except ImportError:
    minari = None

needs_minari = pytest.mark.skipif(minari is None, reason='Minari is the "minari" extra: pip install -e ".[minari]"')
DATASET = "lor_sim/recycling-optimal-v0"


def error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    return err[0]


def test_missing_minari_says_what_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "minari", None)
    out = tmp_path / "datasets"
    assert main(["export-minari", "--episodes", "1", "--steps", "2", "--dataset-id", DATASET, "--out", str(out),
                 "--json", str(tmp_path / "summary.json")]) == 2
    assert '".[minari]"' in error_line(capsys)
    assert not list(tmp_path.iterdir())


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Two episodes of four primitives, exported through the CLI, and the summary."""
    if minari is None:
        pytest.skip('Minari is the "minari" extra: pip install -e ".[minari]"')
    root = tmp_path_factory.mktemp("minari") / "datasets"
    summary = root.parent / "summary.json"
    assert main(["export-minari", "--expert", "optimal", "--episodes", "2", "--steps", "4", "--seed", "3",
                 "--dataset-id", DATASET, "--out", str(root), "--json", str(summary), "--no-progress"]) == 0
    return root, json.loads(summary.read_text())


def load(root, monkeypatch, dataset_id=DATASET):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return minari.load_dataset(dataset_id)


@needs_minari
def test_minari_loads_the_dataset_with_the_documented_fields(exported, monkeypatch):
    from lor_sim.game.labels import STATES
    from lor_sim.game.rules import reward_vector

    root, summary = exported
    dataset = load(root, monkeypatch)
    assert (dataset.total_episodes, dataset.total_steps) == (2, 8) == (summary["episodes"], summary["total_steps"])
    assert str(dataset.observation_space) == "Discrete(16)" and str(dataset.action_space) == "Discrete(6)"
    for episode in dataset.iterate_episodes():
        obs, actions = episode.observations, episode.actions
        assert obs.shape == (5,) and actions.shape == (4,)
        np.testing.assert_array_equal(episode.rewards, reward_vector()[obs[:-1]])  # r(x_t) of the state acted in
        assert not episode.terminations.any() and list(episode.truncations) == [False, False, False, True]
        labels = [label.decode() for label in episode.infos["label"]]
        assert labels == [STATES[x] for x in obs]
        assert list(episode.infos["primitive"]) == [-1, 0, 1, 2, 3]
        assert np.all(np.diff(episode.infos["sim_time"]) > 0)
        assert {f.decode() for f in episode.infos["fault"]} == {""}


@needs_minari
def test_the_exported_actions_are_the_experts_greedy_actions(exported, monkeypatch):
    """The optimal expert acts greedily on Q*: in every observation the exported action is its
    action (ties to the lowest index), so a dataset of shuffled or off-by-one actions fails."""
    from lor_sim.lor.experts import optimal_policy

    expert = optimal_policy()
    dataset = load(exported[0], monkeypatch)
    for episode in dataset.iterate_episodes():
        np.testing.assert_array_equal(episode.actions, expert[episode.observations[:-1]])


@needs_minari
def test_a_relative_datasets_folder(tmp_path, monkeypatch):
    """The README's ``--out datasets``: a folder relative to where the command runs (Minari's
    root was once joined to itself: ``datasets/.tmp-minari-.../data/datasets/.tmp-minari-...``)."""
    monkeypatch.chdir(tmp_path)
    assert main(["export-minari", "--episodes", "1", "--steps", "3", "--dataset-id", DATASET, "--out", "datasets",
                 "--json", "summary.json", "--no-progress"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["path"] == f"datasets/{DATASET}"
    assert load(tmp_path / "datasets", monkeypatch).total_steps == 3
    assert (tmp_path / "datasets" / DATASET / summary["trajectories"][0]).is_file()
    assert [p.name for p in (tmp_path / "datasets").iterdir()] == ["lor_sim"]  # no staging folder left
    # and no empty folder the recordings waited in while Minari made the dataset's
    namespace = sorted(p.name for p in (tmp_path / "datasets" / "lor_sim").iterdir())
    assert Path(DATASET).name in namespace and ".trajectories" not in namespace


@needs_minari
def test_recover_environment_rebuilds_the_physics_env(exported, monkeypatch):
    root, _ = exported
    env = load(root, monkeypatch).recover_environment()
    try:
        assert env.spec.id == "lor_sim/RecyclingPhysics-v0" and env.spec.max_episode_steps == 4
        x, info = env.reset(seed=0)
        y, reward, terminated, truncated, info = env.step(0)
        assert env.observation_space.contains(y) and reward in (-1.0, 10.0)
    finally:
        env.close()


@needs_minari
def test_each_episode_trajectory_replays_to_its_minari_steps(exported, monkeypatch):
    from lor_sim.experiments.episodes.replay import replay
    from lor_sim.recording import load_trajectory

    root, summary = exported
    dataset = load(root, monkeypatch)
    for episode, name in zip(dataset.iterate_episodes(), summary["trajectories"]):
        assert {t.decode() for t in episode.infos["trajectory"]} == {name}
        path = root / DATASET / name
        trajectory = load_trajectory(path)
        np.testing.assert_array_equal(trajectory.primitive_state, episode.observations[:-1])
        np.testing.assert_array_equal(trajectory.primitive_next_state, episode.observations[1:])
        np.testing.assert_array_equal(trajectory.primitive_action, episode.actions)
        result = replay(path)
        assert result.diverged_at is None and result.max_state_error == 0.0


@needs_minari
def test_same_seed_same_dataset(exported, tmp_path, monkeypatch):
    from lor_sim.experiments.commands.minari import export_minari

    root, _ = exported
    again = export_minari(expert="optimal", episodes=2, steps=4, seed=3, dataset_id=DATASET, out=tmp_path,
                          trajectories=False, progress=False)
    assert again["trajectories"] == []
    first = list(load(root, monkeypatch).iterate_episodes())
    second = list(load(tmp_path, monkeypatch).iterate_episodes())
    for a, b in zip(first, second):
        for field in ("observations", "actions", "rewards", "truncations"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        assert {t.decode() for t in b.infos["trajectory"]} == {""}


@needs_minari
def test_an_existing_dataset_id_is_refused_and_left_alone(exported, capsys):
    root, _ = exported
    data = root / DATASET / "data" / "main_data.hdf5"
    before = data.read_bytes()
    assert main(["export-minari", "--episodes", "1", "--steps", "2", "--dataset-id", DATASET, "--out", str(root)]) == 2
    assert "already exists" in error_line(capsys)
    assert data.read_bytes() == before
    assert not [p for p in root.iterdir() if p.name.startswith(".tmp")]


@needs_minari
@pytest.mark.parametrize("argv, message", [
    (["--dataset-id", "no-version"], "malformed Minari dataset id"),
    (["--dataset-id", "x-v0", "--episodes", "0"], "positive integer"),
    (["--dataset-id", "x-v0", "--expert", "nobody"], "unknown expert 'nobody'"),
])
def test_bad_arguments_write_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "datasets"
    assert main(["export-minari", "--out", str(out), "--steps", "2", *argv]) == 2
    assert message in error_line(capsys)
    assert not out.exists()


@needs_minari
def test_an_interrupted_export_leaves_nothing(tmp_path, monkeypatch):
    from lor_sim.experiments.commands import minari as M

    real, calls = M.play_episode, []

    def interrupted(*args):
        if calls:
            raise KeyboardInterrupt
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(M, "play_episode", interrupted)
    out = tmp_path / "datasets"
    assert main(["export-minari", "--episodes", "3", "--steps", "2", "--dataset-id", DATASET, "--out", str(out),
                 "--no-progress"]) == 130
    assert not out.exists()


@needs_minari
def test_jitter_is_stored_in_the_env_spec_and_recovered(tmp_path, monkeypatch, capsys):
    out = tmp_path / "datasets"
    assert main(["export-minari", "--episodes", "1", "--steps", "2", "--jitter", "0.004", "--dataset-id", "j-v0",
                 "--out", str(out), "--no-trajectories", "--no-progress"]) == 0
    env = load(out, monkeypatch, "j-v0").recover_environment()
    assert env.spec.kwargs == {"jitter": 0.004} and env.unwrapped.jitter == 0.004
    env.close()
    assert main(["export-minari", "--jitter", "nan", "--dataset-id", "k-v0", "--out", str(out)]) == 2
    assert "jitter must be between 0 and 0.04" in error_line(capsys)
    assert main(["export-minari", "--jitter", "0.05", "--dataset-id", "k-v0", "--out", str(out)]) == 2
    assert "slot radius" in error_line(capsys)


@needs_minari
def test_randomize_is_stored_in_the_env_spec_and_the_trajectories_hold_each_games_physics(tmp_path, monkeypatch):
    from lor_sim.recording import load_trajectory

    out = tmp_path / "datasets"
    assert main(["export-minari", "--episodes", "1", "--steps", "6", "--randomize", "--dataset-id", "r-v0",
                 "--out", str(out), "--no-progress"]) == 0
    dataset = load(out, monkeypatch, "r-v0")
    env = dataset.recover_environment()
    assert env.spec.kwargs == {"randomize": True} and env.unwrapped.randomize
    env.close()
    episode = next(dataset.iterate_episodes())
    path = out / "r-v0" / episode.infos["trajectory"][0].decode()
    trajectory = load_trajectory(path)
    assert trajectory.variations and trajectory.viewing is not None
