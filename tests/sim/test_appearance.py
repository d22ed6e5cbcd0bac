"""Viewing conditions: sampled from a generator, JSON-able, applied in one place, restored, and
never touching the physics."""

import numpy as np
import pytest

from lor_sim.sim.appearance import (
    AppearanceRanges,
    CameraChange,
    ViewingConditions,
    applied,
    apply_conditions,
    restore_conditions,
    sample_conditions,
)


def _visual(model):
    return [a.copy() for a in (model.light_pos, model.light_diffuse, model.light_specular, model.cam_pos,
                                model.cam_quat, model.mat_rgba, model.vis.headlight.diffuse)]


def test_same_generator_same_conditions_and_json_round_trip(scene):
    model = scene.physics.model.ptr
    a = sample_conditions(model, np.random.default_rng(3))
    b = sample_conditions(model, np.random.default_rng(3))
    assert a == b != sample_conditions(model, np.random.default_rng(4))
    assert ViewingConditions.from_dict(a.to_dict()) == a
    with pytest.raises(ValueError, match="not viewing conditions"):
        ViewingConditions.from_dict({"lights": []})


def test_conditions_stay_within_their_ranges(scene):
    model = scene.physics.model.ptr
    ranges = AppearanceRanges()
    for seed in range(20):
        c = sample_conditions(model, np.random.default_rng(seed), ranges)
        for cam in c.cameras:
            assert max(abs(v) for v in cam.offset) <= ranges.camera_shift
            assert max(abs(v) for v in cam.turn_deg) <= ranges.camera_turn_deg
        for light in c.lights:
            assert ranges.intensity[0] <= light.intensity <= ranges.intensity[1]
            assert all(1 - ranges.tint <= v <= 1 for v in light.colour)


def test_apply_then_restore_gives_back_the_model(scene):
    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    before = _visual(model)
    conditions = sample_conditions(model, np.random.default_rng(0))
    saved = apply_conditions(model, conditions, data)
    assert not all(np.array_equal(x, y) for x, y in zip(before, _visual(model)))
    restore_conditions(model, saved, data)
    assert all(np.array_equal(x, y) for x, y in zip(before, _visual(model)))
    with applied(model, conditions, data):
        pass
    assert all(np.array_equal(x, y) for x, y in zip(before, _visual(model)))


def test_the_camera_turns_by_the_angle_asked(scene):
    import mujoco

    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    cam = model.camera("front").id
    mujoco.mj_forward(model, data)
    before = data.cam_xmat[cam].reshape(3, 3).copy()
    with applied(model, ViewingConditions(cameras=(CameraChange("front", (0.0, 0.0, 0.0), (0.0, 2.0, 0.0)),)), data):
        after = data.cam_xmat[cam].reshape(3, 3).copy()
    angle = np.degrees(np.arccos(np.clip((np.trace(before.T @ after) - 1) / 2, -1, 1)))
    assert angle == pytest.approx(2.0, abs=1e-6)


def test_unknown_names_are_refused(scene):
    with pytest.raises(ValueError, match="no camera named 'nowhere'"):
        apply_conditions(scene.physics.model.ptr, ViewingConditions(cameras=(CameraChange("nowhere"),)))


def test_the_physics_is_the_same_under_any_viewing():
    """Same seed, same primitives, bit-identical states, whatever the lights, camera and colours."""
    from lor_sim.sim import RecyclingScene

    def run(conditions):
        scene = RecyclingScene(seed=7)
        with applied(scene.physics.model.ptr, conditions, scene.physics.data.ptr):
            for action in ("KL", "GR", "TL"):
                scene.execute(action)
        return scene.get_state()

    model = RecyclingScene(seed=0).physics.model.ptr
    assert np.array_equal(run(ViewingConditions()), run(sample_conditions(model, np.random.default_rng(1))))
