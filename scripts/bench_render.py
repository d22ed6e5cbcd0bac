"""Rendering speed: offscreen frames per second with and without shadows, and MP4 encoding.

Usage::

    python scripts/bench_render.py                       # built-in test scene, 640x480
    python scripts/bench_render.py --xml assets/scene.xml --camera front --json bench_render.json

or from Python (e.g. ``scripts/bench.py`` on the real scene)::

    result = run(model=physics_or_mjmodel, camera="front")

Frames per second count only ``OffscreenRenderer.render`` (scene update, GL draw,
read-back and copy), after a few warm-up frames; the physics steps between frames
are not timed.  ``encode_fps`` is the rate at which :class:`VideoWriter` takes the
rendered frames (including finishing the file).  On a machine without a GPU the
numbers are for Mesa's CPU rasteriser (llvmpipe), whose speed grows with cores.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from lor_sim.render.backend import select_gl_backend

BUILTIN_SCENE = """
<mujoco model="bench_render_scene">
  <option timestep="0.005"/>
  <visual><headlight ambient="0.2 0.2 0.2"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
             rgb1=".3 .35 .4" rgb2=".2 .25 .3"/>
    <material name="floor" texture="grid" texrepeat="6 6" reflectance="0.2"/>
    <material name="table" rgba="0.55 0.4 0.3 1"/>
  </asset>
  <worldbody>
    <light name="key" pos="0.6 -0.6 2.5" dir="-0.2 0.2 -1" castshadow="true"/>
    <light name="fill" pos="-1 -1 2" dir="0.4 0.4 -1" castshadow="false" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor"/>
    <camera name="front" pos="0 -1.8 1.4" xyaxes="1 0 0 0 0.6 0.8"/>
    <body name="table" pos="0 0 0.4">
      <geom type="box" size="0.6 0.4 0.02" material="table"/>
      <geom type="cylinder" size="0.03 0.2" pos="0.5 0.3 -0.2" material="table"/>
      <geom type="cylinder" size="0.03 0.2" pos="-0.5 0.3 -0.2" material="table"/>
      <geom type="cylinder" size="0.03 0.2" pos="0.5 -0.3 -0.2" material="table"/>
      <geom type="cylinder" size="0.03 0.2" pos="-0.5 -0.3 -0.2" material="table"/>
    </body>
    <body name="box" pos="-0.25 0 0.5"><freejoint/>
      <geom type="box" size="0.06 0.06 0.06" rgba="0.8 0.5 0.2 1"/></body>
    <body name="large_ball" pos="0.25 0 0.6"><freejoint/>
      <geom type="sphere" size="0.08" rgba="0.2 0.4 0.9 1"/></body>
    <body name="small_ball" pos="0 0.15 0.7"><freejoint/>
      <geom type="sphere" size="0.04" rgba="0.9 0.2 0.2 1"/></body>
    <body name="arm" pos="0 0.45 0.42">
      <joint name="shoulder" type="hinge" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0 -0.3 0.3" size="0.04" rgba="0.7 0.7 0.7 1"/>
    </body>
  </worldbody>
</mujoco>
"""

WARMUP_FRAMES = 3


def _gl_renderer_name() -> str | None:
    """The GL_RENDERER string of the current context (e.g. ``llvmpipe``), if readable."""
    try:
        from OpenGL import GL

        name = GL.glGetString(GL.GL_RENDERER)
        return name.decode() if isinstance(name, bytes) else None
    except Exception:  # best effort: PyOpenGL may be missing or lack the context
        return None


def _load(model: Any) -> tuple[Any, Any]:
    """(MjModel, MjData) from None (built-in scene), an MJCF path, an MjModel or a Physics."""
    import mujoco

    from lor_sim.render.camera import as_data, as_model

    if model is None:
        mj_model = mujoco.MjModel.from_xml_string(BUILTIN_SCENE)
    elif isinstance(model, (str, os.PathLike)):
        mj_model = mujoco.MjModel.from_xml_path(os.fspath(model))
    else:
        mj_model = as_model(model)
        try:
            return mj_model, as_data(model)  # a Physics brings its own state
        except TypeError:
            pass
    data = mujoco.MjData(mj_model)
    if mj_model.nkey:
        mujoco.mj_resetDataKeyframe(mj_model, data, 0)
    mujoco.mj_forward(mj_model, data)
    return mj_model, data


def _time_render(
    model: Any, data: Any, width: int, height: int, camera: str, shadows: bool, n_frames: int,
    shadow_size: int | None,
):  # fmt: skip
    import mujoco

    from lor_sim.render.camera import OffscreenRenderer

    frames = []
    with OffscreenRenderer(
        model, width, height, camera=camera, shadows=shadows, shadow_size=shadow_size
    ) as renderer:
        for _ in range(WARMUP_FRAMES):
            renderer.render(data)
        gl_name = _gl_renderer_name()
        elapsed = 0.0
        for _ in range(n_frames):
            for _ in range(4):
                mujoco.mj_step(model, data)
            start = time.perf_counter()
            frames.append(renderer.render(data))
            elapsed += time.perf_counter() - start
    return n_frames / elapsed, frames, gl_name


def run(
    model: Any = None,
    width: int = 640,
    height: int = 480,
    camera: str | None = None,
    n_frames: int = 60,
    shadow_size: int | None = None,
) -> dict[str, Any]:
    """Measure render and encode speed; return a JSON-ready dict.

    Args:
        model: ``None`` (a built-in table-top scene), an MJCF path, a
            ``mujoco.MjModel`` or a dm_control ``Physics``.
        camera: camera name; ``None`` takes ``"front"`` in the built-in scene,
            else the model's first camera.
        n_frames: timed frames per configuration.
        shadow_size: shadow map side in pixels (``None``: the model's own,
            MuJoCo's default 4096); see ``OffscreenRenderer``.

    Returns keys ``backend``, ``gl_renderer``, ``width``, ``height``,
    ``camera``, ``n_frames``, ``render_fps_shadows``, ``render_fps_no_shadows``,
    ``encode_fps``, ``shadow_size``, ``cpu_count``.
    """
    backend = select_gl_backend()
    from lor_sim.render.camera import camera_names
    from lor_sim.render.video import VideoWriter

    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    mj_model, data = _load(model)
    if camera is None:
        names = camera_names(mj_model)
        if not names:
            raise ValueError("the model has no camera to render from; add a named <camera>")
        camera = "front" if model is None else names[0]

    timing = (mj_model, data, width, height, camera)
    fps_shadows, frames, gl_name = _time_render(*timing, True, n_frames, shadow_size)
    fps_plain, _, _ = _time_render(*timing, False, n_frames, shadow_size)

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        with VideoWriter(Path(folder) / "bench.mp4", fps=30) as video:
            video.extend(frames)
        encode_fps = len(frames) / (time.perf_counter() - start)

    return {
        "backend": backend,
        "gl_renderer": gl_name,
        "width": width,
        "height": height,
        "camera": camera,
        "n_frames": n_frames,
        "render_fps_shadows": round(fps_shadows, 1),
        "render_fps_no_shadows": round(fps_plain, 1),
        "encode_fps": round(encode_fps, 1),
        "shadow_size": int(mj_model.vis.quality.shadowsize),
        "cpu_count": os.cpu_count(),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--xml", help="MJCF scene to render (default: a built-in test scene)")
    parser.add_argument("--camera", help="camera name (default: 'front' or the first camera)")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--frames", type=int, default=60, help="timed frames per configuration")
    parser.add_argument("--shadow-size", type=int, help="shadow map side (default: the model's)")
    parser.add_argument("--json", type=Path, help="also write the result to this JSON file")
    args = parser.parse_args(argv)

    result = run(args.xml, args.width, args.height, args.camera, args.frames, args.shadow_size)
    for key, value in result.items():
        print(f"{key:>22}: {value}")
    if args.json:
        from lor_sim.io import atomic_write_bytes

        atomic_write_bytes(args.json, (json.dumps(result, indent=2) + "\n").encode())
    return 0


if __name__ == "__main__":
    sys.exit(main())
