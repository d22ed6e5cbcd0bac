"""Shared fixtures of the physics tests: one scene per test module (loading costs ~0.2 s)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def scene():
    from lor_sim.sim import RecyclingScene

    return RecyclingScene(seed=0)
