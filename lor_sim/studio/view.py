"""The robot seen live in the browser, and the clock that keeps its physics in real time.

:class:`CameraStream` is the page's view: the scene camera rendered offscreen (EGL; Mesa
draws on the CPU where there is no GPU) every other control step or so -- :data:`STREAM_FPS`
frames per simulated second, so as many per second of wall clock in real time -- JPEG-encoded
and sent to every tab as a binary WebSocket message.  A browser only decodes and draws them,
which any browser does at this rate, with or without a GPU.

:class:`LiveView` also shows the scene in MuJoCo Studio's web viewer (``mujoco.studio``), an
interactive 3D view (orbit, zoom, pick) that the browser renders itself: a WebAssembly client
draws the model with WebGL, and the simulation state is streamed to it over one
HTTP/WebSocket port.  It is meant for a browser with a GPU: in headless Chromium on two CPU
cores (WebGL drawn by SwiftShader) it drew about one frame per second, which is why the
page's own view is the camera stream.  The viewer is given its own copy of the model and of
the data: after every control step the physics' integration state is copied into the view's
data and sent.  Whatever a browser does in the viewer (drag a body, reset, change an option,
drop a model file) reaches that copy only and is overwritten at the next step, so the physics
the game is played in is touched by the studio's own messages alone.  The viewer shows the
model's nominal sizes; a randomised game's objects differ from them by a few per cent.

:class:`Pacer` is the callback that holds the physics to the wall clock: after each
control step it sleeps until the simulated time, divided by ``speed``, has passed
(``speed`` 0: as fast as the machine goes), and it counts how late the physics ran.
"""

from __future__ import annotations

import contextlib
import copy
import io
import socket
import time
from dataclasses import dataclass, field

from lor_sim.render import camera as _gl  # noqa: F401 - chooses the GL backend before MuJoCo loads

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

STREAM_FPS = 35.0
"""Frames per simulated second of the page's view (control steps of 20 ms: 20 or 40 ms apart)."""
STREAM_SIZE = (640, 480)
JPEG_QUALITY = 80
VIEW_HZ = 50.0
"""At most this many states per second go to the viewer (one per 20 ms control step)."""
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
"""Addresses that only this machine reaches."""
LATE_S = 0.05
"""A control step that ends this much after its wall-clock time counts as late."""


class PortInUse(ValueError):
    """A port the studio needs is taken (the message names it)."""


def check_port(host: str, port: int) -> None:
    """``PortInUse`` if ``port`` cannot be bound on ``host``."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the servers bind: TIME_WAIT is free
        try:
            sock.bind((host, port))
        except OSError as err:
            raise PortInUse(f"port {port} on {host} is in use ({err.strerror}); choose another with --port") from None


@dataclass
class PaceStats:
    steps: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    late_steps: int = 0
    worst_lag_s: float = 0.0

    def to_dict(self) -> dict:
        factor = self.sim_s / self.wall_s if self.wall_s > 0 else None
        return {"control_steps": self.steps, "sim_s": round(self.sim_s, 4), "wall_s": round(self.wall_s, 4),
                "real_time_factor": None if factor is None else round(factor, 4), "late_steps": self.late_steps,
                "worst_lag_s": round(self.worst_lag_s, 4)}


@dataclass
class Pacer:
    """Sleeps after each control step so the physics runs at ``speed`` times real time."""

    control_timestep: float
    speed: float = 1.0
    stats: PaceStats = field(default_factory=PaceStats)
    _start_wall: float | None = None
    _sim: float = 0.0

    def start(self) -> None:
        """Begins a run of steps (a primitive): the clock is set to now."""
        self._start_wall, self._sim = time.perf_counter(), 0.0

    def stop(self) -> None:
        if self._start_wall is not None:
            self.stats.wall_s += time.perf_counter() - self._start_wall
            self.stats.sim_s += self._sim
        self._start_wall = None

    def behind(self) -> float:
        """Seconds the physics is behind the wall clock now (negative: ahead; 0 unpaced or idle)."""
        if self._start_wall is None or self.speed <= 0:
            return 0.0
        return time.perf_counter() - (self._start_wall + self._sim / self.speed)

    def __call__(self, physics=None) -> None:
        if self._start_wall is None:
            self.start()
        self._sim += self.control_timestep
        self.stats.steps += 1
        if self.speed <= 0:
            return
        due = self._start_wall + self._sim / self.speed
        lag = time.perf_counter() - due
        if lag > 0:
            self.stats.worst_lag_s = max(self.stats.worst_lag_s, lag)
            self.stats.late_steps += lag > LATE_S
        else:
            time.sleep(-lag)


@dataclass
class StreamStats:
    frames: int = 0
    skipped: int = 0
    """Frames due while the physics was behind the wall clock: not drawn, so that it catches up."""
    render_s: float = 0.0
    encode_s: float = 0.0

    def to_dict(self) -> dict:
        per = 1e3 / self.frames if self.frames else 0.0
        return {"frames": self.frames, "skipped": self.skipped, "render_ms_per_frame": round(self.render_s * per, 2),
                "encode_ms_per_frame": round(self.encode_s * per, 2)}


class CameraStream:
    """The scene camera as JPEG frames for the page (module docstring); ``sink(jpeg_bytes)``.

    The renderer is made on the thread that first draws (the studio's worker), which owns
    its GL context; ``close()`` from that thread too."""

    def __init__(self, model: mujoco.MjModel, sink, camera: str = "front", size: tuple[int, int] = STREAM_SIZE,
                 fps: float = STREAM_FPS) -> None:
        self.model, self.sink, self.camera, self.size = model, sink, camera, size
        self.period = 1.0 / fps
        self.stats = StreamStats()
        self.last: bytes | None = None
        self._renderer = None
        self._sim = 0.0
        self._next = 0.0

    def step(self, data, dt: float, late: bool = False) -> None:
        """After a control step of ``dt`` seconds: a frame when one is due, unless the physics
        is ``late`` (behind the wall clock): then the frame is skipped."""
        self._sim += dt
        if self._sim + 1e-9 >= self._next:
            self._next += self.period * max(1, int((self._sim - self._next) / self.period) + 1)
            if late:
                self.stats.skipped += 1
            else:
                self.now(data)

    def now(self, data) -> bytes:
        """A frame of ``data`` now, sent and kept as ``last``."""
        import cv2

        from lor_sim.render.camera import OffscreenRenderer

        if self._renderer is None:
            self._renderer = OffscreenRenderer(self.model, *self.size, camera=self.camera, shadows=False,
                                               reflections=False, multisamples=0)
        t0 = time.perf_counter()
        frame = self._renderer.render(data)
        t1 = time.perf_counter()
        ok, jpeg = cv2.imencode(".jpg", np.ascontiguousarray(frame[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        self.stats.render_s += t1 - t0
        self.stats.encode_s += time.perf_counter() - t1
        self.stats.frames += 1
        self.last = jpeg.tobytes()
        self.sink(self.last)
        return self.last

    def set_camera(self, camera: str) -> None:
        """Frames from the scene camera ``camera`` from the next one on (``ValueError`` for a name the
        model lacks); on the thread that draws."""
        from lor_sim.render.camera import camera_id

        cid = camera_id(self.model, camera)
        self.camera = camera
        if self._renderer is not None:
            self._renderer.camera, self._renderer.camera_id = camera, cid

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class LiveView:
    """The scene in MuJoCo Studio's web viewer on ``port`` (module docstring).

    ``push(model, data)`` copies the physics' state into the view (at most :data:`VIEW_HZ` times a
    second unless ``force``) and lets the viewer send it; ``close()`` stops the viewer."""

    def __init__(self, model: mujoco.MjModel, port: int, host: str = "127.0.0.1") -> None:
        from mujoco.studio import launch_web, viewer_protocol

        check_port(host, port)
        self.port, self.host = int(port), host
        self.model = copy.copy(model)
        self.data = mujoco.MjData(self.model)
        self._sig = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._state = np.empty(mujoco.mj_stateSize(model, self._sig))
        config = viewer_protocol.ViewerConfig(gfx="web", http_port=self.port, private=host in LOCAL_HOSTS,
                                              title="lor_sim studio")
        said = io.StringIO()
        with contextlib.redirect_stdout(said):  # its banner and its model notice: the studio prints its own
            self.handle = launch_web.launch(config)
            self.handle.set_model(self.model, data=self.data)
            self._wait_listening()
            end = time.monotonic() + 5.0
            while "Model changed" not in said.getvalue() and time.monotonic() < end:
                self.handle.sync(self.model, self.data)
                time.sleep(0.02)
        self._last = 0.0
        self.pushes = 0

    def _wait_listening(self, timeout: float = 10.0) -> None:
        end = time.monotonic() + timeout
        address = "127.0.0.1" if self.host in ("0.0.0.0", "::", "localhost") else self.host
        while time.monotonic() < end:
            if not self.handle.is_running:
                self.handle.close()
                raise RuntimeError(f"the 3D view could not start on port {self.port}")
            with socket.socket() as sock:
                sock.settimeout(0.2)
                if sock.connect_ex((address, self.port)) == 0:
                    return
            time.sleep(0.05)
        self.handle.close()
        raise RuntimeError(f"the 3D view did not listen on port {self.port} within {timeout:.0f} s")

    def push(self, model: mujoco.MjModel, data: mujoco.MjData, force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self._last < 1.0 / VIEW_HZ:
            return
        self._last = now
        mujoco.mj_getState(model, data, self._state, self._sig)
        mujoco.mj_setState(self.model, self.data, self._state, self._sig)
        mujoco.mj_forward(self.model, self.data)
        self.handle.sync(self.model, self.data)
        self.pushes += 1

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.handle.close()


__all__ = ["CameraStream", "LATE_S", "LOCAL_HOSTS", "LiveView", "PaceStats", "Pacer", "PortInUse", "STREAM_FPS", "STREAM_SIZE",
           "VIEW_HZ", "check_port"]
