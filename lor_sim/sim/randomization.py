"""Physical domain randomisation: one frozen dataclass of sampled parameters per game.

A :class:`Variation` holds multiplicative factors (1.0 = the scene as compiled) for
each object's mass, friction and size and for each actuator's gains.  It is *data*:
drawn once per game from the game's ``numpy.random.Generator`` by
:func:`sample_variation`, applied to the model in one place by
:func:`apply_variation` (which also restores the compiled model exactly, for
:meth:`Variation.nominal`), stored in recordings and in the JSON of whoever used it.

What each factor changes (all from the compiled values, never cumulatively):

* ``mass[i]``: the object body's mass, and its inertia (times ``mass * size**2``);
* ``friction[i]``: the object geom's sliding, torsional and rolling friction, and the
  explicit contact pairs it takes part in (a pair of two objects takes the geometric
  mean of their factors);
* ``size[i]``: the geom's size (sphere radius, box half-extents), bounding radius and
  bounding box; the abstraction and the placement read the sizes back from the model;
* ``actuator_gain[j]``: the position servo's stiffness ``kp`` and damping ``kv``.

After a change :func:`mujoco.mj_setConst` recomputes the model's derived constants
(inverse weights, subtree masses), exactly as the compiler does: applying
:meth:`Variation.nominal` gives back the compiled model bit for bit.

The camera-side variation (lights, colours, the camera's pose) is apart, in
:mod:`lor_sim.sim.appearance`: drawn once per scene rather than per game, and never
touching the motion.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

PHYSICAL_FIELDS = ("mass", "friction", "size", "actuator_gain")
"""The per-object (``mass``, ``friction``, ``size``) and per-actuator fields, in sampling order."""


@dataclasses.dataclass(frozen=True)
class VariationRanges:
    """Half-widths of the uniform relative ranges: a factor is drawn from ``[1 - r, 1 + r]``."""

    mass: float = 0.20
    friction: float = 0.20
    size: float = 0.05
    actuator_gain: float = 0.10

    def __post_init__(self):
        for name in PHYSICAL_FIELDS:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 <= value < 1):
                raise ValueError(f"variation range {name} must be a number in [0, 1), got {value!r}")

    def describe(self) -> dict:
        return {name: float(getattr(self, name)) for name in PHYSICAL_FIELDS}


DEFAULT_RANGES = VariationRanges()


@dataclasses.dataclass(frozen=True)
class Variation:
    """The sampled parameters of one game, as factors on the compiled model.

    ``mass``, ``friction`` and ``size`` have one factor per object body (in the
    order of :data:`lor_sim.sim.table_physics.OBJECT_BODIES`), ``actuator_gain`` one per
    actuator (model order).
    """

    mass: tuple[float, ...]
    friction: tuple[float, ...]
    size: tuple[float, ...]
    actuator_gain: tuple[float, ...]

    def __post_init__(self):
        for name in PHYSICAL_FIELDS:
            values = tuple(float(v) for v in getattr(self, name))
            if not all(math.isfinite(v) and v > 0 for v in values):
                raise ValueError(f"variation {name} factors must be positive and finite, got {values}")
            object.__setattr__(self, name, values)
        n = len(self.mass)
        if len(self.friction) != n or len(self.size) != n:
            raise ValueError(f"mass, friction and size need one factor per object, got "
                             f"{len(self.mass)}, {len(self.friction)}, {len(self.size)}")

    @classmethod
    def nominal(cls, n_objects: int, n_actuators: int) -> "Variation":
        """All factors 1: the scene as compiled."""
        return cls((1.0,) * n_objects, (1.0,) * n_objects, (1.0,) * n_objects, (1.0,) * n_actuators)

    @property
    def is_nominal(self) -> bool:
        return all(v == 1.0 for name in PHYSICAL_FIELDS for v in getattr(self, name))

    def to_dict(self) -> dict:
        """JSON-ready (floats round-trip exactly through ``json``)."""
        return {name: list(getattr(self, name)) for name in PHYSICAL_FIELDS}

    @classmethod
    def from_dict(cls, data: Mapping) -> "Variation":
        missing = [name for name in PHYSICAL_FIELDS if name not in data]
        if missing:
            raise ValueError(f"variation record lacks {missing}")
        return cls(**{name: tuple(data[name]) for name in PHYSICAL_FIELDS})


def sample_variation(rng: np.random.Generator, n_objects: int, n_actuators: int,
                     ranges: VariationRanges = DEFAULT_RANGES) -> Variation:
    """Factors uniform in ``[1 - r, 1 + r]``, drawn from ``rng`` field by field
    (mass, friction, size per object, then the actuator gains)."""
    def draw(r: float, n: int) -> tuple[float, ...]:
        return tuple(float(v) for v in rng.uniform(1.0 - r, 1.0 + r, size=n))

    return Variation(draw(ranges.mass, n_objects), draw(ranges.friction, n_objects),
                     draw(ranges.size, n_objects), draw(ranges.actuator_gain, n_actuators))


@dataclasses.dataclass(frozen=True, eq=False)
class NominalModel:
    """The compiled values :func:`apply_variation` scales (copies, read once per model)."""

    bodies: np.ndarray  # (n,) object body ids
    geoms: np.ndarray  # (n,) each object's (first) geom id
    body_mass: np.ndarray
    body_inertia: np.ndarray
    geom_size: np.ndarray
    geom_rbound: np.ndarray
    geom_aabb: np.ndarray
    geom_friction: np.ndarray
    pair_objects: tuple[tuple[int, ...], ...]  # per explicit pair: indices of its objects
    pair_friction: np.ndarray
    gainprm: np.ndarray  # (nu,) kp
    biasprm: np.ndarray  # (nu, 2) -kp, -kv

    @classmethod
    def read(cls, model: mujoco.MjModel, object_bodies: Sequence[str]) -> "NominalModel":
        bodies = np.array([model.body(name).id for name in object_bodies])
        geoms = np.array([model.body_geomadr[b] for b in bodies])
        index = {int(g): i for i, g in enumerate(geoms)}
        pairs = tuple(tuple(index[int(g)] for g in (model.pair_geom1[p], model.pair_geom2[p]) if int(g) in index)
                      for p in range(model.npair))
        return cls(bodies, geoms, model.body_mass[bodies].copy(), model.body_inertia[bodies].copy(),
                   model.geom_size[geoms].copy(), model.geom_rbound[geoms].copy(), model.geom_aabb[geoms].copy(),
                   model.geom_friction[geoms].copy(), pairs, model.pair_friction.copy(),
                   model.actuator_gainprm[:, 0].copy(), model.actuator_biasprm[:, 1:3].copy())


def apply_variation(model: mujoco.MjModel, data: mujoco.MjData, nominal: NominalModel,
                    variation: Variation) -> None:
    """Writes ``variation`` into ``model`` (from the nominal values), then recomputes the
    derived constants.  ``data``'s integration state is kept (``mj_setConst`` uses
    ``data`` as scratch space)."""
    n, nu = len(nominal.bodies), len(nominal.gainprm)
    if len(variation.mass) != n or len(variation.actuator_gain) != nu:
        raise ValueError(f"variation has {len(variation.mass)} objects and {len(variation.actuator_gain)} "
                         f"actuators; the model has {n} and {nu}")
    mass, friction, size = (np.array(getattr(variation, f)) for f in ("mass", "friction", "size"))
    gain = np.array(variation.actuator_gain)
    model.body_mass[nominal.bodies] = nominal.body_mass * mass
    model.body_inertia[nominal.bodies] = nominal.body_inertia * (mass * size**2)[:, None]
    model.geom_size[nominal.geoms] = nominal.geom_size * size[:, None]
    model.geom_rbound[nominal.geoms] = nominal.geom_rbound * size
    model.geom_aabb[nominal.geoms] = nominal.geom_aabb * size[:, None]
    model.geom_friction[nominal.geoms] = nominal.geom_friction * friction[:, None]
    for p, objects in enumerate(nominal.pair_objects):
        factor = float(np.prod(friction[list(objects)]) ** (1.0 / len(objects))) if objects else 1.0
        model.pair_friction[p] = nominal.pair_friction[p] * factor
    model.actuator_gainprm[:, 0] = nominal.gainprm * gain
    model.actuator_biasprm[:, 1:3] = nominal.biasprm * gain[:, None]
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    mujoco.mj_setConst(model, data)
    mujoco.mj_setState(model, data, state, spec)
    mujoco.mj_forward(model, data)


__all__ = ["DEFAULT_RANGES", "NominalModel", "PHYSICAL_FIELDS", "Variation", "VariationRanges",
           "apply_variation", "sample_variation"]
