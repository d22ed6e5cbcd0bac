"""The recycling game in MuJoCo physics: scene, robot, primitives, env (paper §5).

The offscreen GL backend is chosen before MuJoCo is first imported.  Importing
this package registers the Gymnasium env ``lor_sim/RecyclingPhysics-v0``.
"""

from lor_sim.render.backend import select_gl_backend

try:
    select_gl_backend()
except Exception:  # no GL library here: physics still works, rendering will say why
    pass

from lor_sim.sim.appearance import AppearanceRanges, ViewingConditions  # noqa: E402
from lor_sim.sim.env import ENV_ID, RecyclingPhysicsEnv, register  # noqa: E402
from lor_sim.sim.faults import PhysicsFault, UnreadableState  # noqa: E402
from lor_sim.sim.scene import JITTER, MAX_JITTER, RecyclingScene, check_jitter, scene_jitter  # noqa: E402
from lor_sim.sim.randomization import Variation, VariationRanges  # noqa: E402
from lor_sim.sim.table_physics import CONTROL_TIMESTEP, TablePhysics, asset_hash  # noqa: E402

register()

__all__ = [
    "AppearanceRanges",
    "CONTROL_TIMESTEP",
    "ENV_ID",
    "JITTER",
    "MAX_JITTER",
    "PhysicsFault",
    "RecyclingPhysicsEnv",
    "RecyclingScene",
    "TablePhysics",
    "UnreadableState",
    "Variation",
    "VariationRanges",
    "ViewingConditions",
    "asset_hash",
    "check_jitter",
    "register",
    "scene_jitter",
]
