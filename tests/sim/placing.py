"""Placing objects at exact offsets from their slots, for the mechanism tests."""

from __future__ import annotations

import mujoco
import numpy as np


def place(scene, objects):
    """``{body: (slot, (dx, dy))}`` placed at exactly those offsets, settled; returns the state read."""
    world = scene.world
    world.reset()
    for body, (slot, offset) in objects.items():
        world.place(body, slot, np.asarray(offset, dtype=float))
    mujoco.mj_forward(world.model, world.data)
    world.settle(min_time=0.3)
    scene.label = scene.abstract_state()
    return scene.label
