"""``lor-sim demo`` (the main job) and ``render``.

The main job: the scripted expert demonstrates a few games on the physics robot, a
method learns from what it observed (Method 4.2.1 by default, the method of the
paper's Fig. 7), and the robot then plays the learnt task on its own -- all on one
real-time MP4 with captions, a Fig. 7-style filmstrip of one imitated game, and a
JSON report.

Where a method plans with a model or learns by trial and error, it uses the game's
symbolic model (``lor_sim.game``): the demonstration comes from the physics, the
learner's world model is the game's.  ``reproduce --world physics`` runs the
variants with the physics-estimated model and with learning on the robot itself.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lor_sim.game.rules import GAMMA
from lor_sim.game.spec import PAPER_GAME, Game
from lor_sim.io import atomic_write_json, check_writable, prepare_folder
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.episodes.record import ProgressObserver
from lor_sim.lor.methods import learn_policy

DEMO_GAMES = 3


def expert_steps_to_clear(start: str, gamma: float = GAMMA, game: Game = PAPER_GAME) -> int:
    """Primitives the optimal expert needs from ``start`` in the game's model."""
    from lor_sim.lor.experts import optimal_policy

    policy, x, n = optimal_policy(gamma, game), game.state_index(start), 0
    while x != game.empty_index and n < 16:
        x, n = game.outcome(x, int(policy[x])), n + 1
    return n


def policy_table(expert: np.ndarray, learnt: np.ndarray, gamma: float = GAMMA, game: Game = PAPER_GAME) -> list[dict]:
    from lor_sim.lor.experts import true_optimal_actions

    mask = true_optimal_actions(gamma, task=game)
    states, actions = game.states, game.actions
    return [
        {"state": states[x], "expert": actions[int(expert[x])], "learnt": actions[int(learnt[x])],
         "optimal": bool(mask[x, int(learnt[x])])}
        for x in range(game.n_states)
    ]


# ------------------------------------------------------------------ episodes on film


def _filmed(scene, renderer, writer, stride, phase, filmstrip_game=None, raw=None):
    from lor_sim.experiments.episodes.film import FilmObserver

    motion_steps = {name: motion.steps for name, motion in scene.world.motions.items()}
    return FilmObserver(renderer, writer, stride, phase, motion_steps, filmstrip_game, raw)


def _watched(raw_path: Path, camera: str, width: int, height: int, truth) -> tuple:
    """The demonstration the camera's raw video shows, cut after its last visit to the empty
    table, and what the watching found (beside the ground truth ``truth``)."""
    from lor_sim.experiments.perception.watching import watch_video

    seen_path = raw_path.with_name("demo_seen.json")
    report = watch_video(str(raw_path), kind="transitions", out=str(seen_path), camera=camera, width=width,
                         height=height, progress=False, slots=truth.game.slots)
    from lor_sim.lor.demonstration import from_transitions, load_demonstration

    seen = load_demonstration(seen_path)
    hits = np.flatnonzero(seen.y == seen.game.empty_index)
    if len(hits) == 0:
        raise ValueError(f"{raw_path}: the camera never saw the table cleared; nothing to learn from")
    n = int(hits[-1]) + 1
    demo = from_transitions("transitions", seen.x[:n], seen.a[:n], np.full(n, np.nan), seen.y[:n], "unknown",
                            "physics", None, dict(seen.extra), task=seen.game)
    truth_steps = list(zip(truth.x.tolist(), truth.a.tolist(), truth.y.tolist()))
    seen_steps = list(zip(demo.x.tolist(), demo.a.tolist(), demo.y.tolist()))
    info = {"video": str(raw_path), "demonstration": str(seen_path), "steps": len(demo),
            "steps_true": len(truth), "same_as_truth": seen_steps == truth_steps,
            "unknown_states": report["unknown_states"], "unknown_actions": report["unknown_actions"],
            "dropped": report["dropped"], "frames_per_s": report["timings"]["frames_per_s"]}
    return demo, info


@dataclass(frozen=True)
class _DemoFilm:
    """What :func:`_film_demo` played, learnt and filmed: the demonstration's and the
    imitation's episodes and film observers (their tiles and timings), the demonstration
    as played and as learnt from, the learning's result and seconds, and the video's rate."""

    demo_episode: object
    demo: object
    watched: dict | None
    learnt: np.ndarray
    learn_info: dict
    learn_s: float
    imit_episode: object
    film_demo: object
    film_imit: object
    fps: float


def _film_demo(scene, rng, expert_pi, *, expert: str, method: str, games: int, seed: int, width: int, height: int,
               camera: str, video_path: Path, raw_path: Path | None, progress: bool) -> _DemoFilm:
    """The expert's games, the learning and the learnt policy's games, in that order, on one
    video (and, with ``raw_path``, the demonstration as the bare camera films it, from which
    the method then learns); one progress bar over the primitives."""
    from tqdm import tqdm

    from lor_sim.experiments.episodes.film import video_stride
    from lor_sim.experiments.episodes.play import episode_demonstration, play
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.video import VideoWriter

    stride, fps = video_stride(scene.control_timestep)
    expected = 2 * games * 3
    with tqdm(total=expected, desc="demo", unit="primitive", disable=not progress) as bar, OffscreenRenderer(
        scene.physics, width, height, camera=camera, shadow_size=1024
    ) as renderer, VideoWriter(video_path, fps) as writer:
        raw = VideoWriter(raw_path, fps) if raw_path is not None else None
        film_demo = _filmed(scene, renderer, writer, stride, "demonstration", raw=raw.append if raw else None)
        if raw is not None:  # the camera starts filming with the table at rest
            from lor_sim.experiments.episodes.camera import lead_in_frames

            still = renderer.render(scene.physics)
            for _ in range(lead_in_frames(fps)):
                raw.append(still)
        demo_episode = play(scene, expert_pi, rng, games=games,
                            observers=(film_demo, ProgressObserver(bar)))
        demo = episode_demonstration(demo_episode, "transition-rewards", expert, seed)
        watched = None
        if raw is not None:
            raw.close()
            bar.set_description("watching")
            learn_demo, watched = _watched(raw_path, camera, width, height, demo)
        else:
            learn_demo = demo
        bar.set_description(f"learning ({method})")
        t_learn = time.perf_counter()
        learnt, learn_info = learn_policy(method, learn_demo, seed)
        t_learn = time.perf_counter() - t_learn
        bar.set_description("imitation")
        scene.restart()
        film_imit = _filmed(scene, renderer, writer, stride, "imitation", filmstrip_game=0)
        imit_episode = play(scene, learnt, rng, games=games, observers=(film_imit, ProgressObserver(bar)))
        bar.total = bar.n
        bar.refresh()
    return _DemoFilm(demo_episode, demo, watched, learnt, learn_info, t_learn, imit_episode, film_demo, film_imit,
                     fps)


def _demo_report(film: _DemoFilm, wall: float, *, world, game: Game, method: str, expert: str,
                 expert_pi: np.ndarray, seed: int, camera_view: bool, camera: str, width: int, height: int,
                 paths: dict[str, Path]) -> dict:
    """The JSON report of :func:`run_demo` from what ``film`` holds: the games beside the optimal
    expert's step counts, the timings, the policies against the true task's, and the files."""
    from lor_sim.lor.experts import optimal_policy

    demo_episode, imit_episode, demo = film.demo_episode, film.imit_episode, film.demo
    played = []
    for phase, episode in (("demonstration", demo_episode), ("imitation", imit_episode)):
        for g in episode.games:
            played.append({"phase": phase, **g, "expert_steps": expert_steps_to_clear(g["start"], game=game)})
    timings = {
        "wall_s": wall,
        "render_s": film.film_demo.timings.render + film.film_imit.timings.render,
        "encode_s": film.film_demo.timings.encode + film.film_imit.timings.encode,
        "learn_s": film.learn_s,
        "frames": film.film_demo.timings.frames + film.film_imit.timings.frames,
    }
    timings["physics_and_rest_s"] = wall - timings["render_s"] - timings["encode_s"] - film.learn_s
    expert_greedy = np.argmax(expert_pi, axis=1)
    table = policy_table(expert_greedy, film.learnt, game=game)
    name = lambda policy: {game.states[x]: game.actions[int(a)] for x, a in enumerate(policy)}  # noqa: E731
    return {
        "method": method,
        "expert": expert,
        "seed": seed,
        "world": "physics",
        "jitter_m": world.placement_jitter,
        "randomize": world.randomize,
        **({} if game.is_paper else {"game": game.to_dict()}),
        "expert_policy": name(expert_greedy),
        "learnt_policy": name(film.learnt),
        "learnt_policy_optimal": all(row["optimal"] for row in table),
        "policy_table": table,
        "learning": film.learn_info,
        "demonstration": {"kind": demo.kind, "steps": len(demo), "world": demo.world},
        "perception": "camera" if camera_view else "ground-truth",
        **({"watched": film.watched} if film.watched is not None else {}),
        "games": played,
        "faults": demo_episode.faults + imit_episode.faults,
        "video": str(paths["video"]),
        "video_fps": film.fps,
        "filmstrip": str(paths["filmstrip"]),
        "camera": camera,
        "size": [width, height],
        "timings": timings,
        "optimal_policy": name(optimal_policy(task=game)),
        "report": str(paths["report"]),
    }


def run_demo(*, out="renders", method: str = "4.2.1", expert: str = "optimal", games: int = DEMO_GAMES,
             seed: int = 0, width: int = 640, height: int = 480, camera: str = "front",
             perception: str = "ground-truth", progress: bool = True, world=None) -> dict:
    """The main job (see the module docstring); returns the JSON report it writes.

    ``world`` (a physics :class:`~lor_sim.experiments.core.world.WorldSpec`, default the
    nominal robot) is the robot's world;
    ``perception="camera"`` learns from the demonstration as the camera saw it."""
    from lor_sim.lor.experts import expert_policy
    from lor_sim.render.backend import require_loadable
    from lor_sim.render.camera import GL_BACKEND
    from lor_sim.render.filmstrip import make_filmstrip, save_png
    require_loadable(GL_BACKEND)  # before anything is made: a backend that cannot render is an error
    world = WorldSpec("physics") if world is None else world
    game = world.table_game
    expert_pi = expert_policy(expert, task=game)  # an unknown expert or a bad policy file fails here, before any work
    out = Path(out)
    prepare_folder(out)
    paths = {"video": out / "demo.mp4", "filmstrip": out / "demo_filmstrip.png", "report": out / "demo.json"}
    camera_view = perception == "camera"
    if camera_view:
        paths.update({"raw": out / "demo_camera.mp4", "seen": out / "demo_seen.json"})
    for path in paths.values():
        check_writable(path)
    t_start = time.perf_counter()
    scene = world.scene(np.random.SeedSequence([seed, 0]))
    rng = np.random.default_rng([seed, 1])
    film = _film_demo(scene, rng, expert_pi, expert=expert, method=method, games=games, seed=seed, width=width,
                      height=height, camera=camera, video_path=paths["video"], raw_path=paths.get("raw"),
                      progress=progress)
    if not film.film_imit.tiles:
        raise RuntimeError("the first imitated game had no primitive to show")
    save_png(paths["filmstrip"], make_filmstrip(film.film_imit.tiles, film.film_imit.tile_labels))
    wall = time.perf_counter() - t_start
    report = _demo_report(film, wall, world=world, game=game, method=method, expert=expert, expert_pi=expert_pi,
                          seed=seed, camera_view=camera_view, camera=camera, width=width, height=height, paths=paths)
    atomic_write_json(paths["report"], report)
    return report


def demo_summary(report: dict) -> str:
    """What ``lor-sim demo`` prints: the games against the expert's, timings, the files."""
    from lor_sim.experiments.reports.physics import world_text

    world = world_text(report)
    lines = [f"\nMethod {report['method']} learnt from {report['demonstration']['steps']} demonstrated steps "
             f"of the {report['expert']} expert on the robot ({world})."]
    if "watched" in report:
        w = report["watched"]
        lines.append(f"It learnt from what the camera saw: {w['steps']} steps watched (unknown: "
                     f"{w['unknown_states']} states, {w['unknown_actions']} actions), "
                     f"{'the same as' if w['same_as_truth'] else 'not the same as'} the {w['steps_true']} steps "
                     f"the physics read; video {w['video']}.")
    lines += ["| phase | game | start | steps to clear | expert |", "|---|---|---|---|---|"]
    for g in report["games"]:
        steps = g["steps"] if g["cleared"] else f"{g['steps']} (not cleared)"
        lines.append(f"| {g['phase']} | {g['game'] + 1} | {g['start']} | {steps} | {g['expert_steps']} |")
    lines.append(f"learnt policy optimal for the true task: {'yes' if report['learnt_policy_optimal'] else 'no'}")
    t = report["timings"]
    lines.append(f"wall {t['wall_s']:.1f} s (render {t['render_s']:.1f}, encode {t['encode_s']:.1f}, "
                 f"learn {t['learn_s']:.1f}, physics and the rest {t['physics_and_rest_s']:.1f}); "
                 f"{t['frames']} frames")
    lines.append(f"wrote {report['video']}, {report['filmstrip']} and {report['report']}")
    return "\n".join(lines)


def run_symbolic_demo(*, out="renders", seed: int = 0) -> tuple[dict, str]:
    """The symbolic experiment only: Table 1 (1000 runs), Table 2 and Figures 3-6.

    Returns the summary written to ``out/demo_symbolic.json`` and the text to print."""
    from lor_sim.experiments.commands import symbolic as R
    from lor_sim.experiments.tables.table1 import run_known_task

    out = Path(out)
    prepare_folder(out)
    path = check_writable(out / "demo_symbolic.json")
    results = run_known_task(seeds=1000, seed=seed)
    data1, md1 = R.table1(results=results)
    data2, md2 = R.table2(seed=seed)
    figures = R.figures(out / "figures", results=results)
    summary = {"world": "symbolic", "table1": data1, "table2": data2, "figures": [str(p) for p in figures]}
    atomic_write_json(path, summary)
    text = f"{md1}\n\n{md2}\n\nwrote {path} and {len(figures)} figures in {out / 'figures'}"
    return summary, text


# ------------------------------------------------------------------ other commands


def render_policy(*, out, policy=None, method: str | None = None, demo=None, games: int = 2, seed: int = 0,
                  width: int = 640, height: int = 480, camera: str = "front", progress: bool = True,
                  world=None) -> dict:
    """``lor-sim render``: the robot follows a policy (from a file, or learnt by ``method``
    from the ``Demonstration`` ``demo``) for ``games`` games, filmed to ``out``, in ``world``
    (a physics :class:`~lor_sim.experiments.core.world.WorldSpec`, default the nominal robot).

    Returns the games played, the frame count and the frame rate."""
    from tqdm import tqdm

    from lor_sim.experiments.episodes.play import play
    from lor_sim.experiments.episodes.film import video_stride
    from lor_sim.render.camera import OffscreenRenderer
    from lor_sim.render.video import VideoWriter

    out = check_writable(out)
    if (policy is None) == (method is None):
        raise ValueError("give either `policy=FILE.json`, or `method=M` and `demo=FILE`")
    world = WorldSpec("physics") if world is None else world
    table = world.table_game  # the game the robot's table plays: a policy or demonstration of another is refused
    if policy is not None:
        from lor_sim.lor.policy_file import load_policy_file

        actions = load_policy_file(policy, table)
    else:
        if demo is None:
            raise ValueError(f"`method={method!r}` needs `demo=FILE`")
        actions, _ = learn_policy(method, demo, seed, task=table)
    scene = world.scene(np.random.SeedSequence([seed, 0]))
    stride, fps = video_stride(scene.control_timestep)
    with tqdm(desc="render", unit="primitive", disable=not progress) as bar, OffscreenRenderer(
        scene.physics, width, height, camera=camera, shadow_size=1024
    ) as renderer, VideoWriter(out, fps) as writer:
        film = _filmed(scene, renderer, writer, stride, "imitation")
        episode = play(scene, actions, np.random.default_rng([seed, 1]), games=games,
                       observers=(film, ProgressObserver(bar)))
    return {"video": str(out), "games": episode.games, "frames": film.timings.frames, "fps": fps,
            "policy": {scene.game.states[x]: scene.game.actions[int(a)] for x, a in enumerate(actions)},
            "camera": camera,
            "size": [width, height], "seed": seed, "jitter_m": world.placement_jitter,
            "randomize": world.randomize}
