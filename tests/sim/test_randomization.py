"""Physical domain randomisation: sampled as data, applied in one place, restorable, seeded."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from lor_sim.sim import RecyclingScene, Variation, VariationRanges
from lor_sim.sim.randomization import DEFAULT_RANGES, NominalModel, apply_variation, sample_variation
from lor_sim.sim.table_physics import OBJECT_BODIES, TablePhysics, scene_path

FIELDS = ("body_mass", "body_inertia", "geom_size", "geom_rbound", "geom_aabb", "geom_friction", "pair_friction",
          "actuator_gainprm", "actuator_biasprm", "body_invweight0", "dof_invweight0", "body_subtreemass")


def _snapshot(model) -> dict:
    return {name: getattr(model, name).copy() for name in FIELDS}


def test_samples_lie_in_the_ranges_and_follow_the_generator():
    draws = [sample_variation(np.random.default_rng(seed), 6, 6) for seed in range(200)]
    for field, r in DEFAULT_RANGES.describe().items():
        values = np.array([getattr(v, field) for v in draws])
        assert values.min() >= 1 - r and values.max() <= 1 + r
        assert values.min() < 1 - 0.8 * r and values.max() > 1 + 0.8 * r  # the range is used
    assert sample_variation(np.random.default_rng(3), 6, 6) == sample_variation(np.random.default_rng(3), 6, 6)
    assert sample_variation(np.random.default_rng(3), 6, 6) != sample_variation(np.random.default_rng(4), 6, 6)


def test_variation_and_ranges_refuse_nonsense():
    with pytest.raises(ValueError, match="positive and finite"):
        Variation((1.0, -1.0), (1.0, 1.0), (1.0, 1.0), (1.0,))
    with pytest.raises(ValueError, match="one factor per object"):
        Variation((1.0, 1.0), (1.0,), (1.0, 1.0), (1.0,))
    with pytest.raises(ValueError, match="in \\[0, 1\\)"):
        VariationRanges(mass=1.5)
    with pytest.raises(ValueError, match="in \\[0, 1\\)"):
        VariationRanges(size=float("nan"))
    v = sample_variation(np.random.default_rng(0), 6, 6)
    assert Variation.from_dict(v.to_dict()) == v and not v.is_nominal
    assert Variation.nominal(6, 6).is_nominal


def test_applying_a_variation_scales_the_model_and_nominal_restores_it_bit_for_bit():
    world = TablePhysics()
    model = world.model
    compiled = _snapshot(model)
    v = sample_variation(np.random.default_rng(7), len(OBJECT_BODIES), model.nu)
    world.apply_variation(v)
    for i, name in enumerate(OBJECT_BODIES):
        body, geom = model.body(name).id, model.body(name).geomadr[0]
        assert model.body_mass[body] == pytest.approx(compiled["body_mass"][body] * v.mass[i])
        np.testing.assert_allclose(model.geom_size[geom], compiled["geom_size"][geom] * v.size[i])
        np.testing.assert_allclose(model.geom_friction[geom], compiled["geom_friction"][geom] * v.friction[i])
        assert world.weights[name] == pytest.approx(model.body_mass[body] * 9.81)
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], compiled["actuator_gainprm"][:, 0] * v.actuator_gain)
    np.testing.assert_allclose(model.actuator_biasprm[:, 1], -model.actuator_gainprm[:, 0])  # a servo, not offset
    assert not np.array_equal(model.body_invweight0, compiled["body_invweight0"])  # constants recomputed
    world.apply_variation(Variation.nominal(len(OBJECT_BODIES), model.nu))
    fresh = mujoco.MjModel.from_xml_path(str(scene_path()))
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(model, name), getattr(fresh, name), err_msg=name)


def test_apply_keeps_the_integration_state():
    world = TablePhysics()
    world.place("box_0", "left")
    mujoco.mj_step(world.model, world.data, 20)
    before = world.get_state()
    apply_variation(world.model, world.data, NominalModel.read(world.model, OBJECT_BODIES),
                    sample_variation(np.random.default_rng(1), len(OBJECT_BODIES), world.model.nu))
    np.testing.assert_array_equal(world.get_state(), before)


def test_every_game_draws_its_own_variation_and_the_abstraction_reads_its_sizes():
    scene = RecyclingScene(seed=11, jitter=0.015, randomize=True)
    seen = {scene.variation}
    for label in ("(b, c)", "(B, b)", "(c, 0)"):
        scene.arrange(label)
        seen.add(scene.variation)
        for i, name in enumerate(OBJECT_BODIES):
            nominal = scene.world.nominal.geom_size[i][0 if "ball" in name else 2]
            assert scene.geometry.object_half_heights[name] == pytest.approx(nominal * scene.variation.size[i])
        assert scene.abstract_state() == label
    assert len(seen) == 4
    scene.arrange("(0, B)")
    assert scene.execute("TR") == "(0, 0)"
    before = scene.variation
    scene.execute("TL")  # the action at the empty table restarts the game: a new draw
    assert scene.variation != before and scene.label != "(0, 0)"


def test_same_seed_same_variations_and_nominal_without_randomize():
    a = RecyclingScene(seed=5, randomize=True)
    b = RecyclingScene(seed=5, randomize=True)
    assert a.variation == b.variation and not a.variation.is_nominal
    a.arrange("(c, b)")
    b.arrange("(c, b)")
    assert a.variation == b.variation
    np.testing.assert_array_equal(a.get_state(), b.get_state())
    plain = RecyclingScene(seed=5)
    plain.arrange("(c, b)")
    assert plain.variation.is_nominal


def test_a_randomised_scene_draws_its_viewing_conditions_once_and_they_never_move_anything():
    """``randomize`` also varies the look (lights, cameras within 2 cm / 2 degrees, colours), drawn
    once per scene from its Generator: the same seed gives the same look, every game keeps it,
    and rendering conditions change no motion."""
    from lor_sim.sim.appearance import ViewingConditions
    from lor_sim.sim.scene import world_signature

    a, b = RecyclingScene(seed=8, randomize=True), RecyclingScene(seed=8, randomize=True)
    assert a.viewing == b.viewing != ViewingConditions()
    front = a.viewing.camera("front")
    assert max(map(abs, front.offset)) <= 0.02 and max(map(abs, front.turn_deg)) <= 2.0
    look = a.viewing
    a.arrange("(b, c)")
    assert a.execute("KL") == "(0, c)" and a.viewing == look  # a new game, the same look
    assert RecyclingScene(seed=8).viewing == ViewingConditions()
    assert RecyclingScene(seed=8, randomize=True, appearance=None).viewing == ViewingConditions()
    cam = mujoco.mj_name2id(a.world.model, mujoco.mjtObj.mjOBJ_CAMERA, "front")
    moved = a.world.model.cam_pos[cam].copy()
    a.set_viewing(ViewingConditions())  # undone exactly
    np.testing.assert_array_equal(a.world.model.cam_pos[cam], RecyclingScene(seed=0).world.model.cam_pos[cam])
    a.set_viewing(look)
    np.testing.assert_array_equal(a.world.model.cam_pos[cam], moved)
    # the look takes part in the signature: a randomised cache from before it is not reused
    assert world_signature(0.01, True)["appearance_ranges"] and world_signature(0.01, False)["appearance_ranges"] is None
    # the same physics under any look
    c, d = RecyclingScene(seed=3, randomize=True, appearance=None), RecyclingScene(seed=3, randomize=True, appearance=None)
    d.set_viewing(look)
    for scene in (c, d):
        scene.arrange("(B, b)")
        scene.execute("KR")
    np.testing.assert_array_equal(c.get_state(), d.get_state())


def test_trajectory_files_store_the_fields_a_variation_has():
    """``recording`` (no MuJoCo import) keeps its own copy of the field names; it must stay the
    variation's, or a randomised trajectory would lose a field."""
    from lor_sim.recording import VARIATION_FIELDS
    from lor_sim.sim.randomization import PHYSICAL_FIELDS

    assert VARIATION_FIELDS == PHYSICAL_FIELDS
    assert set(PHYSICAL_FIELDS) == {f.name for f in dataclasses.fields(Variation)}
