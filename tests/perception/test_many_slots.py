"""Perception on tables of N slots: descriptions, states and actions named after ``Game(slots=N)``,
and the two-slot table exactly as it was."""

import dataclasses

import numpy as np
import pytest

from lor_sim.game import Game
from lor_sim.perception.action import HandObservation, classify, hand_view
from lor_sim.perception.geometry import CalibrationError, TableDescription
from tests.perception.test_geometry import _camera, _table

FPS = 50 / 6  # every sixth 20 ms control step
THREE = {"1": [0.4, 0.24, 0.4086], "2": [0.4, 0.0, 0.4039], "3": [0.4, -0.24, 0.4]}


def _wide_table(slots=None, **changes):
    """The test table of test_geometry with three slots (or ``slots``) and a footprint to fit."""
    return dataclasses.replace(_table(), slots=THREE if slots is None else slots, table_xy_min=[0.2, -0.42],
                               table_xy_max=[0.6, 0.42], **changes)


# ------------------------------------------------------------------ descriptions


def test_a_three_slot_description_keeps_its_row_and_round_trips():
    table = _wide_table()
    assert table.slot_names == ("1", "2", "3") and table.rail
    assert table.neighbour_spacings == pytest.approx((0.24, 0.24))
    assert table.game == Game(slots=3)
    back = TableDescription.from_dict(table.to_dict())
    assert back.to_dict() == table.to_dict() and back.slot_names == ("1", "2", "3")
    assert np.allclose(back.slots["1"], THREE["1"])
    assert table.slab_corners()[:, 2].max() == pytest.approx(0.4086)  # the highest slot floor


@pytest.mark.parametrize("slots, message", [
    ({"1": [0.4, 0.0, 0.4]}, r"two slots or more, got \['1'\]"),
    ({"1": [0.4, 0.24, 0.4], "2": [0.4, -0.24, 0.4], "3": [0.4, 0.0, 0.4]},
     r"left to right along their row.*'1': 0.0, '2': 0.48, '3': 0.24"),
    ({"1": [0.4, 0.24, 0.4], "2": [0.4, 0.24, 0.4]}, "left to right along their row"),
    ({"1": [0.4, 0.24, 0.4], "2": [0.4, 0.0]}, r"slot 2 must be \(3,\) finite numbers"),
    ({"1": [0.4, 0.24, 0.4], "": [0.4, 0.0, 0.4]}, "named by non-empty strings"),
    ([[0.4, 0.24, 0.4], [0.4, 0.0, 0.4]], "must map slot names to centres"),
])
def test_a_bad_row_of_slots_is_refused_with_what_is_wrong(slots, message):
    with pytest.raises(CalibrationError, match=message):
        _wide_table(slots)


def test_the_capture_radius_must_stay_below_half_the_smallest_spacing():
    uneven = {"1": [0.4, 0.30, 0.4], "2": [0.4, 0.0, 0.4], "3": [0.4, -0.10, 0.4]}
    _wide_table(uneven, slot_radius=0.049)
    with pytest.raises(CalibrationError, match=r"slot_radius \(0.05\) .* below half the slot spacing \(0.050\)"):
        _wide_table(uneven, slot_radius=0.05)
    with pytest.raises(CalibrationError, match="table.json: slot_radius"):
        TableDescription.from_dict(_wide_table().to_dict() | {"slot_radius": 0.15}, "table.json")


def test_the_two_slot_description_is_the_papers():
    """``left`` and ``right``, in that order whatever order they come in, no rail, the paper's game."""
    table = _table()
    assert table.slot_names == ("left", "right") and not table.rail and table.game.is_paper
    swapped = dataclasses.replace(table, slots={"right": [0.4, -0.12, 0.4], "left": [0.4, 0.12, 0.406]})
    assert swapped.to_dict() == table.to_dict()
    assert table.slot_phrase("left") == "left slot" and _wide_table().slot_phrase("2") == "slot 2"


def test_the_scenes_two_slot_description_is_unchanged(view):
    _, _, table = view
    data = table.to_dict()
    assert list(data["slots"]) == ["left", "right"]
    assert data["slots"] == {"left": [0.4, 0.12, 0.403936], "right": [0.4, -0.12, 0.4]}
    assert data["slot_radius"] == pytest.approx(0.04) and data["plane_z"] == 0.4
    assert data["table_xy_min"] == pytest.approx([0.2, -0.3]) and data["table_xy_max"] == pytest.approx([0.6, 0.3])


# ------------------------------------------------------------------ actions from hand tracks


def _hand(frame, height, position, area=150):
    return HandObservation(frame, area, height, position, 0.03, (100.0, 100.0), 0.0)


def _track(*legs):
    """Observations from ``(frames, height, position)`` legs (height ``None``: the hand unseen)."""
    out = []
    for frames, height, position in legs:
        out += [None if height is None else _hand(len(out), height, position) for _ in range(frames)]
    return out


@pytest.fixture(scope="module")
def rail_view():
    table = _wide_table()
    return table, hand_view(_camera(), table)


def test_rail_motions_are_read_from_the_hands_path_and_named_by_the_game(rail_view):
    """Slots 1, 2, 3 lie 0.48, 0.24 and 0 m along the axis.  A touch stops high; a kick comes
    down about 105 mm right of its slot, strikes and waits there; a grasp comes down over its
    slot and is carried away (the container changes, the motion goes on)."""
    table, view = rail_view
    assert view.rail and view.slot_positions == pytest.approx({"1": 0.48, "2": 0.24, "3": 0.0})
    touch = _track((2, 0.15, 0.24), (3, 0.09, 0.24), (2, 0.15, 0.24))
    kick = _track((1, 0.15, 0.14), (1, 0.012, 0.135), (12, 0.012, 0.21), (2, 0.15, 0.21))
    grasp = _track((1, 0.15, 0.48), (2, 0.012, 0.48), (1, 0.15, 0.47), (8, None, 0), (1, 0.2, 0.3))
    shares = {"T2": [0.0] * 7, "K2": [0.0] * 16, "G1": [0.0] * 6 + [0.3] * 4 + [0.0] * 3}
    for action, observations in (("T2", touch), ("K2", kick), ("G1", grasp)):
        reading = classify(observations, table, view, 4.0, container=shares[action])
        assert reading.label == action and reading.confidence == 1.0, (action, reading.features)
    missed_descent = _track((1, 0.15, 0.21), (12, 0.012, 0.205), (2, 0.15, 0.21))
    assert classify(missed_descent, table, view, 4.0, container=[0.0] * 15).label == "K2"
    uncarried = classify(grasp, table, view, 4.0, container=[0.0] * 13)
    assert uncarried.label == "G1"  # the carry missed between frames: it came down over the slot and stayed


# ------------------------------------------------------------------ rendered tables


@pytest.fixture(scope="module")
def wide():
    """``wide(n)``: a scene of ``n`` slots, its nominal front calibration and table, a renderer."""
    from lor_sim.experiments.episodes.camera import CAMERA_RENDER
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.calibration import camera_calibration, table_description

    made, renderers = {}, []

    def make(n):
        if n not in made:
            scene = RecyclingScene(slots=n, seed=0)
            renderers.append(OffscreenRenderer(scene.physics, 640, 480, camera="front", **CAMERA_RENDER))
            made[n] = (scene, camera_calibration(scene.physics, "front"), table_description(scene.physics),
                       renderers[-1])
        return made[n]

    yield make
    for renderer in renderers:
        renderer.close()


@pytest.mark.render
@pytest.mark.parametrize("n, labels", [
    (3, ("(B, c, b)", "(b, b, b)", "(c, B, c)", "(B, B, B)", "(0, b, 0)", "(0, 0, c)", "(0, 0, 0)")),
    (4, ("(B, c, b, B)", "(b, c, c, b)", "(0, b, 0, c)", "(0, 0, 0, 0)")),
])
def test_arranged_states_of_wide_tables_are_read_from_one_frame(wide, n, labels):
    from lor_sim.perception.debug import draw_state
    from lor_sim.perception.state import recognise_state

    scene, calibration, table = wide(n)[:3]
    camera = wide(n)[3]
    assert table.slot_names == tuple(str(i + 1) for i in range(n)) and table.game == Game(slots=n)
    for label in labels:
        scene.arrange(label)
        frame = camera.render(scene.physics)
        reading = recognise_state(frame, calibration, table)
        assert reading.label == label, (label, reading.reason)
        assert reading.confidence >= 0.5 and [s.slot for s in reading.slots] == list(table.slot_names)
    assert draw_state(frame, reading, calibration, table).shape == frame.shape


@pytest.fixture(scope="module")
def three_slot_primitives(wide):
    """``{action: (state before, rest frame before, motion frames at 8.3 frames/s, state after, rest after)}``."""
    scene, _, _, camera = wide(3)
    out = {}
    for action, state in (("T2", "(0, c, 0)"), ("K1", "(b, 0, 0)"), ("G3", "(0, 0, c)")):
        scene.arrange(state)
        before, frames, count = camera.render(scene.physics), [], [0]
        steps = scene.world.motions[action].steps

        def film(physics):
            count[0] += 1
            if count[0] <= steps and count[0] % 6 == 0:
                frames.append(camera.render(physics))

        after = scene.execute(action, film)
        out[action] = (state, before, frames, after, camera.render(scene.physics))
    return out


@pytest.mark.render
def test_primitives_on_three_slots_are_read_with_the_games_names(wide, three_slot_primitives):
    from lor_sim.perception.action import recognise_action

    calibration, table = wide(3)[1:3]
    for action, (_, before, frames, _, _) in three_slot_primitives.items():
        for fps, every in ((FPS, 1), (FPS / 2, 2)):
            reading = recognise_action(frames[::every], before, calibration, table, fps=fps)
            assert reading.label == action, (action, fps, reading.reason, reading.features)


@pytest.mark.render
def test_the_watcher_reads_a_three_slot_video(wide, three_slot_primitives):
    from lor_sim.perception.watch import watch_frames

    calibration, table = wide(3)[1:3]
    frames, states, actions = [], [], []
    for action, (state, before, motion, after, rest_after) in three_slot_primitives.items():
        frames += [before] * 4 + motion + [rest_after] * 4
        states.append(state)
        actions.append(action)
    result = watch_frames(frames, calibration, table, fps=FPS)
    assert [a.label for a in result.actions] == actions
    assert [s.label for s in result.states[:-1]] == states  # each rest ends with the next state's arrangement
    assert result.states[-1].label == three_slot_primitives["G3"][3]


# ------------------------------------------------------------------ rail motions: merged, cut short, far touches


def test_an_arm_a_pixel_from_home_is_home_on_a_rail_but_a_new_thing_is_not():
    """The carriage still creeping home when the next primitive starts: the frame differs from the
    rest reference only along the arm's edges, which the rail's away score forgives."""
    from lor_sim.perception import segment as S

    reference = np.full((60, 80, 3), 90, np.uint8)
    reference[10:50, 20:24] = 230  # the arm at home, a bright bar
    reference[30:34, 24:40] = 230
    outside = np.zeros((60, 80), bool)
    outside[5:55, 10:45] = True  # the arm's surroundings
    crept = np.roll(reference, 1, axis=1)  # one pixel right
    assert S.away_score(crept, reference, outside) > S.AWAY_LEVEL  # the edges change
    assert S.away_score(crept, reference, outside, shift=S.RAIL_SHIFT) == 0.0
    moved = np.roll(reference, 6, axis=1)  # the arm under way
    assert S.away_score(moved, reference, outside, shift=S.RAIL_SHIFT) > S.AWAY_LEVEL
    dark = reference.copy()
    dark[40:55, 30:45] = 20  # something new beside the arm, where nothing was
    assert S.changed_share(dark, reference, outside, shift=S.RAIL_SHIFT) == pytest.approx(225 / 1750, abs=0.01)
    assert np.array_equal(S.changed_pixels(dark, reference, shift=0), S.changed_pixels(dark, reference))


def test_only_a_rail_watcher_forgives_a_pixel():
    from lor_sim.perception import segment as S
    from lor_sim.perception.watch import Watcher

    assert Watcher(_camera(), _wide_table(), FPS).shift == S.RAIL_SHIFT
    assert Watcher(_camera(), _table(), FPS).shift == 0  # the paper's table as it was


def _rail_grasp():
    """G1 (see the test above): down over slot 1, up, carried away (the hand gone), back."""
    track = _track((1, 0.15, 0.48), (2, 0.012, 0.48), (1, 0.15, 0.47), (8, None, 0), (1, 0.2, 0.3))
    return track, [0.0] * 6 + [0.3] * 4 + [0.0] * 3


def test_a_grasp_cut_short_after_its_carry_is_read_but_nothing_else(rail_view):
    """A video that ends while the arm comes home: a grasp whose carry is seen cannot read
    otherwise with more frames; a kick or a touch might still become a grasp."""
    from lor_sim.perception.action import classify_unfinished

    table, view = rail_view
    grasp, shares = _rail_grasp()
    cut = classify_unfinished(grasp[:11], table, view, 4.0, container=shares[:11])
    assert cut.label == "G1" and cut.confidence >= 0.5 and "ends during" in cut.reason
    before_carry = classify_unfinished(grasp[:5], table, view, 4.0, container=shares[:5])
    assert before_carry.label is None and before_carry.reason == "the video ends during this motion"
    still_down = classify_unfinished(grasp[:3], table, view, 4.0, container=shares[:3])
    assert still_down.label is None
    kick = _track((1, 0.15, 0.14), (1, 0.012, 0.135), (12, 0.012, 0.21), (2, 0.15, 0.21))
    assert classify_unfinished(kick, table, view, 4.0, container=[0.0] * 16).label is None
    assert classify_unfinished([None] * 5, table, view, 4.0).label is None
    two = _table()
    assert classify_unfinished(grasp[:11], two, hand_view(_camera(), two), 4.0).label is None  # never on two slots


def test_a_touch_seen_low_at_the_far_slot_is_still_a_touch_unless_carried(rail_view):
    """The far slot's touches are seen lower, close to LOW_LEVEL: never down at the surface and
    not carried, the motion is a touch with confidence; carried, it stays unknown."""
    from lor_sim.perception.action import LOW_LEVEL

    table, view = rail_view
    low_touch = _track((2, 0.15, 0.48), (2, LOW_LEVEL + 0.007, 0.48), (2, 0.15, 0.48))
    reading = classify(low_touch, table, view, 4.0, container=[0.0] * 6)
    assert reading.label == "T1" and reading.confidence >= 0.5, reading.features
    carried = classify(low_touch + [None] * 8, table, view, 4.0, container=[0.0] * 4 + [0.4] * 10)
    assert carried.label is None and carried.features["carry_score"] > 0
    assert "uncarried" not in classify(low_touch, _table(), hand_view(_camera(), _table()), 4.0).features
