"""Offscreen frames from a named MuJoCo camera.

Importing this module chooses the GL backend (:func:`select_gl_backend`) before
it imports MuJoCo, so ``MUJOCO_GL`` is in force when MuJoCo reads it.  The
renderer takes either a raw ``mujoco.MjModel`` / ``mujoco.MjData`` pair or a
dm_control ``Physics`` (whose ``.model.ptr`` / ``.data.ptr`` are used), and
knows nothing of the scene beyond the camera's name.

Frames are ``(height, width, 3)`` uint8 RGB arrays that belong to the caller:
``mujoco.Renderer`` reuses its buffers, so each frame is rendered into a fresh
array that later renders never touch.
"""

from __future__ import annotations

from types import TracebackType
from typing import Any

import numpy as np

from lor_sim.render.backend import GLBackendUnavailable, backends_hint, require_loadable, select_gl_backend

GL_BACKEND = select_gl_backend()
"""The backend in force (``egl``, ``osmesa`` or whatever ``MUJOCO_GL`` said)."""

import mujoco  # noqa: E402  (must follow select_gl_backend)

MIN_WIDTH, MIN_HEIGHT = 640, 480
"""The smallest frame the videos use (the issue asks for 640x480 or more)."""


def as_model(model_or_physics: Any) -> mujoco.MjModel:
    """The ``MjModel`` of a model or of a dm_control ``Physics``."""
    if isinstance(model_or_physics, mujoco.MjModel):
        return model_or_physics
    ptr = getattr(getattr(model_or_physics, "model", None), "ptr", None)
    if isinstance(ptr, mujoco.MjModel):
        return ptr
    raise TypeError(
        f"expected a mujoco.MjModel or a dm_control Physics, got {type(model_or_physics).__name__}"
    )


def as_data(data_or_physics: Any) -> mujoco.MjData:
    """The ``MjData`` of a data object or of a dm_control ``Physics``."""
    if isinstance(data_or_physics, mujoco.MjData):
        return data_or_physics
    ptr = getattr(getattr(data_or_physics, "data", None), "ptr", None)
    if isinstance(ptr, mujoco.MjData):
        return ptr
    raise TypeError(
        f"expected a mujoco.MjData or a dm_control Physics, got {type(data_or_physics).__name__}"
    )


def camera_names(model: Any) -> list[str]:
    """Names of the model's cameras in id order (unnamed ones as ``#id``)."""
    m = as_model(model)
    return [m.camera(i).name or f"#{i}" for i in range(m.ncam)]


def camera_id(model: Any, camera: str) -> int:
    """Id of the named camera; ``ValueError`` listing the available ones if unknown."""
    m = as_model(model)
    cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cam < 0:
        available = ", ".join(repr(n) for n in camera_names(m)) or "none"
        raise ValueError(f"unknown camera {camera!r}; the model's cameras are: {available}")
    return cam


def _check_backend_in_force() -> None:
    """Fail clearly if MuJoCo was imported before the backend was chosen.

    MuJoCo picks its GL context class from ``MUJOCO_GL`` when it is first
    imported; if that happened before :func:`select_gl_backend`, it will try
    GLFW (a window system) and fail with an obscure ``gladLoadGL error``.
    """
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # another MuJoCo layout: nothing to compare
        return
    seen = getattr(gl_context, "_MUJOCO_GL", None)
    wanted = GL_BACKEND.lower().strip()
    if seen is not None and seen != wanted:
        raise RuntimeError(
            f"mujoco was imported with MUJOCO_GL={seen!r} before lor_sim chose {wanted!r}; "
            "import lor_sim.render.camera (or call lor_sim.render.backend.select_gl_backend()) "
            f"before mujoco or dm_control, or run with MUJOCO_GL={wanted} set"
        )


def ensure_offscreen_buffer(model: Any, width: int, height: int) -> None:
    """Enlarge the model's offscreen framebuffer to hold a ``width`` x ``height`` frame.

    MuJoCo sizes the buffer from ``<visual><global offwidth=... offheight=.../>``
    (default 640x480); this raises ``model.vis.global_.offwidth/offheight`` in
    place where they are too small, which only affects rendering.
    """
    m = as_model(model)
    m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), int(width))
    m.vis.global_.offheight = max(int(m.vis.global_.offheight), int(height))


class OffscreenRenderer:
    """Renders RGB frames of one named camera; a context manager owning a GL context.

    Args:
        model: ``mujoco.MjModel`` or dm_control ``Physics``.
        width, height: frame size in pixels, at least 640x480.  The model's
            offscreen buffer is enlarged if needed (:func:`ensure_offscreen_buffer`).
        camera: name of a camera in the model.
        shadows: draw shadows of lights with ``castshadow`` (the costliest
            effect on a CPU renderer).
        reflections: draw reflections of reflective materials.
        shadow_size: if given, the side in pixels of the shadow map
            (``<visual><quality shadowsize=.../>``, MuJoCo's default 4096),
            set on the model before the GL context is made.  On a CPU
            rasteriser 1024 renders about 3x faster than 4096, with softer
            shadow edges.
        minimum: the smallest ``(width, height)`` accepted; a video's frames
            are at least :data:`MIN_WIDTH` x :data:`MIN_HEIGHT`, a tile of a
            grid video (which is larger as a whole) may be smaller.

    Use as ``with OffscreenRenderer(model, camera="front") as r: frame = r.render(data)``.
    """

    def __init__(
        self,
        model: Any,
        width: int = 640,
        height: int = 480,
        camera: str = "front",
        shadows: bool = True,
        reflections: bool = True,
        shadow_size: int | None = None,
        minimum: tuple[int, int] = (MIN_WIDTH, MIN_HEIGHT),
    ) -> None:
        if width < minimum[0] or height < minimum[1]:
            raise ValueError(
                f"frame size {width}x{height} is below the minimum {minimum[0]}x{minimum[1]}"
            )
        self._model = as_model(model)
        self.camera = camera
        self.camera_id = camera_id(self._model, camera)
        self.width = int(width)
        self.height = int(height)
        self.shadows = bool(shadows)
        self.reflections = bool(reflections)
        _check_backend_in_force()
        ensure_offscreen_buffer(self._model, self.width, self.height)
        if shadow_size is not None:
            if shadow_size < 1:
                raise ValueError(f"shadow_size must be positive, got {shadow_size}")
            self._model.vis.quality.shadowsize = int(shadow_size)
        require_loadable(GL_BACKEND)
        try:
            self._renderer: mujoco.Renderer | None = mujoco.Renderer(
                self._model, height=self.height, width=self.width
            )
        except ValueError:
            raise
        except Exception as err:  # the GL context could not be made: say which backends would work
            raise GLBackendUnavailable(
                f"could not create an offscreen GL context with MUJOCO_GL={GL_BACKEND} "
                f"({type(err).__name__}: {err}); {backends_hint()}"
            ) from err

    def render(self, data: Any) -> np.ndarray:
        """A ``(height, width, 3)`` uint8 RGB frame of ``data`` seen from the camera.

        ``data`` is the ``MjData`` (or ``Physics``) of the same model, with
        positions up to date (after ``mj_step`` or ``mj_forward``).  The array is
        new on every call.
        """
        if self._renderer is None:
            raise RuntimeError(f"renderer for camera {self.camera!r} was closed")
        self._renderer.update_scene(as_data(data), camera=self.camera_id)
        flags = self._renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.reflections
        frame = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self._renderer.render(out=frame)
        return frame

    def close(self) -> None:
        """Free the GL context; safe to call twice."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return (
            f"OffscreenRenderer(camera={self.camera!r}, {self.width}x{self.height}, "
            f"shadows={self.shadows}, reflections={self.reflections}, backend={GL_BACKEND!r})"
        )
