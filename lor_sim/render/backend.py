"""Choice of the offscreen OpenGL backend, made before MuJoCo is imported.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` (or ``dm_control``) is first
imported.  :func:`select_gl_backend` therefore has to run first:

* ``MUJOCO_GL`` set by the user -> kept as it is;
* unset -> ``egl`` if an EGL library can be loaded (Mesa's EGL renders on the CPU
  where there is no GPU), else ``osmesa`` if libOSMesa can be loaded;
* neither -> :class:`GLBackendUnavailable` saying what to install.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys


class GLBackendUnavailable(RuntimeError):
    """No offscreen OpenGL backend can be loaded on this machine."""


INSTALL_HINT = (
    "no offscreen OpenGL backend found: install Mesa's EGL (Debian/Ubuntu: "
    "apt-get install libegl1 libgl1 libgles2 libegl-mesa0) or OSMesa "
    "(apt-get install libosmesa6), or set MUJOCO_GL to a backend that works here"
)


def _loadable(*names: str) -> bool:
    for name in names:
        path = ctypes.util.find_library(name) or f"lib{name}.so.1"
        try:
            ctypes.CDLL(path)
            return True
        except OSError:
            continue
    return False


LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}
"""The library each offscreen backend needs (``lib<name>.so``)."""


def available_backends() -> list[str]:
    """Offscreen backends whose libraries load here, in order of preference."""
    return [backend for backend, library in LIBRARIES.items() if _loadable(library)]


def backends_hint() -> str:
    """Which offscreen backends load here, and how to choose one (or what to install)."""
    found = available_backends()
    if not found:
        return INSTALL_HINT
    return (f"offscreen backends that load here: {', '.join(found)} "
            f"(set MUJOCO_GL={found[0]}, or unset MUJOCO_GL to let lor_sim choose)")


def require_loadable(backend: str) -> None:
    """Raise :class:`GLBackendUnavailable` if ``backend`` is EGL or OSMesa and its library
    does not load here (other backends, such as glfw, are left to MuJoCo)."""
    library = LIBRARIES.get(backend.lower().strip())
    if library is not None and not _loadable(library):
        raise GLBackendUnavailable(f"MUJOCO_GL={backend} but lib{library} does not load on this machine; "
                                   + backends_hint())


def select_gl_backend() -> str:
    """Set ``MUJOCO_GL`` (if unset) and return the backend in force.

    Raises :class:`GLBackendUnavailable` when neither EGL nor OSMesa is present
    and the user did not choose a backend.  Warns on stderr if MuJoCo was
    already imported, since the choice can then no longer take effect.
    """
    chosen = os.environ.get("MUJOCO_GL")
    if chosen:
        return chosen
    backends = available_backends()
    if not backends:
        raise GLBackendUnavailable(INSTALL_HINT)
    if "mujoco" in sys.modules:
        print(
            "warning: mujoco was imported before the GL backend was chosen; "
            f"setting MUJOCO_GL={backends[0]} may not take effect",
            file=sys.stderr,
        )
    os.environ["MUJOCO_GL"] = backends[0]
    if backends[0] == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    else:
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    return backends[0]
