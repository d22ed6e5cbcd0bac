"""Gymnasium registration of the package's environments (lazy: no MuJoCo import)."""

from __future__ import annotations

import gymnasium as gym

SYMBOLIC_ID = "lor_sim/Recycling-v0"
PHYSICS_ID = "lor_sim/RecyclingPhysics-v0"


def register_envs() -> None:
    """Register both envs once; later calls do nothing."""
    registry = gym.envs.registration.registry
    if SYMBOLIC_ID not in registry:
        gym.register(id=SYMBOLIC_ID, entry_point="lor_sim.game.env:RecyclingEnv", max_episode_steps=200)
    if PHYSICS_ID not in registry:
        gym.register(id=PHYSICS_ID, entry_point="lor_sim.sim.env:RecyclingPhysicsEnv", max_episode_steps=200)
