"""Shared fixtures of the render tests: a tiny MJCF scene and the GL skip rule.

The render tests draw real frames with the offscreen backend that
``lor_sim.render.backend`` chooses (EGL, which Mesa runs on the CPU where there is
no GPU).  They are skipped only where no backend exists at all.
"""

from __future__ import annotations


import pytest

from tests.conftest import NO_GL, NO_GL_REASON  # noqa: F401  (the skip rule lives there)

# A floor, a light that casts shadows, two named cameras and three objects like the
# game's (a box, a large ball and a small ball on a free joint that falls when stepped).
TINY_SCENE = """
<mujoco model="tiny_render_scene">
  <option timestep="0.01"/>
  <visual><headlight ambient="0.2 0.2 0.2"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1=".3 .35 .4" rgb2=".2 .25 .3"/>
    <material name="floor" texture="grid" texrepeat="4 4" reflectance="0.2"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0.5 -0.5 2.5" dir="-0.2 0.2 -1" castshadow="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" material="floor"/>
    <camera name="front" pos="0 -1.6 1.0" xyaxes="1 0 0 0 0.55 0.83"/>
    <camera name="top" pos="0 0 2.5" xyaxes="1 0 0 0 1 0"/>
    <body name="box" pos="-0.3 0 0.1">
      <geom type="box" size="0.1 0.1 0.1" rgba="0.8 0.5 0.2 1"/>
    </body>
    <body name="large_ball" pos="0.3 0 0.12">
      <geom type="sphere" size="0.12" rgba="0.2 0.4 0.9 1"/>
    </body>
    <body name="small_ball" pos="0 0.2 0.5">
      <freejoint/>
      <geom type="sphere" size="0.05" rgba="0.9 0.2 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def tiny_xml() -> str:
    """The MJCF text of the tiny scene."""
    return TINY_SCENE


@pytest.fixture
def camera_module():
    """``lor_sim.render.camera``, imported only by tests that render."""
    import lor_sim.render.camera as camera

    return camera


@pytest.fixture
def tiny_model(camera_module, tiny_xml):
    import mujoco

    return mujoco.MjModel.from_xml_string(tiny_xml)


@pytest.fixture
def tiny_data(tiny_model):
    import mujoco

    data = mujoco.MjData(tiny_model)
    mujoco.mj_forward(tiny_model, data)
    return data
