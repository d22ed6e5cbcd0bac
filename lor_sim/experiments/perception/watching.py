"""``lor-sim watch``: a video of the demonstrator -> a demonstration file every learner reads.

:func:`watch_video` reads the video with the scene camera's calibration
(:func:`lor_sim.sim.calibration.camera_calibration`, for the video's expected size) and the
table description, runs the watcher (:mod:`lor_sim.perception.watch`) and turns what it saw
into a standard demonstration (:mod:`lor_sim.lor.demonstration`) with ``"world": "physics"``,
``"perception": "camera"`` and per-step ``"confidences"`` as top-level fields (the step schema
is unchanged, so every learner reads the file as it reads any other).

What is never filled in.  The watcher sees states ``S_0 .. S_n`` and actions ``A_1 .. A_n``;
step ``k`` is ``(S_{k-1}, A_k, S_k)``.  A state or action it could not recognise stays
unknown, and the demonstration is built around it (:func:`demonstration_from_watch`):

* ``transitions``: the steps whose ``x``, ``a`` and ``y`` are all known (triplets need not
  chain, so a step with an unknown field is simply left out);
* ``state-actions``: the steps whose ``x`` and ``a`` are known;
* ``states``: a path must chain, so it is cut at every unknown state and the longest run of
  known states is kept (the later one on a tie: Method 4.2.1 reads the last state as the
  goal); the other runs are listed in the report.

If the requested kind keeps no step because no action was recognised with confidence, the
report says so and the states are still offered: the states demonstration is written
instead (``"kind_written": "states"``).  The report lists every left-out step with the
reason, the states and actions seen, and timings against the video's own duration.

A video read with the wrong calibration is refused (``ValueError``, nothing written): when
the table cannot be registered in its first frame, when more than half of the states and
actions seen are unknown, or when no object is ever seen on the table (every state read is
the empty table: a demonstration never is, and a calibration that fits a stray outline reads
one).  The refusal names the calibrations it tried and says which scene camera and table
size the video seems to be from, if another's registers the table in the first frame and
finds an object on it.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.lor.demonstration import Demonstration

KINDS_WATCHED = ("states", "state-actions", "transitions")


def _runs(known: list[bool]) -> list[tuple[int, int]]:
    """Maximal runs ``[start, end)`` of consecutive known entries."""
    runs, start = [], None
    for i, k in enumerate(known + [False]):
        if k and start is None:
            start = i
        elif not k and start is not None:
            runs.append((start, i))
            start = None
    return runs


def demonstration_from_watch(result, kind: str, extra: dict | None = None, game: Game = PAPER_GAME
                             ) -> tuple[Demonstration | None, dict]:
    """The demonstration of ``kind`` in ``game`` built from a :class:`~lor_sim.perception.watch.WatchResult`
    (module docstring) and the account of what was kept; ``None`` if nothing of that kind is left."""
    state_index, action_index = game.state_index, game.action_index
    if kind not in KINDS_WATCHED:
        raise ValueError(f"a watched demonstration is of kind {', '.join(KINDS_WATCHED)}; got {kind!r}")
    states = [s.label for s in result.states]
    actions = [a.label for a in result.actions]
    state_conf = [s.confidence for s in result.states]
    action_conf = [a.confidence for a in result.actions]
    dropped, kept = [], []
    if kind == "states":
        runs = _runs([s is not None for s in states])
        long = [r for r in runs if r[1] - r[0] >= 2]
        if not long:
            return None, {"dropped": [], "runs": [list(r) for r in runs], "kept": []}
        start, end = max(long, key=lambda r: (r[1] - r[0], r[0]))
        x = np.array([state_index(states[i]) for i in range(start, end)])
        blank = np.full(len(x), -1)
        confidences = [{"x": round(state_conf[i], 4)} for i in range(start, end)]
        account = {"runs": [list(r) for r in runs], "kept": [start, end],
                   "dropped": [{"state": i, "reason": result.states[i].reason or "outside the longest run"}
                               for i in range(len(states)) if not start <= i < end]}
        demo = Demonstration("states", x, blank, np.full(len(x), np.nan), blank.copy(), "unknown", "physics", None,
                             {**(extra or {}), "confidences": confidences}, game)
        return demo, account
    fields = ("x", "a") if kind == "state-actions" else ("x", "a", "y")
    for k, action in enumerate(actions):
        values = {"x": states[k], "a": action, "y": states[k + 1] if k + 1 < len(states) else None}
        missing = [f for f in fields if values[f] is None]
        if missing:
            reasons = {"x": result.states[k].reason, "a": result.actions[k].reason,
                       "y": result.states[k + 1].reason if k + 1 < len(states) else "the video ends"}
            dropped.append({"step": k, "unknown": missing, "reasons": {f: reasons[f] for f in missing}})
        else:
            kept.append(k)
    account = {"kept": kept, "dropped": dropped}
    if not kept:
        return None, account
    x = np.array([state_index(states[k]) for k in kept])
    a = np.array([action_index(actions[k]) for k in kept])
    y = np.array([state_index(states[k + 1]) for k in kept]) if "y" in fields else np.full(len(kept), -1)
    confidences = [{"x": round(state_conf[k], 4), "a": round(action_conf[k], 4),
                    **({"y": round(state_conf[k + 1], 4)} if "y" in fields else {})} for k in kept]
    demo = Demonstration(kind, x, a, np.full(len(kept), np.nan), y, "unknown", "physics", None,
                         {**(extra or {}), "confidences": confidences}, game)
    return demo, account


@functools.lru_cache(maxsize=1)
def camera_names() -> tuple[str, ...]:
    """The scene's cameras."""
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.calibration import camera_names as names

    return tuple(names(RecyclingScene(seed=0).physics))


def check_camera(camera: str) -> None:
    """``ValueError`` naming the scene's cameras unless ``camera`` is one of them."""
    if camera not in camera_names():
        raise ValueError(f"unknown camera {camera!r}; the scene's cameras are: {', '.join(camera_names())}")


@functools.lru_cache(maxsize=16)
def scene_view(camera: str, width: int, height: int, slots: int = 2):
    """The calibration of the scene camera ``camera`` for ``width`` x ``height`` frames and the
    table description (nothing else of the simulator reaches the watcher), from the nominal
    scene of the table of ``slots``; computed once per process (both are frozen, with
    read-only arrays)."""
    from lor_sim.sim import RecyclingScene
    from lor_sim.sim.calibration import camera_calibration, table_description

    physics = RecyclingScene(seed=0, slots=slots).physics
    return camera_calibration(physics, camera, width, height), table_description(physics)


def _feed_frames(watcher, video: str, frames_total: int, camera: str, width: int, height: int, slots: int,
                 progress: bool) -> tuple[float, object]:
    """Feed every frame of ``video`` to ``watcher``; return the seconds spent decoding and the
    first frame.  A first frame where the table cannot be registered is refused at once
    (``ValueError``): the calibration is wrong, and nothing after it could be read."""
    from tqdm import tqdm

    from lor_sim.perception.frames import read_frames

    decode, first = 0.0, None
    frames = read_frames(video)
    with tqdm(total=frames_total or None, desc="watching", unit="frame", disable=not progress) as bar:
        while True:
            t1 = time.perf_counter()
            frame = next(frames, None)
            decode += time.perf_counter() - t1
            if frame is None:
                break
            watcher.feed(frame)
            if first is None:
                first = frame
                if not watcher.registration.corrected:
                    raise ValueError(f"{video}: the table cannot be registered with the calibration of camera "
                                     f"{camera!r}: {watcher.registration.reason}; "
                                     f"{_other_camera(first, camera, width, height, slots)}")
            bar.update()
    return decode, first


def _check_seen(result, video: str, first, camera: str, width: int, height: int, slots: int,
                game: Game) -> tuple[int, int]:
    """The numbers of unknown states and actions in ``result``; ``ValueError`` (naming the
    calibration that seems to fit instead) when most of what was seen is unknown or no object
    was ever seen: both mean a video read with the wrong calibration."""
    unknown_states = sum(s.label is None for s in result.states)
    unknown_actions = sum(a.label is None for a in result.actions)
    if 2 * (unknown_states + unknown_actions) > len(result.states) + len(result.actions):
        raise ValueError(f"{video}: most of what was seen is unknown with the calibration of camera {camera!r} "
                         f"({unknown_states} of {len(result.states)} states, {unknown_actions} of "
                         f"{len(result.actions)} actions); {_other_camera(first, camera, width, height, slots)}")
    empty = game.states[game.empty_index]
    if all(st.label in (None, empty) for st in result.states):
        raise ValueError(f"{video}: no object was seen on the table with the calibration of camera {camera!r} at "
                         f"{slots} slots (every state read is the empty table or unknown): not a film of that table; "
                         f"{_other_camera(first, camera, width, height, slots)}")
    return unknown_states, unknown_actions


def watch_video(video: str, *, kind: str = "transitions", out: str | None = None, json_path: str | None = None,
                camera: str = "front", width: int = 640, height: int = 480, progress: bool = True,
                slots: int = 2) -> dict:
    """``lor-sim watch VIDEO``: the report (module docstring); writes ``out`` and ``json_path``.
    ``slots``: the robot's table the video shows (its game is the demonstration's)."""
    game = PAPER_GAME if slots == 2 else Game(slots=slots)
    from lor_sim.io import atomic_write_json, check_writable
    from lor_sim.lor.demonstration import save_demonstration
    from lor_sim.perception.frames import open_video
    from lor_sim.perception.watch import Watcher

    if kind not in KINDS_WATCHED:
        raise ValueError(f"`kind` must be one of {', '.join(KINDS_WATCHED)}; got {kind!r}")
    for path in (out, json_path):
        if path is not None:
            check_writable(path)
    info = open_video(video)
    calibration, table = scene_view(camera, width, height, slots)
    calibration.check_frame((info.height, info.width), f"video {video}")
    t0 = time.perf_counter()
    watcher = Watcher(calibration, table, info.fps)
    decode, first = _feed_frames(watcher, video, info.frames, camera, width, height, slots, progress)
    result = watcher.finish()
    wall = time.perf_counter() - t0
    unknown_states, unknown_actions = _check_seen(result, video, first, camera, width, height, slots, game)
    extra = {"perception": "camera", "camera": camera, "video": str(video)}
    demo, account = demonstration_from_watch(result, kind, extra, game)
    written = kind
    message = ""
    if demo is None and kind != "states":
        demo, states_account = demonstration_from_watch(result, "states", extra, game)
        written = "states"
        message = (f"actions could not be recognised with confidence ({unknown_actions} "
                   f"of {len(result.actions)} unknown); the states are offered instead")
        account["states"] = states_account
    if demo is None:
        raise ValueError(f"{video}: no two consecutive states were recognised; nothing to write "
                         f"({unknown_states} of {len(result.states)} states unknown)")
    duration = result.frames / info.fps
    report = {
        "video": info.to_dict(), "camera": camera, "kind": kind, "kind_written": written, "message": message,
        "steps_found": len(result.actions), "steps_written": len(demo),
        "unknown_states": unknown_states, "unknown_actions": unknown_actions,
        "states_seen": [s.label for s in result.states], "actions_seen": [a.label for a in result.actions],
        **account, "watch": result.to_dict(),
        "timings": {"wall_s": wall, "decode_s": decode, **{f"{k}_s": v for k, v in result.seconds.items()},
                    "frames_per_s": result.frames / wall if wall > 0 else None, "video_duration_s": duration,
                    "real_time_factor": duration / wall if wall > 0 else None},
    }
    if out is not None:
        save_demonstration(demo, out)
        report["out"] = str(out)
    if json_path is not None:
        atomic_write_json(json_path, report)
        report["json"] = str(json_path)
    return report


def _fits(frame, camera: str, width: int, height: int, n: int):
    """``inlier_fraction`` when the calibration of ``camera`` at ``n`` slots registers the table in
    ``frame`` and finds an object on it (a demonstration's first frame is never the empty table; a
    calibration that fits a stray outline reads the empty table), else ``None``."""
    from lor_sim.perception.registration import register_table
    from lor_sim.perception.state import recognise_state

    calibration, table = scene_view(camera, width, height, n)
    registration = register_table(frame, calibration, table)
    if not registration.corrected:
        return None
    state = recognise_state(frame, registration.calibration, table)
    empty = Game(slots=n).states[Game(slots=n).empty_index]
    return registration.inlier_fraction if state.known and state.label != empty else None


def read_table_size(video: str, camera: str = "front", width: int = 640, height: int = 480) -> int:
    """The number of slots of the robot's table a film shows, read from its first frame: the size
    whose calibration (of ``camera``) registers the table best and finds an object on it.  One
    ``ValueError`` naming the sizes and cameras tried when none does."""
    from lor_sim.perception.frames import open_video, read_frames
    from lor_sim.placement import TABLE_SLOTS

    info = open_video(video)
    scene_view(camera, width, height, TABLE_SLOTS[0])[0].check_frame((info.height, info.width), f"video {video}")
    frame = next(read_frames(video))
    sizes = range(TABLE_SLOTS[0], TABLE_SLOTS[1] + 1)
    fits = [(fit, n) for n in sizes if (fit := _fits(frame, camera, width, height, n)) is not None]
    if fits:
        return max(fits)[1]
    raise ValueError(f"{video}: no table of {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} slots registers with the calibration "
                     f"of camera {camera!r} with an object on it; "
                     f"{_other_camera(frame, camera, width, height, None)}")


def _other_camera(frame, camera: str, width: int, height: int, slots: int | None = 2) -> str:
    """Which scene camera and table size the video seems to be from, judged on its first frame (a
    sentence for a refusal): another camera's (or table size's) calibration that registers the
    table *and* finds an object on it -- the first frame of a demonstration is never the empty
    table, and a calibration that fits a stray outline reads the empty table -- the best fitting.
    Never a camera or size that did not pass, however near its outline came."""
    from lor_sim.placement import TABLE_SLOTS

    fits = []
    for n in range(TABLE_SLOTS[0], TABLE_SLOTS[1] + 1):
        for other in camera_names():
            if other == camera and (slots is None or n == slots):
                continue  # what was tried already: this camera (at every size, when the size was being read)
            fit = _fits(frame, other, width, height, n)
            if fit is not None:
                fits.append((fit, other, n))
    if not fits:
        others = [c for c in camera_names() if c != camera or slots is not None]
        return (f"no other calibration registers the table and finds an object on it (tried the cameras "
                f"{', '.join(others)} at {TABLE_SLOTS[0]} to {TABLE_SLOTS[1]} slots); nothing written")
    _, guess, n = max(fits)
    flags = f"--camera {guess}" + ("" if n == slots or slots is None else f" --slots {n}")
    where = f"camera {guess!r}" + ("" if n == slots else f" at {n} slots")
    return f"the video seems to be from {where} ({flags}); nothing written"


__all__ = ["KINDS_WATCHED", "camera_names", "check_camera", "demonstration_from_watch", "read_table_size", "scene_view",
           "watch_video"]
