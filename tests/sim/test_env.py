"""The Gymnasium physics env: API, determinism, rendering, fault handling."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import lor_sim.sim  # noqa: F401  (registers the env)
from lor_sim.sim import PhysicsFault
from lor_sim.sim.env import ENV_ID, RecyclingPhysicsEnv


@pytest.fixture(scope="module")
def env():
    environment = RecyclingPhysicsEnv(render_mode="rgb_array", width=160, height=120)
    yield environment
    environment.close()


def test_spaces_and_registration():
    environment = gym.make(ENV_ID)
    assert environment.observation_space == gym.spaces.Discrete(16)
    assert environment.action_space == gym.spaces.Discrete(6)
    environment.close()


@pytest.mark.render
def test_check_env(env):
    from gymnasium.utils.env_checker import check_env

    check_env(env, skip_render_check=False)


@pytest.mark.render
def test_render_returns_a_copied_frame(env):
    env.reset(seed=0)
    first = env.render()
    second = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first is not second and first.std() > 1


def test_reset_seed_is_deterministic(env):
    observations = []
    for _ in range(2):
        obs, _ = env.reset(seed=21)
        trajectory = [obs] + [env.step(a)[0] for a in (3, 0, 4)]
        observations.append((trajectory, env.scene.get_state()))
    assert observations[0][0] == observations[1][0]
    np.testing.assert_array_equal(observations[0][1], observations[1][1])


def test_reward_reads_the_abstract_state(env):
    env.reset(seed=1)
    env.scene.arrange("(0, b)")
    obs, reward, terminated, truncated, info = env.step(3)  # KR off the table
    assert info["label"] == "(0, 0)" and obs == 0 and reward == -1.0  # r of the state acted in
    obs, reward, *_ = env.step(0)  # restart from the empty table
    assert obs != 0 and reward == 10.0


def _inject_and_step(env, inject):
    env.reset(seed=2)
    inject(env.scene)
    obs, reward, terminated, truncated, info = env.step(0)
    fault = info.get("fault")
    assert isinstance(fault, PhysicsFault), info
    assert fault.primitive == "TL" and fault.state is not None and fault.warning
    assert env.scene.label == info["label"] != "(0, 0)"
    assert env.scene.abstract_state() == info["label"]  # restarted cleanly, on the table
    assert not np.array(env.scene.physics.data.warning.number).any()
    obs2, *_ = env.step(1)  # and the game goes on
    return fault


def test_fault_huge_velocity(env):
    def kick(scene):
        scene.physics.data.qvel[:] = 1e9
    fault = _inject_and_step(env, kick)
    assert "BADQACC" in fault.warning or "non-finite" in fault.warning or "left" in fault.warning


def test_fault_nan_control(env):
    original = {}

    def poison(scene):
        motion = scene.world.motions["TL"]
        original["TL"] = motion
        ctrl = motion.ctrl.copy()
        ctrl[20:, 0] = np.nan
        scene.world.motions["TL"] = dataclasses.replace(motion, ctrl=ctrl)
    try:
        fault = _inject_and_step(env, poison)
    finally:
        env.scene.world.motions["TL"] = original["TL"]
    assert "BADCTRL" in fault.warning or "non-finite" in fault.warning


def test_fault_object_pushed_out_of_the_world(env):
    def launch(scene):
        body = scene.physics.model.name2id("box_0", "body")
        scene.world.place("box_0", "left")
        scene.physics.data.xfrc_applied[body] = (0, 0, 5000.0, 0, 0, 0)
    fault = _inject_and_step(env, launch)
    assert "left the world" in fault.warning


def test_fault_nan_position_is_not_hidden_by_mujocos_auto_reset(env):
    """A NaN in qpos makes mj_step reset the data silently (finite, plausible state, time 0);
    only the warning counter remembers it -- and the env must report it."""
    def poison(scene):
        scene.physics.data.qpos[scene.world.qpos_adr[0]] = np.nan
    fault = _inject_and_step(env, poison)
    assert "BADQPOS" in fault.warning


def test_auto_reset_in_the_middle_of_a_primitive_is_reported(env):
    """A bad velocity injected mid-motion: MuJoCo resets and the motion goes on from the
    reset state, which looks valid; the warning counter must still end the primitive."""
    world = env.scene.world
    steps = []

    def inject(physics, jumped):
        steps.append(None)
        if len(steps) == 15:
            physics.data.qvel[world.dof_adr[0]] = np.inf
    env.reset(seed=3)
    world.pre_step = inject
    try:
        obs, reward, terminated, truncated, info = env.step(4)
    finally:
        world.pre_step = None
    assert isinstance(info.get("fault"), PhysicsFault), info
    assert "BADQVEL" in info["fault"].warning and info["fault"].primitive == "GL"
    assert env.scene.abstract_state() == info["label"]
    assert not np.array(env.scene.physics.data.warning.number).any()


def test_a_warning_counter_alone_is_a_fault(env):
    """Any MuJoCo warning that fired during a primitive (here: contact buffer full, set by hand)
    is reported, even when the state itself looks fine."""
    import mujoco

    def flag(scene):
        scene.physics.data.warning[int(mujoco.mjtWarning.mjWARN_CONTACTFULL)].number = 1
    fault = _inject_and_step(env, flag)
    assert "CONTACTFULL" in fault.warning


def test_make_takes_jitter_and_randomize_and_refuses_a_bad_jitter():
    environment = gym.make(ENV_ID, jitter=0.02, randomize=True)
    obs, info = environment.reset(seed=4)
    assert environment.unwrapped.scene.jitter == 0.02 and environment.unwrapped.scene.randomize
    assert not info["variation"].is_nominal
    first = info["variation"]
    environment.reset(seed=4)
    assert environment.unwrapped.scene.variation == first  # seeded
    environment.close()
    for bad in (-0.01, float("nan"), 0.05, "wide"):
        with pytest.raises(ValueError, match="jitter must"):
            gym.make(ENV_ID, jitter=bad)


def test_a_randomised_env_has_its_own_look_from_its_first_seed():
    """The look (lights, camera, colours) is drawn per env from the first reset's seed, kept over
    later resets, and draws nothing from the env's own stream: the game is the same as a
    nominal-look env's."""
    def first_reset(seed):
        environment = gym.make(ENV_ID, randomize=True)
        obs, info = environment.reset(seed=seed)
        return environment, obs, info

    a, obs_a, info_a = first_reset(1)
    b, obs_b, info_b = first_reset(2)
    c, obs_c, info_c = first_reset(1)
    assert not info_a["viewing"].is_nominal
    assert info_a["viewing"] != info_b["viewing"] and info_a["viewing"] == info_c["viewing"]
    assert (obs_a, info_a["variation"]) == (obs_c, info_c["variation"])
    _, info_again = a.reset(seed=2)
    assert info_again["viewing"] == info_a["viewing"]  # kept: the camera and the lights stay put
    assert info_again["variation"] == info_b["variation"]  # the game follows the seed alone
    for environment in (a, b, c):
        environment.close()


def test_step_or_restart_is_the_one_fault_path_of_the_scene(env):
    """After a fault the scene restarts cleanly: the callback sees the action's control steps
    only, ``before_restart`` runs between the fault and the restart, and the faults come back."""
    from lor_sim.game.labels import STATES

    env.reset(seed=4)
    scene = env.scene
    steps, order = [], []
    scene.physics.data.qvel[:] = 1e9
    label, faults = scene.step_or_restart(0, lambda physics: steps.append(physics.data.time),
                                          before_restart=lambda fault: order.append((fault, len(steps))))
    assert len(faults) >= 1 and isinstance(faults[0], PhysicsFault) and faults[0].primitive == "TL"
    assert order == [(faults[0], len(steps))]  # the restart's control steps reached no callback
    assert label == scene.label == scene.abstract_state() in STATES and label != "(0, 0)"
    again, none = scene.step_or_restart(1)
    assert none == [] and again == scene.label
    label, faults = scene.arrange_or_restart("(b, c)")
    assert (label, faults) == ("(b, c)", [])
