"""The studio's film and replay: an opened recording played again on the table, and the watched
film frame by frame.

:func:`replay_on_table` runs a recording (:mod:`lor_sim.recording`) on the studio's own robot from
its controls, as ``lor-sim replay`` does on a scene of its own: the recorded state is restored
where the episode set it directly (``jumps``), the recorded variation applied where one begins,
and every other step integrated; each primitive's end state is read off the physics and set
beside the recorded one.  It is paced like the demonstration and shown in the page's view,
and ``step``/``play``/``pause`` hold it between primitives.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def replay_on_table(session, trajectory) -> dict:
    """Plays ``trajectory`` on ``session``'s robot (module docstring); per primitive its game, ``x``,
    ``a``, the state read after it and the state recorded."""
    from lor_sim.sim.randomization import Variation

    scene, world = session.scene, session.scene.world
    labels, actions = session.game.states, session.game.actions
    variations = {int(t): Variation.from_dict(v) for t, v in trajectory.variations}
    jumps, nu = {int(j) for j in trajectory.jumps}, world.model.nu
    starts = {int(t): k for k, t in enumerate(trajectory.primitive_start)}
    ends = {int(t): k for k, t in enumerate(trajectory.primitive_end)}
    rows = []
    try:
        if 0 in variations:
            scene.set_variation(variations[0])
        world.set_state(trajectory.observations[0])
        session.refresh()
        session.emit("replay_started", primitives=trajectory.n_primitives)
        callback = session._control_step(None)
        for t in range(len(trajectory.actions)):
            if t in starts:
                if not session._wait_turn():
                    break
                k = starts[t]
                session.emit("primitive_started", action=actions[int(trajectory.primitive_action[k])],
                             state=labels[int(trajectory.primitive_state[k])], by="replay", latency_ms=None)
                session.pacer.start()
            if t in variations and t:
                scene.set_variation(variations[t])
            if t in jumps:
                world.set_state(trajectory.observations[t])
            world.data.ctrl[:] = trajectory.actions[t, :nu]
            world.data.mocap_pos[:] = trajectory.actions[t, nu:].reshape(-1, 3)
            world.step(callback)
            if t + 1 in ends:
                session.pacer.stop()
                k = ends[t + 1]
                rows.append({"game": int(trajectory.primitive_game[k]), "x": labels[int(trajectory.primitive_state[k])],
                             "a": actions[int(trajectory.primitive_action[k])], "y": read_or_none(scene),
                             "recorded_y": labels[int(trajectory.primitive_next_state[k])]})
                session.emit("replay_step", **rows[-1], index=len(rows))
    finally:
        session.pacer.stop()
        scene.label = read_or_none(scene)
        session.refresh()
    return {"primitives": len(rows), "of": trajectory.n_primitives,
            "reproduced": sum(r["y"] == r["recorded_y"] for r in rows), "steps": rows}


def read_or_none(scene) -> str | None:
    """The state read off the physics, or ``None`` where it has no label (mid-motion, an object off its slot)."""
    from lor_sim.sim.abstraction import AbstractionError

    try:
        return scene.abstract_state()
    except AbstractionError:
        return None


def rest_states(steps: list[dict]) -> list[str]:
    """The states the table rests in, in order, as a camera sees them: each game's start where the
    table was set anew (a new game), then where each primitive left it."""
    states: list[str] = []
    for step in steps:
        if not states or states[-1] != step["x"]:
            states.append(step["x"])
        states.append(step["y"])
    return states


def frame_reading(frames: int, motions: list) -> list[list]:
    """Per frame of the watched film what the watcher read there: ``["state", k]`` at rest before
    action ``k`` (the ``k``-th state seen), ``["action", k]`` inside the ``k``-th motion."""
    reading, k = [], 0
    for f in range(frames):
        while k < len(motions) and f >= motions[k][1]:
            k += 1
        inside = k < len(motions) and motions[k][0] <= f < motions[k][1]
        reading.append(["action" if inside else "state", k])
    return reading


def jpeg_frames(video: Path) -> list[bytes]:
    """Every frame of ``video`` as JPEG bytes (what the page's Watch view steps through)."""
    import cv2

    from lor_sim.perception.frames import read_frames

    out = []
    for frame in read_frames(str(video)):
        ok, jpeg = cv2.imencode(".jpg", np.ascontiguousarray(frame[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, 80])
        out.append(jpeg.tobytes())
    return out


__all__ = ["frame_reading", "jpeg_frames", "read_or_none", "replay_on_table", "rest_states"]
