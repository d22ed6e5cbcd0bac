"""The MuJoCo assets compile, step without warnings, and name what the code reads."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.sim import table_physics  # chooses the GL backend before MuJoCo is imported
from lor_sim.sim.robot import fingertip_position, solve_ik

import mujoco  # noqa: E402  (after lor_sim.sim, see lor_sim.render.backend)


def test_scene_compiles_and_steps_without_warnings():
    model = mujoco.MjModel.from_xml_path(str(table_physics.scene_path()))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_step(model, data, 500)
    warnings = {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(data.warning.number) if n}
    assert not warnings, f"MuJoCo warnings while stepping the scene: {warnings}"


def test_scene_names():
    model = mujoco.MjModel.from_xml_path(str(table_physics.scene_path()))
    for kind in ("large_ball", "small_ball", "box"):
        for i in (0, 1):
            body = model.body(f"{kind}_{i}")
            assert model.jnt_type[body.jntadr[0]] == mujoco.mjtJoint.mjJNT_FREE
    for site in ("slot_left", "slot_right", "container"):
        model.site(site)
    assert model.geom("table_top").type[0] == mujoco.mjtGeom.mjGEOM_BOX
    for camera in ("front", "top"):
        model.camera(camera)
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_parked_objects_collide_with_nothing(scene):
    scene.arrange("(0, 0)")
    data = scene.world.data
    names = {scene.world.model.geom(g).name for c in data.contact[:data.ncon]
             for g in (c.geom1, c.geom2)}
    assert not names & set(table_physics.OBJECT_BODIES), f"parked objects in contact: {names}"


@pytest.mark.parametrize("target", [(0.40, 0.12, 0.418), (0.40, -0.12, 0.55),
                                    (0.30, -0.43, 0.57), (0.30, 0.0, 0.70)])
def test_closed_form_ik_reaches_target(scene, target):
    pose = solve_ik(target)
    np.testing.assert_allclose(fingertip_position(pose.joints), target, atol=1e-9)
    physics = scene.physics
    with physics.reset_context():
        physics.named.data.qpos[["joint1", "joint2", "joint3", "joint4", "joint5"]] = pose.joints
    np.testing.assert_allclose(physics.named.data.site_xpos["grip"], target, atol=1e-6)


def test_motions_are_planned_once(scene):
    motions = scene.world.motions
    assert set(motions) == {"TL", "TR", "KL", "KR", "GL", "GR"}
    for motion in motions.values():
        assert not motion.ctrl.flags.writeable
        assert motion.ctrl.shape[1] == scene.physics.model.nu


def test_model_xml_and_hash(scene):
    assert "<mujoco" in scene.model_xml()
    assert len(scene.asset_hash) == 64


def test_the_playing_surface_is_the_one_its_design_generates():
    """``assets/scene.xml``'s surface block is what ``scripts/table_surface.py`` writes from its design."""
    from tests.scripts import load_script

    module = load_script("table_surface")
    text = module.SCENE.read_text()
    assert module.render_scene(text) == text, "run python scripts/table_surface.py"
    _, heights = module.surface_lines()
    assert all(0.0 <= h - 0.40 <= 0.008 for h in heights.values()), heights  # within the rest tolerance


def test_slot_sites_sit_on_the_pads_and_objects_keep_their_looks():
    model = mujoco.MjModel.from_xml_path(str(table_physics.scene_path()))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for slot in ("left", "right"):
        site = data.site(f"slot_{slot}").xpos
        pad = model.geom(f"surface_{slot}_pad")
        top = data.geom(f"surface_{slot}_pad").xpos[2] + pad.size[2]
        assert abs(top - site[2]) < 0.0005 and np.allclose(data.geom(f"surface_{slot}_pad").xpos[:2], site[:2])
    colours = {name: tuple(model.mat(name).rgba.round(2)) for name in ("large_ball", "box", "small_ball", "felt")}
    assert colours == {"large_ball": (0.85, 0.15, 0.12, 1.0), "box": (0.95, 0.7, 0.15, 1.0),
                       "small_ball": (0.2, 0.55, 0.95, 1.0), "felt": (0.16, 0.42, 0.28, 1.0)}
