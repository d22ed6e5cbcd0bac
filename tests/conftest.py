"""Suite-wide rules: tests marked ``render`` draw real frames with the offscreen backend
that ``lor_sim.render.backend`` chooses (EGL, which Mesa runs on the CPU where there is
no GPU); they are skipped only where no backend exists at all, with the reason."""

from __future__ import annotations

import os

import pytest

from lor_sim.render.backend import INSTALL_HINT, available_backends

NO_GL = not os.environ.get("MUJOCO_GL") and not available_backends()

NO_GL_REASON = (
    "no offscreen GL backend here (neither EGL nor OSMesa loads, MUJOCO_GL unset): " + INSTALL_HINT
)


def pytest_collection_modifyitems(config, items):
    """Skip the tests marked ``render`` where no GL backend exists, saying why."""
    if not NO_GL:
        return
    skip = pytest.mark.skip(reason=NO_GL_REASON)
    for item in items:
        if item.get_closest_marker("render") is not None:
            item.add_marker(skip)

