"""Objects off their slot centre: the blocked kick keeps the left ball in its slot, and
every primitive still does what the game's rule says on displaced objects.

The bug these first pinned down (``scripts/soak.py``, seed 0, primitive 549, on an older
table): in ``(b, b)`` the right kick's ball reached the left ball a few mm off centre in x,
the off-centre impact pushed the left ball along the left slot, and it rolled about 40 mm
towards the robot -- still read as in the left slot, but out of reach of the left kick,
so the game stuck.  The left slot is now a shallow inverted pyramid with a felt pad at its
centre (``surface_basin_*``, ``surface_left_pad``) that rolls a ball back from anywhere
inside its crest, and the fingers (the kick's contact face) are 60 mm wide in x.
"""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.game.labels import ACTIONS, STATES
from lor_sim.game.rules import outcome
from tests.sim.placing import place as _place


def _offset_from_slot(scene, body, slot):
    position = scene.world.object_positions()[body]
    return position[:2] - scene.world.slot_positions[slot][:2]


# Left / right small-ball offsets (m).  The first is the start of the soak's primitive 549
# (seed 0), the second a centred start (it too was displaced ~39 mm), the third a start
# whose blocked kick used to leave both balls in the left slot (unreadable).
BLOCKED_KICK_STARTS = [
    ((-0.0024, 0.0), (-0.0016, 0.0001)),
    ((0.0, 0.0), (0.0, 0.0)),
    ((-0.0024, 0.0), (0.006, 0.006)),
]


@pytest.mark.parametrize("left, right", BLOCKED_KICK_STARTS)
def test_blocked_right_kick_leaves_the_left_ball_centred_so_the_left_kick_works(scene, left, right):
    start = _place(scene, {"small_ball_0": ("left", left), "small_ball_1": ("right", right)})
    assert start == "(b, b)"
    assert scene.execute("KR") == "(b, b)"  # blocked
    dx, dy = _offset_from_slot(scene, "small_ball_0", "left")
    assert abs(dx) < 0.003 and abs(dy) < 0.003, f"left ball pushed to ({dx:+.4f}, {dy:+.4f}) m"
    assert scene.execute("KL") == "(0, b)"  # the left ball is still where the kick strikes
    assert scene.execute("KR") == "(0, 0)"


def test_the_left_slot_recentres_a_ball_in_x(scene):
    for dx in (-0.008, 0.008):
        _place(scene, {"small_ball_0": ("left", (dx, 0.0))})
        offset = _offset_from_slot(scene, "small_ball_0", "left")
        assert np.all(np.abs(offset) < 0.001), offset


# (body, slot, offset): 25 mm off the slot centre along and across the slots, plus the
# place where a blocked right kick leaves the right ball (on the felt, 23 mm right of the
# centre and up to 28 mm along x).  Left-slot balls are displaced in x only: in y the
# dimple's walls send them back, or down the ramp.
DISPLACED = [
    (body, slot, offset)
    for body, slot in (("large_ball_0", "left"), ("box_0", "left"),
                       ("large_ball_1", "right"), ("box_1", "right"))
    for offset in ((0.025, 0.0), (-0.025, 0.0), (0.0, 0.025), (0.0, -0.025), (0.018, -0.018))
] + [
    ("small_ball_0", "left", offset) for offset in ((0.025, 0.0), (-0.025, 0.0))
] + [
    ("small_ball_1", "right", offset)
    for offset in ((0.025, 0.0), (-0.025, 0.0), (0.028, -0.023), (-0.028, -0.023), (0.0, -0.023))
]


@pytest.mark.parametrize("body, slot, offset", DISPLACED)
def test_every_primitive_follows_the_rule_on_a_displaced_object(scene, body, slot, offset):
    kind = {"large": "B", "box": "c", "small": "b"}[body.split("_")[0]]
    intended = f"({kind}, 0)" if slot == "left" else f"(0, {kind})"
    for action in ACTIONS:
        start = _place(scene, {body: (slot, offset)})
        assert start == intended, f"{body} placed at {offset} settled out of its slot: {start}"
        rest = _offset_from_slot(scene, body, slot)
        expected = STATES[outcome(STATES.index(start), ACTIONS.index(action))]
        got = scene.execute(action)
        assert got == expected, (f"{action} on {start} with {body} at {np.round(rest * 1000, 1)} mm "
                                 f"from the slot centre gave {got}")
