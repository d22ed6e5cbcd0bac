"""Tests of the symbolic abstraction, physics positions -> game state (paper §5)."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.game.labels import EMPTY_TABLE, STATES, slots_of
from lor_sim.sim.abstraction import (
    REST_TOLERANCE,
    SLOT_RADIUS_FRACTION,
    AbstractionError,
    TableGeometry,
    abstract_state,
    abstract_state_from_positions,
)

TABLE_TOP_Z = 0.40
SLOT_LEFT = np.array([0.50, 0.15, TABLE_TOP_Z])
SLOT_RIGHT = np.array([0.50, -0.15, TABLE_TOP_Z])
HALF_HEIGHT = {"B": 0.045, "c": 0.025, "b": 0.02}
BODY_PREFIX = {"B": "large_ball", "c": "box", "b": "small_ball"}
BODIES = {f"{BODY_PREFIX[k]}_{i}": k for k in "Bcb" for i in (0, 1)}


def make_geometry(**overrides) -> TableGeometry:
    fields = dict(
        slot_left=SLOT_LEFT,
        slot_right=SLOT_RIGHT,
        table_top_z=TABLE_TOP_Z,
        table_xy_min=(0.20, -0.40),
        table_xy_max=(0.80, 0.40),
        container_centre=(0.50, 0.62, 0.15),  # beside the table, left of the robot
        container_half_extents=(0.10, 0.10, 0.15),
        object_kinds=BODIES,
        object_half_heights={name: HALF_HEIGHT[k] for name, k in BODIES.items()},
    )
    fields.update(overrides)
    return TableGeometry(**fields)


GEOMETRY = make_geometry()


def parked() -> dict[str, np.ndarray]:
    """Every object far away below the floor, out of play."""
    return {name: np.array([5.0 + i, 5.0, -1.0]) for i, name in enumerate(BODIES)}


def resting(name: str, slot: np.ndarray, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    return slot + np.array([0.0, 0.0, HALF_HEIGHT[BODIES[name]]]) + np.asarray(offset)


def out_of_play_position(rng: np.random.Generator, index: int) -> np.ndarray:
    """A random place that must read as not on the table."""
    choice = rng.integers(4)
    if choice == 0:  # in the container
        return np.array([0.50, 0.62, 0.05]) + rng.uniform(-0.08, 0.08, size=3)
    if choice == 1:  # on the floor, under or beside the table
        return np.array([rng.uniform(0.0, 1.0), rng.uniform(-0.6, 0.6), 0.03])
    if choice == 2:  # just past the table's front edge, at table height
        return np.array([0.19, rng.uniform(-0.3, 0.3), TABLE_TOP_Z + 0.02])
    return np.array([10.0 + index, -10.0, -5.0])  # parked far away below the floor


def place_state(label: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Positions showing ``label``: slot contents with jitter, everything else out of play."""
    positions = {
        name: out_of_play_position(rng, i) for i, name in enumerate(BODIES)
    }
    copies = {k: list(rng.permutation(2)) for k in "Bcb"}  # which copy each slot takes
    for kind, slot in zip(slots_of(label), (SLOT_LEFT, SLOT_RIGHT)):
        if kind == "0":
            continue
        name = f"{BODY_PREFIX[kind]}_{copies[kind].pop()}"
        jitter = np.append(rng.uniform(-0.035, 0.035, size=2), rng.uniform(-0.005, 0.005))
        positions[name] = resting(name, slot, jitter)
    return positions


@pytest.mark.parametrize("label", STATES)
@pytest.mark.parametrize("seed", range(8))
def test_every_state_placed_with_jitter_reads_its_label(label, seed):
    rng = np.random.default_rng(seed)
    positions = place_state(label, rng)
    assert abstract_state_from_positions(positions, GEOMETRY) == label


def test_pairs_of_one_kind_use_both_copies():
    positions = place_state("(c, c)", np.random.default_rng(0))
    in_slots = [n for n, p in positions.items()
                if min(np.linalg.norm(p[:2] - s[:2]) for s in (SLOT_LEFT, SLOT_RIGHT)) < 0.08]
    assert sorted(in_slots) == ["box_0", "box_1"]


def test_out_of_play_objects_read_as_empty():
    rng = np.random.default_rng(1)
    for _ in range(50):
        positions = {name: out_of_play_position(rng, i) for i, name in enumerate(BODIES)}
        assert abstract_state_from_positions(positions, GEOMETRY) == EMPTY_TABLE


@pytest.mark.parametrize(
    "where",
    [
        np.array([0.50, 0.62, 0.02]),  # bottom of the container
        np.array([0.45, -0.10, 0.03]),  # on the floor under the table
        np.array([0.50, 0.15, 0.39]),  # centre just below the table surface
        np.array([0.50, 0.40 + 1e-4, TABLE_TOP_Z + 0.045]),  # just past the side edge
        np.array([0.0, 0.0, -100.0]),  # parked below the floor
    ],
)
def test_large_ball_not_on_the_table(where):
    positions = parked() | {"large_ball_1": where}
    assert abstract_state_from_positions(positions, GEOMETRY) == EMPTY_TABLE


def test_container_over_the_table_counts_as_off_the_table():
    geometry = make_geometry(container_centre=(0.30, 0.0, 0.50),
                             container_half_extents=(0.08, 0.08, 0.10))
    positions = parked() | {"box_0": np.array([0.30, 0.0, TABLE_TOP_Z + 0.025])}
    assert abstract_state_from_positions(positions, geometry) == EMPTY_TABLE


def assert_no_label(positions, *fragments, geometry=GEOMETRY):
    with pytest.raises(AbstractionError) as caught:
        abstract_state_from_positions(positions, geometry)
    message = str(caught.value)
    for fragment in fragments:
        assert fragment in message, message
    return caught.value


def test_between_slots_has_no_label():
    middle = (SLOT_LEFT + SLOT_RIGHT) / 2
    assert_no_label(parked() | {"box_1": resting("box_1", middle)}, "box_1", "in no slot")


def test_elsewhere_on_the_table_has_no_label():
    corner = np.array([0.25, 0.35, TABLE_TOP_Z])
    assert_no_label(parked() | {"small_ball_0": resting("small_ball_0", corner)},
                    "small_ball_0", "in no slot", "0.250, 0.350")


@pytest.mark.parametrize("lift", [REST_TOLERANCE + 0.001, 0.05, 0.30])
def test_lifted_or_held_has_no_label(lift):
    positions = parked() | {"box_0": resting("box_0", SLOT_RIGHT, (0.0, 0.0, lift))}
    assert_no_label(positions, "box_0", "lifted or held")


def test_on_top_of_another_object_names_both():
    positions = parked() | {
        "box_0": resting("box_0", SLOT_LEFT),
        "small_ball_1": resting("small_ball_1", SLOT_LEFT, (0.005, 0.0, 0.05)),
    }
    error = assert_no_label(positions, "small_ball_1", "on top of box_0")
    assert len(error.problems) == 1, error.problems


def test_held_high_above_an_object_is_lifted_not_on_top():
    positions = parked() | {
        "box_0": resting("box_0", SLOT_LEFT),
        "small_ball_1": resting("small_ball_1", SLOT_LEFT, (0.0, 0.0, 0.20)),
    }
    assert_no_label(positions, "small_ball_1", "lifted or held")


def test_two_objects_in_one_slot_names_both():
    positions = parked() | {
        "box_0": resting("box_0", SLOT_RIGHT, (0.03, 0.0, 0.0)),
        "small_ball_1": resting("small_ball_1", SLOT_RIGHT, (-0.03, 0.0, 0.0)),
    }
    assert_no_label(positions, "2 objects in slot_right", "box_0", "small_ball_1")


def test_sunk_into_the_table_has_no_label():
    positions = parked() | {"large_ball_0": resting("large_ball_0", SLOT_LEFT, (0, 0, -0.02))}
    assert_no_label(positions, "large_ball_0", "sunk")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_position_has_no_label(bad):
    positions = parked() | {"small_ball_0": np.array([0.5, bad, 0.42])}
    assert_no_label(positions, "small_ball_0", "non-finite")


def test_every_problem_is_listed():
    middle = (SLOT_LEFT + SLOT_RIGHT) / 2
    positions = parked() | {
        "box_0": resting("box_0", middle),
        "large_ball_1": resting("large_ball_1", SLOT_LEFT, (0, 0, 0.1)),
    }
    error = assert_no_label(positions, "box_0", "large_ball_1")
    assert len(error.problems) == 2
    assert isinstance(error, ValueError)


def test_tolerance_and_radius_boundaries():
    radius = GEOMETRY.slot_radius
    inside = (radius * 0.999, 0.0, REST_TOLERANCE * 0.99)
    positions = parked() | {"box_1": resting("box_1", SLOT_LEFT, inside)}
    assert abstract_state_from_positions(positions, GEOMETRY) == "(c, 0)"
    outside = parked() | {"box_1": resting("box_1", SLOT_LEFT, (radius * 1.001, 0.0, 0.0))}
    assert_no_label(outside, "box_1", "in no slot")


def test_default_slot_radius_is_a_fraction_of_the_spacing():
    assert GEOMETRY.slot_radius == pytest.approx(SLOT_RADIUS_FRACTION * 0.30)
    assert make_geometry(slot_radius=0.05).slot_radius == 0.05
    with pytest.raises(ValueError, match="half the slot spacing"):
        make_geometry(slot_radius=0.16)


def test_geometry_rejects_unknown_kinds():
    with pytest.raises(ValueError, match="must each be one of"):
        make_geometry(object_kinds={"thing_0": "X"}, object_half_heights={"thing_0": 0.1})


def test_positions_must_name_every_object():
    positions = parked()
    del positions["box_1"]
    with pytest.raises(KeyError, match="missing"):
        abstract_state_from_positions(positions, GEOMETRY)
    with pytest.raises(KeyError, match="unknown"):
        abstract_state_from_positions(parked() | {"robot": np.zeros(3)}, GEOMETRY)
    with pytest.raises(ValueError, match="3 coordinates"):
        abstract_state_from_positions(parked() | {"box_1": np.zeros(2)}, GEOMETRY)


def test_pure_function_leaves_positions_unchanged():
    positions = place_state("(B, b)", np.random.default_rng(3))
    before = {name: p.copy() for name, p in positions.items()}
    first = abstract_state_from_positions(positions, GEOMETRY)
    assert abstract_state_from_positions(positions, GEOMETRY) == first == "(B, b)"
    for name, p in positions.items():
        np.testing.assert_array_equal(p, before[name])


# A tiny scene of our own: a table turned a quarter turn, two slots, a container,
# three free objects; independent of the project's own scene.
TINY_SCENE = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="table" pos="0.5 0 0.2" euler="0 0 90">
      <geom name="table_top" type="box" pos="0 0 0.19" size="0.4 0.3 0.01"/>
      <site name="slot_left" pos="0.15 0 0.2" size="0.01"/>
      <site name="slot_right" pos="-0.15 0 0.2" size="0.01"/>
    </body>
    <site name="container" type="box" pos="0.5 0.65 0.15" size="0.1 0.1 0.15"/>
    <body name="large_ball_0" pos="0 3 0.5">
      <freejoint name="large_ball_0"/>
      <geom type="sphere" size="0.045" mass="0.2"/>
    </body>
    <body name="box_0" pos="0 3.5 0.5">
      <freejoint name="box_0"/>
      <geom type="box" size="0.025 0.025 0.025" mass="0.1"/>
      <geom type="sphere" size="0.001" pos="0 0 0.025" contype="0" conaffinity="0"/>
    </body>
    <body name="small_ball_1" pos="0 4 0.5">
      <freejoint name="small_ball_1"/>
      <geom type="sphere" size="0.02" mass="0.05"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_geometry_and_state_from_a_tiny_physics_scene():
    from dm_control import mujoco as dm_mujoco

    physics = dm_mujoco.Physics.from_xml_string(TINY_SCENE)
    geometry = TableGeometry.from_physics(physics)
    np.testing.assert_allclose(geometry.slot_left, [0.5, 0.15, 0.40], atol=1e-9)
    np.testing.assert_allclose(geometry.slot_right, [0.5, -0.15, 0.40], atol=1e-9)
    assert geometry.table_top_z == pytest.approx(0.40)
    np.testing.assert_allclose(geometry.table_xy_min, [0.2, -0.4], atol=1e-9)
    np.testing.assert_allclose(geometry.table_xy_max, [0.8, 0.4], atol=1e-9)
    np.testing.assert_allclose(geometry.container_half_extents, [0.1, 0.1, 0.15])
    assert dict(geometry.object_kinds) == {"large_ball_0": "B", "box_0": "c", "small_ball_1": "b"}
    assert dict(geometry.object_half_heights) == pytest.approx(
        {"large_ball_0": 0.045, "box_0": 0.025, "small_ball_1": 0.02})
    assert geometry.slot_radius == pytest.approx(SLOT_RADIUS_FRACTION * 0.30)
    assert abstract_state(physics) == EMPTY_TABLE  # all parked beside the table

    with physics.reset_context():
        physics.named.data.qpos["box_0"][:3] = [0.52, 0.14, 0.43]
        physics.named.data.qpos["small_ball_1"][:3] = [0.49, -0.16, 0.425]
        physics.named.data.qpos["large_ball_0"][:3] = [0.5, 0.65, 0.1]  # in the container
    physics.step(300)  # let them settle on the table
    assert abstract_state(physics, geometry) == "(c, b)"

    with physics.reset_context():
        physics.named.data.qpos["small_ball_1"][:3] = [0.5, 0.15, 0.55]  # above the box
    assert_no_label({n: physics.named.data.xpos[n].copy() for n in geometry.object_kinds},
                    "small_ball_1", "lifted or held", geometry=geometry)


def test_abstraction_error_takes_one_message_or_many():
    assert AbstractionError("box_0 is odd").problems == ("box_0 is odd",)
    assert "a; b" in str(AbstractionError(["a", "b"]))
