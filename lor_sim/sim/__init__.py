"""The recycling game in MuJoCo physics: scene, robot, primitives, env (paper §5).

The offscreen GL backend is chosen before MuJoCo is first imported.
"""

from lor_sim.render.backend import select_gl_backend

try:
    select_gl_backend()
except Exception:  # no GL here: physics still works, rendering will say why not
    pass

from lor_sim.sim.faults import PhysicsFault, UnreadableState  # noqa: E402
from lor_sim.sim.grounding import RecyclingScene  # noqa: E402

__all__ = ["PhysicsFault", "RecyclingScene", "UnreadableState"]
