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



REQUIRE_EXTRAS = os.environ.get("LOR_SIM_REQUIRE_EXTRAS") == "1"
"""Set where the optional extras are installed (CI's extras run): a test that skips because
an extra did not import then fails, so a broken Ray, Minari/h5py or pymdptoolbox cannot pass."""


def _extra_skip(report) -> str | None:
    if not (REQUIRE_EXTRAS and report.skipped):
        return None
    reason = str(report.longrepr[-1] if isinstance(report.longrepr, tuple) else report.longrepr)
    return reason if '" extra' in reason else None


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    reason = _extra_skip(report)
    if reason is not None:
        report.outcome, report.longrepr = "failed", f"LOR_SIM_REQUIRE_EXTRAS=1 but the test skipped: {reason}"


def pytest_collectreport(report):
    reason = _extra_skip(report)
    if reason is not None:
        report.outcome, report.longrepr = "failed", f"LOR_SIM_REQUIRE_EXTRAS=1 but the module skipped: {reason}"
