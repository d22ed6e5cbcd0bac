"""The task layer: any finite task as data, read from the recycling game, Gymnasium or arrays."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.lor.demonstration import DemonstrationError, load_demonstration, save_demonstration
from lor_sim.lor.experts import record_demonstration
from lor_sim.task import Task, TaskError, as_task, from_arrays, from_game, from_gymnasium, parse_task


def test_the_recycling_game_as_a_task_is_the_game_itself():
    task = from_game(PAPER_GAME)
    assert task is as_task(None) is as_task(PAPER_GAME) and task == Task.from_game()
    assert task.model() is PAPER_GAME.transition_matrix() and task.reward is PAPER_GAME.reward_vector()
    assert task.start_states == PAPER_GAME.non_empty_states and task.goal == task.terminal == (0,)
    assert task.states == PAPER_GAME.states and task.is_paper
    three = from_game(Game(3))
    assert three != task and not three.is_paper and three.n_states == 64


def test_frozen_lake_keeps_its_slip_and_restarts_at_its_holes_and_goal():
    lake = from_gymnasium("FrozenLake-v1")
    env = gym.make("FrozenLake-v1").unwrapped
    P = lake.model()
    assert P.shape == (4, 16, 16) and np.allclose(P.sum(axis=2), 1.0)
    assert lake.terminal == (5, 7, 11, 12, 15) and lake.goal == (15,) and lake.start_states == (0,)
    for t in lake.terminal:
        assert np.array_equal(P[:, t], np.broadcast_to(lake.start, (4, 16)))
    for x in lake.non_terminal_states:  # every live row is the env's own, slip included
        for a in range(4):
            expected = np.zeros(16)
            for p, y, _, _ in env.P[x][a]:
                expected[y] += p
            assert np.allclose(P[a, x], expected)
    assert (P[1, 0] > 0).sum() == 3  # DOWN from the start slips three ways
    assert lake.reward_kind == "state" and lake.reward[15] == 1.0 and lake.reward.sum() == 1.0
    assert lake.states[0] == "S(0,0)" and lake.states[15] == "G(3,3)" and lake.actions[1] == "DOWN"
    still = from_gymnasium("FrozenLake-v1", is_slippery=False)
    assert ((still.model()[:, list(still.non_terminal_states)] > 0).sum(axis=-1) == 1).all()
    assert still != lake and from_gymnasium("FrozenLake-v1", map_name="8x8").n_states == 64


def test_taxi_rewards_depend_on_the_action_and_its_drop_offs_are_the_goal():
    taxi = from_gymnasium("Taxi-v4")
    env = gym.make("Taxi-v4").unwrapped
    assert (taxi.n_states, taxi.n_actions) == (500, 6) and taxi.reward_kind == "state-action"
    for x in (0, 17, 123, 499):
        for a in range(6):
            assert taxi.reward[x, a] == pytest.approx(sum(p * r for p, _, r, _ in env.P[x][a]))
    assert len(taxi.goal) == 4 and taxi.goal == taxi.terminal
    assert len(taxi.start_states) == 300 and taxi.uniform_start
    assert taxi.transition_matrix().shape == (6, 500, 500)
    assert taxi.model().nnz == 6 * 496 + 6 * 4 * 300  # deterministic moves, and the restart rows


def test_the_env_over_a_task_is_gymnasium_clean_and_samples_the_model():
    lake = from_gymnasium("FrozenLake-v1")
    check_env(lake.env(), skip_render_check=True)
    a, b = lake.env(), lake.env()
    runs = []
    for env in (a, b):
        x, _ = env.reset(seed=4)
        path = [x]
        for t in range(200):
            x, reward, terminated, truncated, info = env.step(t % 4)
            path.append(x)
        runs.append(path)
    assert runs[0] == runs[1]
    P = lake.model()
    assert all(P[t % 4, x, y] > 0 for t, (x, y) in enumerate(zip(runs[0], runs[0][1:])))


def test_arrays_with_bad_entries_are_refused_naming_the_action_and_state():
    P = np.zeros((2, 3, 3))
    P[:, :, 0] = 1.0
    r = np.array([0.0, 0.0, 1.0])
    from_arrays(P, r)  # a valid task
    bad = P.copy()
    bad[1, 2, 0], bad[1, 2, 1] = 1.5, -0.5
    with pytest.raises(TaskError, match=r"P\[a=1, x=2, y=1\] = -0.5 is negative"):
        from_arrays(bad, r)
    short = P.copy()
    short[0, 1, 0] = 0.7
    with pytest.raises(TaskError, match=r"row P\[a=0, x=1, :\] sums to 0.7"):
        from_arrays(short, r)
    with pytest.raises(TaskError, match="reward of action 'a1' .* in state 's2' .* nan"):
        from_arrays(P, np.array([[0, 0], [0, 0], [0, np.nan]]))
    with pytest.raises(TaskError, match="shape"):
        from_arrays(P, np.zeros(4))


def test_a_task_file_round_trips_and_is_known_by_its_content(tmp_path):
    taxi = from_gymnasium("Taxi-v4")
    path = taxi.save(tmp_path / "taxi.npz")
    back = Task.load(path)
    assert np.array_equal(back.transition_matrix(), taxi.transition_matrix())
    assert np.array_equal(back.reward, taxi.reward) and back.goal == taxi.goal and back.states == taxi.states
    again = Task.load(taxi.save(tmp_path / "elsewhere.npz"))
    assert again == back and "sha256" in back.source
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(TaskError, match="junk.npz: not a task file"):
        Task.load(tmp_path / "junk.npz")


def test_a_demonstration_records_its_task_and_is_refused_by_another(tmp_path):
    lake = from_gymnasium("FrozenLake-v1")
    demo = record_demonstration("optimal", "transitions", 0, 200, task=lake)
    data = demo.to_dict()
    assert data["task"] == {"gym": "FrozenLake-v1", "kwargs": {}} and data["steps"][0]["x"] == "S(0,0)"
    save_demonstration(demo, tmp_path / "lake.json")
    back = load_demonstration(tmp_path / "lake.json")
    assert back.task == lake and np.array_equal(back.x, demo.x) and np.array_equal(back.y, demo.y)
    with pytest.raises(DemonstrationError, match="not of the game of 2 slots"):
        load_demonstration(tmp_path / "lake.json", from_game(PAPER_GAME))
    arrays = Task.load(lake.save(tmp_path / "lake.npz"))
    demo = record_demonstration("optimal", "transitions", 0, 200, task=arrays)
    save_demonstration(demo, tmp_path / "file.json")
    with pytest.raises(DemonstrationError, match="pass that task"):
        load_demonstration(tmp_path / "file.json")
    with pytest.raises(DemonstrationError, match="another task"):
        load_demonstration(tmp_path / "file.json", from_gymnasium("FrozenLake-v1", is_slippery=False))
    assert load_demonstration(tmp_path / "file.json", arrays).task is arrays
    with pytest.raises(DemonstrationError, match="not of a recycling game"):
        back.game


class _NoModel(gym.Env):
    observation_space = gym.spaces.Discrete(3)
    action_space = gym.spaces.Discrete(2)


def test_task_strings_that_do_not_name_a_finite_task_are_refused():
    if "test/NoModel-v0" not in gym.registry:
        gym.register("test/NoModel-v0", entry_point=_NoModel)
    for spec, message in [("gym:CartPole-v1", "Box observation space"), ("gym:Nope-v9", "unknown Gymnasium env id"),
                          ("gym:test/NoModel-v0", "has no transition model"),
                          ("gym:FrozenLake-v1:map_name", "is not key=value"), ("gym:", "no env id"),
                          ("somewhere", "does not parse"), ("gym:FrozenLake-v1:map_name=9x9", "failed: KeyError")]:
        with pytest.raises(TaskError, match=message):
            parse_task(spec)
    assert parse_task("gym:FrozenLake-v1:map_name=8x8,is_slippery=false") == from_gymnasium(
        "FrozenLake-v1", map_name="8x8", is_slippery=False)
    assert parse_task("recycling:slots=3") == from_game(Game(3))
