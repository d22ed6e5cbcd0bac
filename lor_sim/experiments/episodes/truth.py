"""Filming episodes for the perception experiments (sim side: the only place ground truth is read).

:func:`film_episode` plays primitives on the robot with the camera filming them into an
H.264 file under given viewing conditions, and keeps, beside the video, what really
happened: each primitive's ``(x, a, y)`` as the physics abstraction reads it and the frames
the camera took during it (:class:`TruthObserver`).  :func:`probe_frames` renders random
states with the arm held partly in front of the objects, each with the share of every
slot's disc the arm hides, from MuJoCo's segmentation rendering -- used for evaluation only,
never by the watcher.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


class TruthObserver:
    """Records each primitive's true ``(x, a, y)`` and the frames the camera took during it."""

    def __init__(self, camera):
        self.camera, self.steps, self.spans = camera, [], []

    def begin(self, game, step, state, action, reward_so_far):
        self._start, self._x, self._a = self.camera.timings.frames, state, action

    def control_step(self, physics):
        pass

    def end(self, state):
        self.steps.append((self._x, self._a, state))
        self.spans.append((self._start, self.camera.timings.frames))


def film_episode(scene, policy, rng, steps: int, video: Path, camera: str, width: int, height: int, fps: float,
                 crf: int, conditions=None) -> dict:
    """Play ``steps`` primitives filmed into ``video``; the truth, spans and render timings."""
    from lor_sim.experiments.episodes.camera import CAMERA_RENDER, CameraObserver, lead_in_frames
    from lor_sim.experiments.episodes.film import video_stride
    from lor_sim.experiments.episodes.play import play
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.video import VideoWriter
    from lor_sim.sim.appearance import ViewingConditions, applied

    physics = scene.physics
    stride, exact = video_stride(scene.control_timestep, fps)
    with applied(physics.model.ptr, conditions or ViewingConditions(), physics.data.ptr), OffscreenRenderer(
        physics, width, height, camera=camera, **CAMERA_RENDER
    ) as renderer, VideoWriter(video, exact, crf=crf) as writer:
        observer = CameraObserver(renderer, writer.append, stride)
        observer.lead_in(physics, lead_in_frames(exact))
        truth = TruthObserver(observer)
        episode = play(scene, policy, rng, steps=steps, observers=(observer, truth))
    faulted = [i for i, s in enumerate(episode.steps) if s.fault is not None]
    return {"steps": truth.steps, "spans": truth.spans, "faulted": faulted, "fps": exact,
            "frames": observer.timings.frames, "render_s": observer.timings.render_s,
            "encode_s": observer.timings.encode_s, "initial": None}


def _arm_poses(scene) -> list[np.ndarray]:
    """Actuator commands of the primitives' middle rows (the arm over the table); on a rail
    the last column is the carriage's set point there (its command is a velocity)."""
    world, rows = scene.world, []
    for motion in world.motions.values():
        n, ctrl = motion.steps, motion.ctrl
        if world.layout.rail:
            ctrl = ctrl.copy()
            ctrl[:, 6] = world.layout.home_station + np.cumsum(ctrl[:, 6]) * world.control_timestep
        rows.extend(ctrl[int(0.2 * n):int(0.55 * n):3])
    return rows


def _hidden_shares(scene, camera: str, width: int, height: int, slots_truth: tuple[str, ...], segmentation) -> list:
    """Per slot: the share of the disc an object in it would cover (the largest object's
    radius around the slot centre) that the arm covers in the image."""
    import cv2
    import mujoco

    from lor_sim.sim.calibration import camera_calibration, table_description

    model, data = scene.physics.model.ptr, scene.physics.data.ptr
    seen = segmentation(data)
    arm = np.isin(seen[..., 0], _arm_geoms(model)) & (seen[..., 1] == mujoco.mjtObj.mjOBJ_GEOM)
    calibration = camera_calibration(scene.physics, camera, width, height)
    table = table_description(scene.physics)
    shares = []
    for slot, content in zip(table.slots, slots_truth):  # left to right
        centre = table.slots[slot]
        angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        radius = max(o.half_height for o in table.objects)
        ring = centre + radius * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(24)])
        disc = np.zeros(arm.shape, np.uint8)
        cv2.fillPoly(disc, [np.round(calibration.project(ring)).astype(np.int32)], 1)
        disc = disc.astype(bool)
        shares.append(float((arm & disc).sum() / max(1, disc.sum())))
    return shares


def _arm_geoms(model) -> list[int]:
    import mujoco

    root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "turret")
    bodies = {b for b in range(model.nbody) if _descends(model, b, root)}
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] in bodies]


def _descends(model, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = model.body_parentid[body]
    return False


def probe_frames(scene, rng, count: int, camera: str, width: int, height: int, conditions) -> list[dict]:
    """``count`` frames of random states with the arm held in a primitive's pose (sim side)."""
    import cv2
    import mujoco

    from lor_sim.experiments.episodes.camera import CAMERA_RENDER
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.sim.appearance import applied

    physics = scene.physics
    model, data = physics.model.ptr, physics.data.ptr
    poses = _arm_poses(scene)
    arm_qpos = [model.jnt_qposadr[model.joint(n).id] for n in ("joint1", "joint2", "joint3", "joint4", "joint5")]
    fingers = [model.jnt_qposadr[model.joint(n).id] for n in ("finger_left", "finger_right")]
    rail = model.jnt_qposadr[model.joint("rail").id] if scene.world.layout.rail else None
    states = scene.game.states
    out = []
    segmenter = mujoco.Renderer(model, height, width)
    segmenter.enable_segmentation_rendering()

    def segmentation(d):
        segmenter.update_scene(d, camera=camera)
        return segmenter.render().copy()

    try:
        with applied(model, conditions, data), OffscreenRenderer(physics, width, height, camera=camera,
                                                                 **CAMERA_RENDER) as renderer:
            for _ in range(count):
                label = scene.arrange(states[int(rng.integers(1, len(states)))] if rng.random() < 0.9 else states[0])
                saved = scene.get_state()
                pose = poses[int(rng.integers(len(poses)))]
                data.qpos[arm_qpos] = pose[:5]
                if rail is not None:
                    data.qpos[rail] = pose[6]
                grip = float(np.clip(pose[5], 0.022, 0.055))
                data.qpos[fingers] = (grip, -grip)
                mujoco.mj_forward(model, data)
                frame = renderer.render(physics)
                hidden = _hidden_shares(scene, camera, width, height, scene.game.contents(label), segmentation)
                ok, jpeg = cv2.imencode(".jpg", frame[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, 85])
                frame = cv2.imdecode(jpeg, cv2.IMREAD_COLOR)[:, :, ::-1].copy()
                scene.set_state(saved)
                out.append({"frame": frame, "label": label, "hidden": hidden})
    finally:
        segmenter.close()
    return out


__all__ = ["TruthObserver", "film_episode", "probe_frames"]
