"""The mechanisms behind the outcomes, not only the final labels (objects placed by hand).

* the blocked right kick: the right ball moves, reaches the left object, comes back;
* the unblocked right kick: the ball climbs the ramp, crosses the left slot, leaves the table;
* wrong touches and grasps, and kicks at an empty slot, leave every object within a few mm;
* a wrong kick at a box or a large ball pushes it at most to where the strike stops: repeated
  kicks converge, and the object never leaves its slot;
* both slots hold objects placed anywhere within +-20 mm, and roll a small ball back onto the
  pad at their centre.
"""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.game.labels import ACTIONS, STATES, slots_of
from lor_sim.game.rules import NON_EMPTY_STATES, outcome
from lor_sim.sim.scene import BODY_PREFIX
from tests.sim.placing import place as _place

STILL_MM = 4.0
"""How far a wrong action may move an object it does not act on (mm).  The largest measured is a
grasp closing on a large ball that rests against the lower edge of the right arm's felt strip: the
fingers lift it off that edge and it rolls 3.7 mm towards the slot centre."""
BODY_PREFIX_INV = {v: k for k, v in BODY_PREFIX.items()}


def _offset(scene, body, slot):
    return scene.world.object_positions()[body][:2] - scene.world.slot_positions[slot][:2]


def _track(scene, action, body):
    """Runs ``action``; the (y, x) of ``body`` at every control step."""
    path = []
    scene.execute(action, callback=lambda physics: path.append(physics.named.data.xpos[body][[1, 0]].copy()))
    return np.array(path)


LEFT_OBJECTS = [("large_ball_0", (0.0, 0.0)), ("large_ball_0", (0.02, 0.02)), ("large_ball_0", (-0.02, -0.02)),
                ("box_0", (0.0, 0.0)), ("box_0", (-0.02, 0.02)), ("box_0", (0.02, -0.02)),
                ("small_ball_0", (0.02, 0.02)), ("small_ball_0", (-0.02, -0.02))]


@pytest.mark.parametrize("left, left_offset", LEFT_OBJECTS)
@pytest.mark.parametrize("right_offset", [(0.0, 0.0), (0.02, -0.02), (-0.02, 0.02)])
def test_blocked_right_kick_moves_the_ball_to_the_left_object_and_back(scene, left, left_offset, right_offset):
    start = _place(scene, {left: ("left", left_offset), "small_ball_1": ("right", right_offset)})
    kind = {"large": "B", "box": "c", "small": "b"}[left.split("_")[0]]
    assert start == f"({kind}, b)"
    other = scene.world.object_positions()[left].copy()
    path = _track(scene, "KR", "small_ball_1")
    assert scene.label == start  # the game's rule, by the mechanism below
    slot_right = scene.world.slot_positions["right"]
    reach = scene.geometry.object_half_heights[left] + scene.geometry.object_half_heights["small_ball_1"]
    closest = np.min(np.hypot(path[:, 0] - other[1], path[:, 1] - other[0]))  # horizontal centre distance
    assert path[:, 0].max() - slot_right[1] > 0.15, "the kick did not send the ball up the ramp"
    assert closest < reach + 0.012, f"the ball stopped {1000 * (closest - reach):.0f} mm short of the left object"
    assert np.linalg.norm(_offset(scene, "small_ball_1", "right")) < 0.0015  # back on the pad
    assert np.linalg.norm(scene.world.object_positions()[left][:2] - other[:2]) < 0.005  # the left object stays


@pytest.mark.parametrize("left, clear", [("small_ball_0", "KL"), ("box_0", "GL")])
def test_a_ball_back_from_a_blocked_kick_rests_and_is_kicked_off_later(scene, left, clear):
    """The soak's case (seed 0, primitive 1217, on the first right arm: flat felt with 20 mm of
    rolling friction): a blocked kick sends the right ball back; the left object is cleared; an
    inert action follows; the right ball must rest (no creeping meanwhile), and the next right
    kick must still send it off the table."""
    kind = "b" if left.startswith("small") else "c"
    assert _place(scene, {left: ("left", (0.0, 0.0)), "small_ball_1": ("right", (0.0, 0.0))}) == f"({kind}, b)"
    assert scene.execute("KR") == f"({kind}, b)"
    assert scene.execute(clear) == "(0, b)"
    rest = _offset(scene, "small_ball_1", "right")
    assert np.linalg.norm(rest) < 0.0015  # back on the pad, where a placed ball would rest
    assert scene.execute("GL") == "(0, b)"  # nothing in the left slot: the robot moves, nothing else
    moved = np.linalg.norm(_offset(scene, "small_ball_1", "right") - rest)
    assert moved < 0.0005, f"the ball stopped at {np.round(1000 * rest, 1)} mm crept {1000 * moved:.1f} mm"
    assert scene.execute("KR") == "(0, 0)", f"the ball resting at {np.round(1000 * rest, 1)} mm stayed on the table"


@pytest.mark.parametrize("right_offset", [(0.0, 0.0), (0.02, 0.02), (-0.02, -0.02), (0.02, -0.02)])
def test_unblocked_right_kick_crosses_the_empty_left_slot_and_leaves_the_table(scene, right_offset):
    assert _place(scene, {"small_ball_1": ("right", right_offset)}) == "(0, b)"
    path = _track(scene, "KR", "small_ball_1")
    assert scene.label == "(0, 0)" and scene.world.parked["small_ball_1"]
    table_edge = scene.geometry.table_xy_max[1]
    assert path[:, 0].max() > table_edge, "the ball left the table elsewhere than over its left edge"


def _inert_cases():
    """Every wrong (state, action) whose primitive acts on no object it could move: touches and
    grasps of objects they cannot take, kicks at an empty slot or at a small ball kept by the rule."""
    cases = []
    for x in NON_EMPTY_STATES:
        for a, name in enumerate(ACTIONS):
            if outcome(x, a) != x:
                continue
            target = slots_of(STATES[x])[0 if name[1] == "L" else 1]
            if name[0] == "K" and target != "0":
                continue  # kicks at heavy objects and the blocked kick: tested on their own
            cases.append((STATES[x], name))
    return cases


@pytest.mark.parametrize("state, action", _inert_cases())
def test_wrong_touches_grasps_and_empty_kicks_leave_every_object_where_it_was(scene, state, action):
    for k in range(2):
        scene.seed(np.random.default_rng([STATES.index(state), ACTIONS.index(action), k]))
        jitter, scene.jitter = scene.jitter, 0.02
        try:
            assert scene.arrange(state) == state
            before = {n: p for n, p in scene.world.object_positions().items() if not scene.world.parked[n]}
            assert scene.execute(action) == state
        finally:
            scene.jitter = jitter
        after = scene.world.object_positions()
        moved = {n: 1000 * float(np.linalg.norm((after[n] - p)[:2])) for n, p in before.items()}
        assert max(moved.values()) < STILL_MM, f"{action} on {state} moved objects by {moved} mm"


@pytest.mark.parametrize("body, slot, action", [("box_0", "left", "KL"), ("box_1", "right", "KR"),
                                                ("large_ball_0", "left", "KL"), ("large_ball_1", "right", "KR")])
@pytest.mark.parametrize("dy", [-0.02, 0.0, 0.02])
def test_repeated_wrong_kicks_push_a_heavy_object_no_further_than_the_strike_stops(scene, body, slot, action, dy):
    kind = BODY_PREFIX_INV[body.rsplit("_", 1)[0]]
    label = f"({kind}, 0)" if slot == "left" else f"(0, {kind})"
    assert _place(scene, {body: (slot, (0.0, dy))}) == label
    offsets = []
    for _ in range(14):
        assert scene.execute(action) == label, "a wrong kick pushed the object out of its slot"
        offsets.append(_offset(scene, body, slot)[1])
    steps = np.abs(np.diff(offsets))
    assert np.abs(offsets).max() < 0.040, f"pushed to {1000 * np.abs(offsets).max():.0f} mm off the slot centre"
    assert steps[-3:].max() < 0.002, f"still moving {np.round(1000 * steps, 1)} mm per kick"


PLACEMENTS = [(dx, dy) for dx in (-0.02, 0.0, 0.02) for dy in (-0.02, 0.0, 0.02)]


@pytest.mark.parametrize("kind", "Bcb")
@pytest.mark.parametrize("slot", ["left", "right"])
def test_slots_hold_objects_placed_within_20_mm_and_centre_small_balls(scene, kind, slot):
    body = f"{BODY_PREFIX[kind]}_{0 if slot == 'left' else 1}"
    label = f"({kind}, 0)" if slot == "left" else f"(0, {kind})"
    for offset in PLACEMENTS:
        assert _place(scene, {body: (slot, offset)}) == label, f"{body} placed at {offset} left its slot"
        rest = _offset(scene, body, slot)
        if kind == "b":
            assert np.linalg.norm(rest) < 0.0015, f"small ball placed at {offset} rests at {np.round(1000 * rest, 1)} mm"
        elif kind == "B" and slot == "right" and offset[1] < -0.015:
            # placed on the right arm's 6-degree felt strip (15-45 mm right of the centre): a large
            # ball rolls down it towards the centre, never away, and stays in the slot
            assert abs(rest[0] - offset[0]) < 0.003, f"{body} placed at {offset} slid to {rest} across the slot"
            assert offset[1] - 0.001 < rest[1] < 0.0, f"{body} placed at {offset} rolled to {rest}"
        else:
            assert np.linalg.norm(rest - offset) < 0.003, f"{body} placed at {offset} slid to {rest}"
