"""Typed faults of the physics run, detected after each primitive.

A *divergence* is any of: a MuJoCo warning counter that rose (``mjWARN_BADQACC``,
contact buffer full, ...), a non-finite ``qpos``/``qvel``/``qacc``, or an object
outside the world's bounds.  :func:`check_divergence` finds them, resets the
warning counters it reported, and raises :class:`PhysicsFault`.
"""

from __future__ import annotations

import mujoco
import numpy as np

WORLD_BOUNDS = np.array([[-3.0, -3.0, -2.0], [3.0, 3.0, 3.0]])
"""Lower and upper corners (world metres) every body must stay within."""


class PhysicsFault(RuntimeError):
    """The physics diverged during a primitive; the scene must be restarted.

    ``primitive`` is the primitive that was running (e.g. ``"KR"``), ``state`` the
    game state it started from (e.g. ``"(c, b)"``) and ``warning`` what was found.
    """

    def __init__(self, primitive: str | None, state: str | None, warning: str):
        self.primitive, self.state, self.warning = primitive, state, warning
        super().__init__(f"physics fault during {primitive} from {state}: {warning}")

    def as_dict(self) -> dict:
        return {"type": type(self).__name__, "primitive": self.primitive,
                "state": self.state, "warning": self.warning}


class UnreadableState(PhysicsFault):
    """The primitive ended in a physics state with no honest game label."""


def _warning_names() -> list[str]:
    return [mujoco.mjtWarning(i).name for i in range(mujoco.mjtWarning.mjNWARNING.value)]


WARNING_NAMES = _warning_names()


def find_divergence(model: mujoco.MjModel, data: mujoco.MjData, body_ids) -> str | None:
    """A description of what diverged, or ``None``; resets reported warnings."""
    problems = []
    counts = np.array(data.warning.number)
    for index in np.flatnonzero(counts):
        problems.append(f"{WARNING_NAMES[index]} x{counts[index]} "
                        f"(info {data.warning[index].lastinfo})")
    data.warning.number[:] = 0
    for field in ("qpos", "qvel", "qacc"):
        values = getattr(data, field)
        if not np.all(np.isfinite(values)):
            bad = np.flatnonzero(~np.isfinite(values))
            problems.append(f"non-finite {field} at indices {bad[:8].tolist()}")
    positions = data.xpos[body_ids]
    outside = np.any((positions < WORLD_BOUNDS[0]) | (positions > WORLD_BOUNDS[1]), axis=1)
    for body in np.asarray(body_ids)[outside]:
        problems.append(f"body {model.body(body).name!r} left the world at "
                        f"{np.round(data.xpos[body], 3).tolist()}")
    return "; ".join(problems) if problems else None
