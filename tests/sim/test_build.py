"""The scene built in memory from the table's size (``lor_sim.sim.build``, ``lor_sim.sim.layout``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.sim import table_physics  # chooses the GL backend before MuJoCo is imported
from lor_sim.placement import TABLE_SLOTS
from lor_sim.sim.build import build_model
from lor_sim.sim.layout import PITCH, TableLayout
from lor_sim.sim.robot import UnreachableError

import mujoco  # noqa: E402  (after lor_sim.sim, see lor_sim.render.backend)


def model_differences(a: mujoco.MjModel, b: mujoco.MjModel) -> list[str]:
    """Every array or number of the two compiled models that differs (names included)."""
    out = []
    for name in dir(a):
        if name.startswith("_"):
            continue
        try:
            va, vb = getattr(a, name), getattr(b, name)
        except Exception:  # noqa: BLE001 -- properties some models lack
            continue
        if isinstance(va, np.ndarray):
            if va.shape != vb.shape or not np.array_equal(va, vb, equal_nan=True):
                out.append(name)
        elif isinstance(va, (int, float, bytes, str)) and va != vb:
            out.append(name)
    return out


def test_two_slot_scene_built_in_memory_is_the_scene_file():
    """The paper's table built from its size compiles to the very model of ``assets/scene.xml``:
    every array (geometry, contacts, inertias, names, keyframe), so its physics is the same bit for bit."""
    reference = mujoco.MjModel.from_xml_path(str(table_physics.scene_path()))
    built = build_model(2)
    assert reference.nbody == built.nbody and reference.ngeom == built.ngeom
    assert model_differences(reference, built) == []


def test_model_comparison_can_fail():
    assert "geom_size" in model_differences(build_model(2), build_model(3))


@pytest.mark.parametrize("slots", range(3, TABLE_SLOTS[1] + 1))
def test_wider_tables_compile_step_and_name_every_part(slots):
    model = build_model(slots)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_step(model, data, 400)
    warnings = {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(data.warning.number) if n}
    assert not warnings, f"MuJoCo warnings while stepping the {slots}-slot scene: {warnings}"
    layout = TableLayout(slots)
    centres = np.array([data.site(layout.site_name(i)).xpos for i in range(slots)])
    assert np.allclose(-np.diff(centres[:, 1]), PITCH), "slots in a row, a pitch apart, left to right"
    assert np.all(np.diff(centres[:, 2]) < 0), "each slot's floor above the one on its right (the ramps rise left)"
    for kind in ("large_ball", "box", "small_ball"):
        for i in range(slots):  # enough objects for the fullest state
            assert model.jnt_type[model.body(f"{kind}_{i}").jntadr[0]] == mujoco.mjtJoint.mjJNT_FREE
    assert model.nu == 7 and model.actuator(6).name == "rail" and model.joint("rail").type == mujoco.mjtJoint.mjJNT_SLIDE
    assert data.qpos[model.joint("rail").qposadr[0]] == pytest.approx(layout.home_station, abs=1e-3)
    assert model.na == 1 and data.act[0] == pytest.approx(layout.home_station), "the rail servo's set point"
    # the table top covers every slot and the sweeper's travel starts and ends off it
    top = model.geom("table_top")
    assert top.size[1] * 2 == pytest.approx(PITCH * (slots - 1) + 0.36)
    # fingers x balls, small ball x large ball and box, small ball x small ball (softer, on a rail table)
    assert model.ncam == 4 and model.npair == 2 * 2 * slots + 2 * slots * slots + slots * (slots - 1) // 2
    soft = [p for p in range(model.npair)
            if {model.geom(model.pair_geom1[p]).name[:6], model.geom(model.pair_geom2[p]).name[:6]} == {"small_"}]
    assert len(soft) == slots * (slots - 1) // 2 and all(model.pair_solref[p][0] == 0.02 for p in soft)
    # parked objects sleep on a rail table, and every object starts parked
    assert model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    objects = [model.body(f"{kind}_{i}").id for kind in ("large_ball", "box", "small_ball") for i in range(slots)]
    assert np.all(data.tree_asleep[model.body_treeid[objects]] >= 0), "parked objects asleep from the start"


def test_table_sizes_out_of_range_are_refused():
    for slots in (1, TABLE_SLOTS[1] + 1, 2.5, True):
        with pytest.raises(ValueError, match="the robot's table has 2 to 6 slots"):
            TableLayout(slots)


def test_every_primitive_of_a_wide_table_is_planned_within_reach_and_the_rail():
    world = table_physics.TablePhysics(slots=4)
    assert list(world.motions) == [v + s for v in "TKG" for s in "1234"]
    low, high = world.layout.rail_range
    home = world.layout.home_station
    for name, motion in world.motions.items():
        assert motion.ctrl.shape[1] == 7 and np.all(np.isfinite(motion.ctrl))
        set_point = home + np.cumsum(motion.ctrl[:, 6]) * world.control_timestep  # the servo integrates it
        assert np.all((set_point >= low) & (set_point <= high)), name
        assert set_point[-1] == pytest.approx(home), f"{name} ends at home"
    kick = dict((p, (a, b)) for p, a, b in world.motions["K4"].phases)
    strike = world.motions["K4"].ctrl[kick["strike"][0]:kick["strike"][1]]
    kick1 = world.motions["K2"].ctrl[dict((p, (a, b)) for p, a, b in world.motions["K2"].phases)["strike"][0]:]
    assert strike[:, 6].max() > kick1[:, 6].max() + 0.1 and np.ptp(strike[:, :5], axis=0).max() < 1e-12, \
        "on a rail the carriage strikes (faster at a slot with more ramps on its left), the arm's joints held"
    assert "backstop" in kick and "backstop" not in dict((p, 0) for p, _, _ in world.motions["K1"].phases)


def test_an_unreachable_slot_is_an_error_naming_it():
    from lor_sim.sim.primitives import plan_primitive

    with pytest.raises(UnreachableError, match="wrist"):
        plan_primitive("TL", (0.4, 0.9, 0.4), (0.3, -0.43, 0.3), 0.02)


def test_scene_command_writes_a_scene_a_viewer_opens(tmp_path, capsys):
    out, summary = tmp_path / "scene3.xml", tmp_path / "scene3.json"
    assert main(["scene", "--slots", "3", "--out", str(out), "--json", str(summary)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nbody == build_model(3).nbody and model.nu == 7
    data = json.loads(summary.read_text())
    assert data["slots"] == 3 and data["rail"] is True and list(data["slot_centres"]) == ["1", "2", "3"]
    assert "wrote" in capsys.readouterr().out


def test_scene_command_refuses_a_table_it_cannot_build(tmp_path, capsys):
    out = tmp_path / "scene1.xml"
    assert main(["scene", "--slots", "1", "--out", str(out)]) == 2
    assert "error: the robot's table has 2 to 6 slots" in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == []
