"""The robot at a table of three or more slots: its primitives do what the game says, by physics."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.game.spec import Game
from lor_sim.sim.scene import RecyclingScene


@pytest.fixture(scope="module")
def scene3():
    return RecyclingScene(seed=0, slots=3)


@pytest.mark.parametrize("label, action", [
    ("(c, 0, 0)", "G1"),  # the farthest box from the container: the carriage carries it
    ("(0, B, b)", "T2"),  # a large ball touched: the sweeper clears the wide table
    ("(0, 0, b)", "K3"),  # the rightmost slot's ball climbs both ramps and leaves
    ("(c, 0, b)", "K3"),  # blocked by the box two slots away: it rolls back over the empty basin
    ("(0, b, 0)", "K2"),  # a basin's ball leaves over the leftmost slot
    ("(B, b, 0)", "K2"),  # blocked by the large ball on its left
    ("(0, c, 0)", "K2"),  # a box is not launched by a kick
    ("(0, b, 0)", "G2"),  # the closed gripper is wider than a small ball
    ("(0, 0, c)", "T3"),  # a touch stops above a box
])
def test_primitives_on_three_slots_end_in_the_games_outcome(scene3, label, action):
    game = scene3.game
    scene3.seed(3)
    assert scene3.arrange(label) == label
    expected = game.states[game.outcome(game.state_index(label), game.action_index(action))]
    assert scene3.execute(action) == expected


def test_a_kicks_backstop_lasts_until_the_table_is_still(scene3):
    """The hand leaves the slot once nothing on the table moves: at once after a box that a kick
    cannot launch, after the ball's return when it is blocked, never past the planned wait."""
    motion = scene3.world.motions["K3"]
    (first, end), = [(a, b) for phase, a, b in motion.phases if phase == "backstop"]
    steps = {}
    for label in ("(0, 0, c)", "(c, 0, b)"):
        scene3.seed(3)
        scene3.arrange(label)
        count = []
        scene3.world.run_motion(motion, callback=lambda physics: count.append(1))
        steps[label] = len(count)
        assert scene3.abstract_state() == label, "a blocked ball and a box both stay where they were"
    wait = end - first
    assert steps["(0, 0, c)"] < motion.steps - wait / 2, "a box does not move: the hand leaves early"
    assert steps["(0, 0, c)"] < steps["(c, 0, b)"] <= motion.steps, "it waits for the ball's return"


def test_wide_table_runs_are_deterministic():
    finals = []
    for _ in range(2):
        scene = RecyclingScene(seed=11, slots=3, jitter=0.02, randomize=True)
        labels = [scene.execute(a) for a in ("K3", "G1", "T2", "K2")]
        finals.append((labels, scene.get_state()))
    assert finals[0][0] == finals[1][0]
    assert np.array_equal(finals[0][1], finals[1][1]), "same seed, same physics, bit for bit"


def test_a_wide_tables_state_is_read_from_every_slot(scene3):
    scene3.seed(1)
    assert scene3.arrange("(b, c, B)") == "(b, c, B)"
    assert scene3.abstract_state() == "(b, c, B)"
    with pytest.raises(KeyError, match="unknown action"):
        scene3.execute("KL")


def test_the_world_signature_names_the_size_only_when_it_is_not_the_papers():
    assert "slots" not in WorldSpec("physics").signature()
    assert WorldSpec("physics", slots=3).signature()["slots"] == 3
    with pytest.raises(ValueError, match="2 to 6 slots"):
        WorldSpec("physics", slots=7)


def test_the_physics_env_at_three_slots():
    import lor_sim.sim.env  # noqa: F401  (registers the envs)

    env = gym.make("lor_sim/RecyclingPhysics-v0", slots=3)
    x, info = env.reset(seed=2)
    assert env.observation_space.n == 64 and env.action_space.n == 9
    assert Game(slots=3).states[x] == info["label"]
    y, reward, *_ = env.step(Game(slots=3).action_index("K3"))
    assert 0 <= y < 64 and reward in (-1.0, 10.0)
    with pytest.raises(ValueError, match="2 to 6 slots"):
        gym.make("lor_sim/RecyclingPhysics-v0", slots=1)


def test_record_demo_on_three_slots_replays_bit_for_bit(tmp_path, capsys):
    demo, recording = tmp_path / "d3.json", tmp_path / "d3.npz"
    assert main(["record-demo", "--world", "physics", "--slots", "3", "--steps", "8", "--seed", "4",
                 "--kind", "transitions", "--out", str(demo), "--trajectory", str(recording), "--no-progress"]) == 0
    data = json.loads(demo.read_text())
    assert data["game"]["slots"] == 3 and data["world"] == "physics"
    assert all(step["a"][0] in "TKG" and step["a"][1:] in "123" for step in data["steps"])
    assert main(["replay", str(recording)]) == 0
    assert "every discrete state reproduced (largest state difference 0)" in capsys.readouterr().out
    assert main(["learn", "--method", "4.2.1", "--demo", str(demo)]) == 0


def test_record_demo_refuses_a_robot_game_without_every_kind(tmp_path, capsys):
    out = tmp_path / "d.json"
    assert main(["record-demo", "--world", "physics", "--slots", "3", "--kinds", "B", "c", "--out", str(out)]) == 2
    assert "holds all three kinds" in capsys.readouterr().err and not out.exists()


def test_estimate_model_on_three_slots_samples_every_stratum(tmp_path):
    out = tmp_path / "m3.json"
    assert main(["estimate-model", "--slots", "3", "--sample", "1", "--rollouts", "1", "--json", str(out),
                 "--no-progress"]) == 0
    data = json.loads(out.read_text())
    assert data["game"]["slots"] == 3 and data["slots"] == 3 and "P" not in data
    assert data["sample"]["of"] == 64 * 9 and data["sample"]["pairs"] == len(data["pairs"]) + 9
    kicked = {(p["state"], p["action"]) for p in data["pairs"] if p["action"] == "K3"}
    contents = {Game(slots=3).contents(s)[2] for s, _ in kicked}
    assert contents == {"0", "B", "c", "b"}, "every content of the kicked slot is sampled"
    assert data["agreement"]["trials"] == len(data["pairs"])


def _play(world, contents, motions):
    """Places ``contents`` (game letters per slot) on ``world`` and plays ``motions``, each
    followed by the scene's settling and collecting; returns the awake dofs seen at every step
    and the final time, positions, velocities, activations and solver warm start."""
    kinds = {"B": "large_ball", "c": "box", "b": "small_ball"}
    world.reset()
    for i, (slot, kind) in enumerate(zip(world.slots, contents)):
        if kind != "0":
            world.place(f"{kinds[kind]}_{i}", slot, (0.004 * (i - 1), -0.003))
    awake = []
    world.settle()
    for name in motions:
        world.run_motion(world.motions[name], callback=lambda physics: awake.append(physics.data.ptr.nv_awake))
        world.settle()
        world.collect_fallen()
    data = world.data
    return awake, [data.time, *(getattr(data, f).copy() for f in ("qpos", "qvel", "act", "qacc_warmstart"))]


def test_parked_objects_sleep_and_the_objects_in_play_move_as_with_every_body_awake():
    """Two blocked kicks, a grasp, a ball kicked off the table (parked when it lands): with the parked
    objects asleep the objects in play and the robot move bit for bit as with every body awake."""
    from lor_sim.sim.table_physics import TablePhysics

    motions = ("K4", "K3", "G2", "K3")
    awake, asleep = TablePhysics(slots=4, sleep="awake"), TablePhysics(slots=4, sleep="parked")
    assert asleep.sleep_parked and not awake.sleep_parked
    seen_awake, state_awake = _play(awake, "0cbb", motions)
    seen_asleep, state_asleep = _play(asleep, "0cbb", motions)
    nv = asleep.model.nv
    assert set(seen_awake) == {nv}
    assert max(seen_asleep) <= nv - 9 * 6, "the nine objects never placed sleep"
    assert min(seen_asleep) == nv - 10 * 6, "then the kicked-off ball sleeps: the box in the container and one ball awake"
    for field, a, b in zip(("time", "qpos", "qvel", "act", "qacc_warmstart"), state_awake, state_asleep):
        assert np.array_equal(a, b), f"{field} differs"  # the parked objects' holding force differs alone
    assert asleep.parked["small_ball_2"] and not asleep.parked["small_ball_3"]


def _asleep(world, name: str) -> bool:
    model, data = world.model, world.data
    return bool(data.tree_asleep[model.body_treeid[model.body(name).id]] >= 0)


def test_objects_at_rest_sleep_and_wake_when_struck():
    """On a rail table an object in play sleeps once it is at rest and wakes when something awake
    touches it: the fourth slot's ball struck into the sleeping ball of the third comes back, as
    with every body awake, and both sleep again where they came to rest."""
    from lor_sim.sim.table_physics import TablePhysics

    label = "(c, B, b, b)"
    scenes = {sleep: RecyclingScene(seed=5, slots=4, jitter=0.01, sleep=sleep) for sleep in ("at_rest", "awake")}
    assert scenes["at_rest"].world.sleep == "at_rest" == TablePhysics(slots=3).sleep
    finals = {}
    for sleep, scene in scenes.items():
        assert scene.arrange(label) == label
        world = scene.world
        if sleep == "at_rest":
            assert _asleep(world, "small_ball_2") and _asleep(world, "small_ball_3") and _asleep(world, "large_ball_1")
            assert world.data.nv_awake < world.model.nv - 10 * 6, "some of the four objects in play sleep too"
        woke = set()
        assert scene.execute("K4", callback=lambda physics: woke.update(
            n for n in ("small_ball_2", "small_ball_3") if not _asleep(world, n))) == label
        if sleep == "at_rest":
            assert woke == {"small_ball_2", "small_ball_3"}, "the kicked ball and the one it struck woke"
            world.settle(min_time=0.5)
            assert _asleep(world, "small_ball_2") and _asleep(world, "small_ball_3")
        finals[sleep] = scene.world.object_positions()
    for name in ("small_ball_2", "small_ball_3", "large_ball_1", "box_0"):
        assert np.linalg.norm(finals["at_rest"][name] - finals["awake"][name]) < 0.005, name
    with pytest.raises(ValueError, match="unknown sleep mode"):
        TablePhysics(slots=3, sleep="sometimes")


def test_a_struck_ball_does_not_fall_asleep_at_the_top_of_its_roll():
    """A randomised rollout of ``estimate-model --slots 4`` (seed 0, the 11th of (0, 0, b, b) K4): the
    struck ball rolls up its basin's left wall.  With MuJoCo's default sleep tolerance (1 mm/s) it
    fell asleep at the top, 45 mm from its slot, an unreadable state; the scene's tolerance lets it
    roll back."""
    from lor_sim.sim.faults import UnreadableState

    label, tolerances = "(0, 0, b, b)", {}
    for tolerance in (None, 1e-3):
        scene = RecyclingScene(seed=0, slots=4, jitter=0.02, randomize=True)
        if tolerance is not None:
            scene.world.model.opt.sleep_tolerance = tolerance
        game = scene.game
        x, a = game.state_index(label), game.action_index("K4")
        scene.seed(np.random.default_rng(np.random.SeedSequence([0, x, a, 10])))
        assert scene.arrange(label) == label
        try:
            tolerances[tolerance] = scene.execute("K4")
        except UnreadableState as fault:
            tolerances[tolerance] = str(fault)
    assert tolerances[None] == label
    assert "small_ball_2" in tolerances[1e-3] and "in no slot" in tolerances[1e-3], "the case still tests the top of a roll"


@pytest.mark.parametrize("label", ["(0, 0, b, b)", "(b, 0, b, b)", "(0, B, b, b)", "(c, B, b, b)"])
def test_a_far_kick_blocked_by_a_small_ball_leaves_both_balls_where_they_were(label):
    """The fourth slot's strike is fast; with the balls' stiff contact the kicked ball could push the
    struck one up its basin's wall and roll in after it (each of these failed with it)."""
    scene = RecyclingScene(seed=7, slots=4, randomize=True, jitter=0.02)
    for _ in range(3):
        assert scene.arrange(label) == label
        assert scene.execute("K4") == label


def test_a_camera_or_light_moved_on_a_sleeping_table_moves_at_once():
    """With sleeping enabled MuJoCo computes the world body's cameras and lights at a data reset only;
    new viewing conditions must still move them at once, exactly where every body awake has them."""
    from lor_sim.sim.appearance import CameraChange, LightChange, ViewingConditions

    conditions = ViewingConditions(cameras=(CameraChange("front", offset=(0.02, -0.01, 0.0), turn_deg=(1.0, -2.0, 0.0)),),
                                   lights=(LightChange("key", offset=(0.1, 0.0, 0.0)),))
    poses = []
    for sleep in ("awake", None):
        scene = RecyclingScene(seed=0, slots=3, sleep=sleep)
        assert scene.world.sleep_parked == (sleep is None)
        data = scene.physics.named.data
        nominal = data.cam_xpos["front"].copy(), data.light_xpos["key"].copy()
        scene.set_viewing(conditions)
        moved = data.cam_xpos["front"].copy(), data.cam_xmat["front"].copy(), data.light_xpos["key"].copy()
        assert not np.allclose(moved[0], nominal[0]) and not np.allclose(moved[2], nominal[1])
        scene.set_viewing(ViewingConditions())
        assert np.allclose(data.cam_xpos["front"], nominal[0]) and np.allclose(data.light_xpos["key"], nominal[1])
        poses.append(moved)
    for awake, asleep in zip(*poses):
        assert np.array_equal(awake, asleep)
