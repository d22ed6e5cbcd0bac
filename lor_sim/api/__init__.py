"""The Python API: one function per ``lor-sim`` command, the command line a view of it.

Every function takes keyword arguments named like its command's options
(``--suboptimal-prob`` -> ``suboptimal_prob``, ``--json`` -> ``json``), each with the
option's default written in its signature (``slots=2``, ``seeds=TABLE1_RUNS``: the
constant the option's default is); :func:`lor_sim.options.takes` checks each against
the option's when the function is defined, so a default changed in one place and not the
other is a ``TypeError`` at import.  Each returns a :class:`Report`: the dict its ``--json``
writes (a plain ``dict`` subclass), with the summary the command prints in
``Report.text``.  Output paths (``json=``, ``out=``) are checked before any work
is done and written atomically.  Bad input raises ``ValueError`` (or one of its
subclasses: ``DemonstrationError``, ``ModelFileError``, ...), ``KeyError`` or
``FileNotFoundError`` with a message that says what was wrong and where.  A message names
the parameters it is about in backticks, a name or a name and value
(``"... leave out `jitter` and `randomize`"``, ``"... use it with `world='physics'`"``); the
command line prints the same message with its flags there (``--jitter``, ``--world physics``:
:func:`lor_sim.cli.on_command_line`).

    import lor_sim
    t1 = lor_sim.reproduce("table1", seeds=1000, world="symbolic")
    t1["rows"]["4.1.3"]["optimal"]["mean"]
    print(t1.text)

Importing this module imports no MuJoCo: each function imports the experiment it
runs when it is called.
"""

from __future__ import annotations

import json as _json
from pathlib import Path

from lor_sim.api.common import Report, demonstration_of, finish, game_of, policy_table, resolve_task, writable
from lor_sim.api.perception import perception_eval, perception_sweep, watch
from lor_sim.api.tasks import describe_task, reproduce_combined, reproduce_tasks
from lor_sim.experiments.commands.minari import DEFAULT_STEPS as EPISODE_STEPS
from lor_sim.experiments.commands.scaling import DEFAULT_OUT as SCALING_OUT
from lor_sim.experiments.commands.table3_sweep import DEFAULT_OUT as SWEEP_OUT
from lor_sim.experiments.core.world import WorldSpec
from lor_sim.experiments.tables import scaling as SC, table3_sweep as T3, table4 as T4
from lor_sim.experiments.tables.model import DEFAULT_ROLLOUTS
from lor_sim.experiments.tables.physics import PhysicsSettings
from lor_sim.game.spec import KINDS as OBJECT_KINDS
from lor_sim.io import prepare_folder
from lor_sim.lor.experts import DEFAULT_DEMO_STEPS, DEFAULT_SUBOPTIMAL_PROB
from lor_sim.lor.methods import BIRL_REWARDS, ESTIMATES, SOLVERS
from lor_sim.options import Q_STEPS, REPORT_OUT, REPRODUCIBLE, TABLE1_RUNS, check_choice, takes

MODEL_JSON_STATES = 1024
"""``model`` writes the dense ``P`` as JSON up to this many states (five slots: about 150 MB)."""


@takes("model")
def model(*, gamma=None, json=None, slots=2, kinds=OBJECT_KINDS, task=None) -> Report:
    """The task's model: ``P[a][x][y]``, ``r[x]`` (or ``r[x][a]``), ``gamma``, state and action
    names; ``slots`` and ``kinds`` pose a recycling game other than the paper's (then its
    specification is in ``game``), ``task`` any other task (then its source is in ``task``, with
    its start distribution, terminal and goal states).  ``gamma`` defaults to the task's."""
    from lor_sim.task import task_record

    out = writable(json)
    spec = resolve_task(task, slots, kinds)
    gamma = spec.gamma if gamma is None else gamma
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"gamma must lie in [0, 1), got {gamma!r}")
    if spec.n_states > MODEL_JSON_STATES:
        raise ValueError(f"the model of {spec.describe()} has {spec.n_actions * spec.n_states ** 2:,} "
                         f"entries; model writes tasks of up to {MODEL_JSON_STATES} states as JSON (five slots)")
    data = task_record(spec)
    data.update({"states": list(spec.states), "actions": list(spec.actions), "P": spec.transition_matrix().tolist(),
                 "r": spec.reward.tolist(), "gamma": gamma})
    if spec.game is None:
        data.update({"start": spec.start.tolist(), "terminal": [spec.states[t] for t in spec.terminal],
                     "goal": [spec.states[g] for g in spec.goal]})
    return finish(data, "" if out else _json.dumps(data, indent=1), out)


@takes("scene")
def scene(*, slots=2, out, json=None) -> Report:
    """The robot's table of ``slots`` slots built in memory (:func:`lor_sim.sim.build.scene_spec`),
    written to ``out`` as one MuJoCo XML file; the report says what it holds."""
    from lor_sim.io import atomic_write_text
    from lor_sim.sim.build import scene_summary

    target, summary_out = writable(out), writable(json)
    xml, data = scene_summary(slots)
    atomic_write_text(target, xml)
    data["out"] = str(target)
    return finish(data, f"wrote {target} ({data['slots']} slots, {data['nbody']} bodies, {data['ngeom']} geoms)",
                   summary_out)


@takes("record-demo")
def record_demo(*, out=None, expert="optimal", kind="transition-rewards", seed=0, steps=DEFAULT_DEMO_STEPS,
                suboptimal_prob=DEFAULT_SUBOPTIMAL_PROB, world="symbolic", slots=2, kinds=OBJECT_KINDS, task=None,
                starts="task", trajectory=None, video=None, camera="front", width=640, height=480, jitter=None,
                randomize=False, progress=True) -> Report:
    """An expert's demonstration (§4.1's four kinds), symbolic or played on the robot.

    Returns the demonstration file's dict (``lor-demonstration`` format), written to
    ``out`` when given; ``trajectory`` (physics only) also saves the continuous
    recording as ``.npz``; ``video`` (physics only) the scene camera ``camera``'s raw
    H.264 video (``width`` x ``height``, 25 frames/s, real time, no captions) of exactly
    the demonstration's steps, for ``watch``.  ``steps`` is capped per world
    (``MAX_DEMO_STEPS``).  ``jitter`` (metres, default the scene's) and ``randomize``
    (physics only) set up the robot's world: where objects are placed, and per-game
    physical parameters.  ``slots`` and ``kinds`` pose a game other than the paper's (the
    robot's table of ``slots``, all three kinds); ``task`` any other finite task (symbolic only),
    ``starts`` where the expert starts (``"uniform"``: every non-terminal state); the file records
    them."""
    from lor_sim.game.spec import KINDS
    from lor_sim.lor.demonstration import save_demonstration
    from lor_sim.lor.experts import check_demo_steps, check_expert

    spec_task = resolve_task(task, slots, kinds)
    if spec_task.game is None and world != "symbolic":
        raise ValueError(f"the robot plays the recycling game; {spec_task.describe()} is played with "
                         f"`world='symbolic'`")
    if starts != "task" and world != "symbolic":
        raise ValueError("`starts='uniform'` draws symbolic demonstrations; the robot's start is the scene's")
    game = spec_task.game  # the robot's game (a task that is not one was refused on the robot above)
    if world != "symbolic" and game.kinds != KINDS:
        raise ValueError(f"the robot's table holds all three kinds; the game of {game.describe()} is played with "
                         f"`world='symbolic'`")
    check_expert(expert, task=spec_task)
    check_demo_steps(steps, world)
    spec = WorldSpec(world, jitter, randomize, **({"slots": game.slots} if world != "symbolic" else {}))
    out_path, trajectory_path, video_path = writable(out), writable(trajectory), writable(video)
    lines = []
    if world == "symbolic":
        if trajectory_path is not None or video_path is not None:
            raise ValueError("`trajectory` and `video` record the physics; use them with `world='physics'`")
        from lor_sim.lor.experts import record_demonstration

        demo = record_demonstration(expert, kind, seed, steps, suboptimal_prob=suboptimal_prob, task=spec_task,
                                    starts=starts)
    elif video_path is not None:
        if trajectory_path is not None:
            raise ValueError("give `video` or `trajectory`, not both (each replays the demonstration its own way)")
        if video_path.suffix.lower() != ".mp4":
            raise ValueError(f"`video` must be an .mp4 file, got {str(video_path)!r}")
        from lor_sim.experiments.episodes.camera import record_camera_demonstration
        from lor_sim.experiments.perception.watching import check_camera

        check_camera(camera)
        demo, info = record_camera_demonstration(expert, kind, seed, steps, suboptimal_prob, video_path,
                                                 camera=camera, width=width, height=height, progress=progress,
                                                 world=spec)
        lines.append(f"wrote {video_path}: {info['frames']} frames at {info['fps']:g} fps ({info['duration_s']:.1f} s, "
                     f"camera {camera!r}, {width}x{height})")
    else:
        from lor_sim.experiments.episodes.record import record_physics_demonstration

        demo, recording = record_physics_demonstration(expert, kind, seed, steps, suboptimal_prob,
                                                       trajectory_path=trajectory_path, progress=progress,
                                                       world=spec)
        if recording is not None:
            lines.append(f"wrote {trajectory_path}: {recording.n_steps} control steps, "
                         f"{len(recording.primitive_start)} primitives")
    summary = f"{len(demo)} steps of a {demo.kind} demonstration by the {demo.expert} expert ({demo.world})"
    if not spec_task.is_paper:
        summary += f" in {spec_task.describe()}"
    if out_path is not None:
        save_demonstration(demo, out_path)
        summary = f"wrote {out_path}: {summary}"
    return Report(demo.to_dict(), "\n".join(lines + [summary]))


@takes("learn")
def learn(*, method, demo=None, seed=0, steps=Q_STEPS, solver=SOLVERS[0], model="known", alpha=None,
          chain_steps=None, reward=BIRL_REWARDS[0], estimate=ESTIMATES[0], json=None, slots=None, kinds=None,
          task=None) -> Report:
    """One learner on one demonstration: ``pure-rl``, Methods ``4.1.1``-``4.2.2``.

    ``demo`` is a demonstration file's path, its parsed dict, or a
    ``Demonstration``.  ``steps``: Q-learning steps (4.1.x); ``solver``: how 4.2.1
    solves its goal reward; ``model``, ``alpha``, ``chain_steps``, ``reward``: Method
    4.2.2's transition model, confidence, PolicyWalk steps and what its reward depends
    on (``"state"``: ``r(x)``; ``"state-action"``: ``r(x, a)``, §6's action level);
    ``estimate``: its policy optimal for the MAP reward (``"map"``) or the posterior mean.  The task
    is the demonstration's; ``slots`` and ``kinds`` pose pure RL's recycling game, ``task`` any
    other task (a ``--task`` string or a ``Task``; with a demonstration it must be its task, and
    a demonstration of a task file needs it).
    """
    from lor_sim.lor.methods import learn as run_learn

    out = writable(json)
    given = None if task is None else resolve_task(task, slots, kinds)
    demo = None if demo is None else demonstration_of(demo, given)
    game = given if given is not None else game_of(slots, kinds, demo)
    report = run_learn(method, demo, seed, steps=steps, solver=solver, model=model, alpha=alpha,
                       chain_steps=chain_steps, reward=reward, task=game, estimate=estimate)
    data = report.to_json()
    lines = [f"method {data['method']}"]
    lines += [f"  {key}: {data[key]}" for key in
              ("goal_fraction", "total_reward", "true_total_reward", "goal", "log_likelihood", "acceptance_rate")
              if key in data]
    if "reward" in data and len(data["reward"]) > 64:
        lines.append(f"  reward: {len(data['reward'])} values (in the --json file)")
    elif "reward" in data:
        rows = data["reward"] if isinstance(data["reward"][0], list) else [data["reward"]]
        lines.append("  reward: " + " | ".join(" ".join(f"{v:g}" for v in row) for row in rows))
    lines += ["policy:", policy_table(data["policy"]),
              f"non-optimal for the true task: {', '.join(data['non_optimal_states']) or 'none'}"]
    return finish(data, "\n".join(lines), out)


@takes("methods")
def methods(*, combinations=False, json=None) -> Report:
    """The taxonomy of imitation-like behaviours (§4.3, §6) as data; with ``combinations``, also the
    methods in combination (§6) and the grammar of their ids."""
    from lor_sim.lor.registry import COMBINATIONS, combinations_json, combinations_markdown, taxonomy_json, \
        taxonomy_markdown

    out = writable(json)
    if combinations:
        return finish({**taxonomy_json(), **combinations_json()},
                      taxonomy_markdown() + "\n\n" + combinations_markdown(), out)
    return finish(taxonomy_json(), taxonomy_markdown() + f"\n\n{len(COMBINATIONS)} methods in combination (§6), "
                  "such as 4.2.2+4.1.1: lor-sim methods --combinations", out)


@takes("sweep-alpha")
def sweep_alpha(*, demo, alphas=(0.1, 0.3, 1.0, 3.0, 10.0), seed=0, model="known", chain_steps=None, chains=3,
                json=None, task=None) -> Report:
    """Method 4.2.2 over confidence values ``alphas`` (§4.4), ``chains`` PolicyWalk chains each, on
    the demonstration's task (``task`` resolves a demonstration of a task file)."""
    from lor_sim.experiments.reports.paper import alpha_sweep_markdown
    from lor_sim.experiments.tables.alpha_sweep import sweep_alpha as run_sweep

    out = writable(json)
    demo = demonstration_of(demo, None if task is None else resolve_task(task))
    data = run_sweep(demo, list(alphas), seed=seed, model=model, n_steps=chain_steps, chains=chains)
    return finish(data, alpha_sweep_markdown(data), out)


# ------------------------------------------------------------------ the paper's experiments


@takes("reproduce table1")
def reproduce(what, *, seeds=TABLE1_RUNS, seed=0, steps=Q_STEPS, json=None, out=None, world="symbolic",
              physics_seeds=PhysicsSettings.physics_seeds, workers=None, model=None, model_rollouts=DEFAULT_ROLLOUTS,
              resume=False, perception="ground-truth", camera_pool=PhysicsSettings.camera_pool,
              perception_fps=PhysicsSettings.perception_fps, randomized_table1=PhysicsSettings.randomized_table1,
              executor="local", ray_address=None, jitter=None, randomize=False, progress=True, task=None,
              starts="task") -> Report:
    """The paper's Table 1, 2 or 3, Figures 3-6, or ``all`` of them in a report
    (``what``); Table 3 over demonstration length x alpha is :func:`reproduce_table3_sweep`.
    Table 1 also runs on any ``task`` (a ``--task`` string or a ``Task``; symbolic), its
    demonstrations starting as ``starts`` says (``"uniform"``: every non-terminal state).

    ``world="physics"`` runs them with the robot as the world (demonstrations on the
    robot, the physics-estimated model cached at ``model``, direct learning on the
    robot with ``physics_seeds`` runs per cell, over ``workers`` processes, resumable),
    with objects placed within ``jitter`` metres of the slot centres (default the
    scene's) and, with ``randomize``, per-game physical parameters; ``all`` on the
    nominal robot also runs Table 1 on the randomised one (``randomized_table1``, about
    half the run's time).  ``out`` is the folder of figures and reports (default
    ``renders/figures``, ``renders/report`` or ``renders/physics``).  ``executor="ray"``
    runs the physics units on Ray (``ray_address``: ``None`` starts a local instance of
    ``workers`` CPUs, ``"auto"`` or ``HOST:PORT`` joins a cluster), with the same results.
    ``perception="camera"`` (physics) also films each demonstration and learns from what
    the camera saw, beside the ground truth: ``camera_pool`` demonstrations per expert for
    Table 1, filmed at ``perception_fps`` (:mod:`lor_sim.experiments.perception.camera_tables`).
    """
    if what == "table3-sweep":
        raise ValueError("table3-sweep has options of its own: lor_sim.reproduce_table3_sweep(...)")
    check_choice("experiment", what, REPRODUCIBLE)
    check_choice("starts", starts, ("task", "uniform"))
    if (task is not None or starts != "task") and (what != "table1" or world != "symbolic"):
        raise ValueError("`task` and `starts` run Table 1 in the symbolic world only")
    spec = WorldSpec(world, jitter, randomize)
    if perception == "camera" and world != "physics":
        raise ValueError("`perception='camera'` watches the robot: use it with `world='physics'`")
    if world == "physics":
        from lor_sim.experiments.commands.physics import reproduce_physics
        from lor_sim.experiments.tables.physics import PhysicsSettings

        settings = PhysicsSettings(
            seeds=seeds, physics_seeds=physics_seeds, seed=seed, steps=steps, rollouts=model_rollouts,
            workers=workers, out_dir=Path(out) if out else Path("renders/physics"),
            model_path=Path(model) if model else None, resume=resume, progress=progress,
            executor=executor, ray_address=ray_address, world=spec,
            perception=perception, camera_pool=camera_pool, perception_fps=perception_fps,
            randomized_table1=randomized_table1)
        target = writable(json)
        data, text = reproduce_physics(what, settings)
        return finish(data, text, target)
    if resume:
        raise ValueError("`resume` continues an interrupted `world='physics'` run; the symbolic tables take "
                         "seconds and keep no checkpoint")
    if executor != "local" or ray_address is not None:
        raise ValueError("`executor`/`ray_address` spread the units of `world='physics'`; the symbolic tables "
                         "are vectorised in one process")
    from lor_sim.experiments.commands import symbolic as R

    target = writable(json)
    if what in ("figures", "all"):
        folder = Path(out or ("renders/figures" if what == "figures" else REPORT_OUT))
        prepare_folder(folder)
        if what == "figures":
            paths = R.figures(folder, seeds=seeds, seed=seed, steps=steps)
            data = {"figures": [str(p) for p in paths]}
            return finish(data, "\n".join(f"wrote {p}" for p in paths), target)
        path, data = R.report_all(folder, seeds=seeds, seed=seed, steps=steps, progress=progress)
        return finish({**data, "report": str(path)}, f"wrote {path}\nwrote {data['index_html']}", target)
    if what == "table1" and (task is not None or starts != "task"):
        data, markdown = R.table1(seeds=seeds, seed=seed, steps=steps, task=resolve_task(task), starts=starts)
    elif what == "table1":
        data, markdown = R.table1(seeds=seeds, seed=seed, steps=steps)
    elif what == "table2":
        data, markdown = R.table2(seed=seed)
    else:
        data, markdown = R.table3(seed=seed)
    return finish(data, markdown, target)


@takes("reproduce table3-sweep")
def reproduce_table3_sweep(*, seeds=T3.DEFAULT_SEEDS, seed=0, json=None, out=str(SWEEP_OUT), world="symbolic",
                           workers=None, resume=False, lengths=T3.DEFAULT_LENGTHS, alphas=T3.DEFAULT_ALPHAS,
                           chain_steps=T3.DEFAULT_CHAIN_STEPS, probes=True, executor="local", ray_address=None,
                           progress=True) -> Report:
    """Table 3 as a distribution over demonstration ``lengths`` x ``alphas`` (``seeds``
    per cell, ``chain_steps`` PolicyWalk steps; ``probes``: what would reach the paper's
    numbers), with its heatmap and checkpoint in ``out``, spread over ``workers`` or Ray
    (:mod:`lor_sim.experiments.tables.table3_sweep`); symbolic world only."""
    from lor_sim.experiments.commands.table3_sweep import run_table3_sweep

    if world != "symbolic":
        raise ValueError("table3-sweep runs in the symbolic world only")
    target = writable(json)
    data = run_table3_sweep(
        out=out, json=target, lengths=lengths, alphas=alphas, seeds=seeds, seed=seed, chain_steps=chain_steps,
        probes=probes, workers=workers, resume=resume, progress=progress, executor=executor,
        ray_address=ray_address)
    text = f"{data['markdown']}\nwrote {data['heatmap']}"
    return Report(data, text if target is None else f"{text}\nwrote {target}")


@takes("reproduce scaling")
def reproduce_scaling(*, slots=SC.DEFAULT_SLOTS, seeds=SC.DEFAULT_SEEDS, runs=SC.DEFAULT_IMITATION_RUNS, seed=0,
                      json=None, out=str(SCALING_OUT), world="symbolic", rollouts=None, physics_seeds=None,
                      workers=None, resume=False, executor="local", ray_address=None, jitter=None, randomize=False,
                      progress=True) -> Report:
    """The methods over the game's size (:mod:`lor_sim.experiments.tables.scaling`): per number of
    ``slots``, Table 1 (``seeds`` runs per cell), the steps to 90 % of the optimal goal share,
    Table 4's emulation and imitation rows and Method 4.2.2 against demonstration length
    (``runs`` demonstrations each), with the figure and the checkpoint in ``out``, spread over
    ``workers`` or Ray.  ``world="physics"``: Table 1 from ``physics_seeds`` demonstrations per expert
    on the robot and its model of ``rollouts`` per pair (:mod:`~lor_sim.experiments.tables.scaling_physics`)."""
    from lor_sim.experiments.commands.scaling import run_scaling

    target = writable(json)
    data = run_scaling(out=out, json=target, slots=slots, seeds=seeds, runs=runs, seed=seed, workers=workers,
                       resume=resume, progress=progress, executor=executor, ray_address=ray_address,
                       world=WorldSpec(world, jitter, randomize), rollouts=rollouts, physics_seeds=physics_seeds)
    text = f"{data['markdown']}\nwrote {data['figure']}"
    return Report(data, text if target is None else f"{text}\nwrote {target}")


@takes("compare")
def compare(*, experts=T4.DEFAULT_EXPERTS, methods=T4.DEFAULT_METHODS, world="symbolic", seed=0, seeds=None,
            demo_steps=T4.DEFAULT_DEMO_STEPS, held_out=None, video=None, tile_width=320, tile_height=240,
            camera="front", workers=None, json=None, task=None, starts="task", progress=True) -> Report:
    """Table 4: every method learns from every demonstrator; what each behaviour class
    copies (the goal, the route, the choice among equals), with the finding written from
    the numbers (:mod:`lor_sim.experiments.tables.table4`).  ``experts`` default to the two
    styled ones, ``methods`` to all (``4.2.2:state-action`` included); ``video`` films the
    demonstrators and learners side by side on the robot in tiles of ``tile_width`` x
    ``tile_height``.  ``task`` runs Table 4 on any task (symbolic), its demonstrations starting as
    ``starts`` says."""
    from lor_sim.experiments.commands import compare as CC

    target, film = writable(json), writable(video)
    on_task = {} if task is None and starts == "task" else {"task": resolve_task(task), "starts": starts}
    if on_task and film is not None:
        raise ValueError("`video` films the robot, which plays the paper's game; leave out `task` and `starts`")
    data = CC.compare(experts=experts, methods=methods, world=world, seed=seed, seeds=seeds, demo_steps=demo_steps,
                      held_out=held_out, video=None if film is None else str(film), tile_width=tile_width,
                      tile_height=tile_height, camera=camera, workers=workers, progress=progress, **on_task)
    lines = [data["markdown"]]
    if film is not None:
        lines.append(f"wrote {film} ({data['video']['frames']} frames, {data['video']['timings']['wall_s']:.0f} s)")
    lines.append(f"compare took {data['wall_s']:.1f} s")
    return finish(data, "\n".join(lines), target)


# ------------------------------------------------------------------ the robot


@takes("demo")
def demo(*, out="renders", method="4.2.1", expert="optimal", games=3, seed=0, width=640, height=480, camera="front",
         symbolic=False, perception="ground-truth", compare=False, slots=2, jitter=None, randomize=False,
         progress=True) -> Report:
    """The main job: the robot demonstrates ``games`` games, ``method`` learns from what it
    saw, the robot imitates; writes ``demo.mp4``, ``demo_filmstrip.png`` and ``demo.json``
    in ``out``.  ``symbolic=True`` runs the symbolic experiment only (no physics, no video);
    ``compare=True`` makes the comparison video instead
    (:func:`lor_sim.experiments.commands.compare.compare_demo`: ``compare.mp4``, ``compare.json``).
    ``perception="camera"``: the method learns from the demonstration as the camera saw it
    (its raw video ``demo_camera.mp4``, watched into ``demo_seen.json``).
    ``jitter`` (metres, default the scene's), ``randomize`` and ``slots`` (the table's size) set
    up the robot's world."""
    from lor_sim.experiments.commands import demo as D

    if slots != 2 and (symbolic or compare):
        raise ValueError("`slots` builds the robot's table of that size; `symbolic` and `compare` play the paper's")
    spec = WorldSpec("symbolic" if symbolic else "physics", jitter, randomize, slots)
    if compare:
        if spec.jitter is not None or spec.randomize:
            raise ValueError("`compare` films the nominal robot; leave out `jitter` and `randomize`")
        if symbolic:
            raise ValueError("`compare` films the robot; leave out `symbolic`")
        if perception != "ground-truth":
            raise ValueError("`compare` learns from the robot's own reading of the demonstration; leave out "
                             "`perception`")
        from lor_sim.experiments.commands.compare import compare_demo

        data = compare_demo(out=out, seed=seed, camera=camera, progress=progress)
        return Report(data, f"{data['markdown']}\nwrote {data['video']['path']} ({data['video']['frames']} frames) "
                            f"and {data['report']}; took {data['wall_s']:.0f} s")
    if symbolic:
        if perception != "ground-truth":
            raise ValueError("`perception='camera'` watches the robot; leave out `symbolic`")
        data, text = D.run_symbolic_demo(out=out, seed=seed)
        return Report(data, text)
    from lor_sim.lor.experts import check_expert

    check_expert(expert, task=spec.table_game)
    data = D.run_demo(out=out, method=method, expert=expert, games=games, seed=seed, width=width,
                      height=height, camera=camera, perception=perception, progress=progress, world=spec)
    return Report(data, D.demo_summary(data))


@takes("estimate-model")
def estimate_model(*, rollouts=DEFAULT_ROLLOUTS, seed=0, workers=1, json=None, checkpoint=None, resume=False,
                   executor="local", ray_address=None, slots=2, sample=None, jitter=None, randomize=False,
                   progress=True) -> Report:
    """``P[a, x, y]`` from ``rollouts`` physics rollouts of every state and action, with
    each non-empty pair's success (outcome = the game's) and its Wilson 95 % interval.

    Objects are placed within ``jitter`` metres of the slot centres (default the scene's);
    ``randomize`` gives every rollout its own masses, frictions, sizes and actuator
    gains.  Partial results are checkpointed after every pair (default
    ``JSON.partial.json`` beside ``json``) and removed when the run completes;
    ``resume=True`` plays only the pairs the checkpoint lacks and gives the same result.
    ``executor="ray"`` plays the pairs on Ray (``ray_address``: ``None`` starts a local
    instance of ``workers`` CPUs, ``"auto"`` or ``HOST:PORT`` joins a cluster), bit for
    bit the same JSON.  ``slots``: the robot's table of that size; ``sample``: a stratified
    sample of that many states per stratum instead of every pair (for the larger tables).
    """
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint
    from lor_sim.experiments.reports.physics import estimate_summary
    from lor_sim.experiments.tables.model import estimate_model as run_estimate

    world = WorldSpec("physics", jitter, randomize, slots)
    out = writable(json)
    checkpoint = checkpoint or (None if out is None else checkpoint_path(out))
    if resume and checkpoint is None:
        raise ValueError("`resume` needs the checkpoint of the interrupted run: give `json=PATH` or "
                         "`checkpoint=PATH`")
    checkpoint = writable(checkpoint)
    data = run_estimate(rollouts=rollouts, seed=seed, workers=workers, progress=progress,
                        checkpoint=checkpoint, resume=resume, world=world, executor=executor, ray_address=ray_address,
                        sample=sample)
    report = finish(data, estimate_summary(data), out)
    remove_checkpoint(checkpoint)
    return report


@takes("export-minari")
def export_minari(*, expert="optimal", episodes=10, steps=EPISODE_STEPS, seed=0,
                  suboptimal_prob=DEFAULT_SUBOPTIMAL_PROB, jitter=None, randomize=False, slots=2, dataset_id, out,
                  trajectories=True, json=None, progress=True) -> Report:
    """``episodes`` expert episodes of ``steps`` primitives on ``lor_sim/RecyclingPhysics-v0``
    as the Minari dataset ``dataset_id`` in the datasets folder ``out`` (the ``minari``
    extra); load it with ``MINARI_DATASETS_PATH=out`` and ``minari.load_dataset(dataset_id)``.
    Fields, infos and trajectories: :mod:`lor_sim.experiments.commands.minari`."""
    from lor_sim.experiments.commands.minari import export_minari as run_export

    target = writable(json)
    data = run_export(expert=expert, episodes=episodes, seed=seed, dataset_id=dataset_id, out=out, steps=steps,
                      suboptimal_prob=suboptimal_prob, jitter=jitter, randomize=randomize, trajectories=trajectories,
                      progress=progress, slots=slots)
    text = (f"wrote {data['path']}: {data['episodes']} episodes, {data['total_steps']} steps "
            f"(MINARI_DATASETS_PATH={out}, minari.load_dataset({data['dataset_id']!r}))")
    return finish(data, text, target)


@takes("render")
def render_policy(*, policy=None, method=None, demo=None, games=2, seed=0, width=640, height=480, camera="front",
                  out, jitter=None, randomize=False, progress=True) -> Report:
    """``lor-sim render``: the robot follows a policy file (the JSON of ``learn``), or the
    policy ``method`` learns from ``demo``, for ``games`` games on a video at ``out``,
    in the world ``jitter`` (metres, default the scene's) and ``randomize`` set up."""
    from lor_sim.experiments.commands.demo import render_policy as run_render

    spec = WorldSpec("physics", jitter, randomize)
    target = writable(out)
    if (policy is None) == (method is None):
        raise ValueError("give either `policy=FILE.json`, or `method=M` and `demo=FILE`")
    if method is not None and demo is None:
        raise ValueError(f"`method={method!r}` needs `demo=FILE`")
    data = run_render(out=target, policy=policy, method=method,
                      demo=None if demo is None else demonstration_of(demo), games=games, seed=seed,
                      width=width, height=height, camera=camera, progress=progress, world=spec)
    lines = [f"game {g['game'] + 1}: {g['start']} cleared in {g['steps']} steps" if g["cleared"]
             else f"game {g['game'] + 1}: {g['start']} not cleared ({g.get('fault', 'abandoned')})"
             for g in data["games"]]
    lines.append(f"wrote {target} ({data['frames']} frames at {data['fps']:g} fps)")
    return Report(data, "\n".join(lines))


@takes("studio")
def serve_studio(*, port=8765, host="127.0.0.1", seed=0, jitter=None, randomize=False, slots=2, out="studio",
                 results=REPORT_OUT, speed=1.0, open_file=None) -> Report:
    """Serve the studio (:mod:`lor_sim.studio`) until interrupted, with ``open_file`` (a demonstration
    file) open if given; what was done in it."""
    from lor_sim.studio.app import run_studio

    data = run_studio(host=host, port=port, seed=seed, jitter=jitter, randomize=randomize, slots=slots, out=out,
                      results=results, speed=speed, open_file=open_file)
    return Report(data, f"studio stopped: {data['games']} games, {data['saved']} demonstrations saved")


@takes("replay")
def replay(trajectory, *, out=None, width=640, height=480, camera="front") -> Report:
    """Re-run a recording (``.npz``) from its controls; ``ValueError`` saying where it
    diverges if it does not reproduce its discrete states; with ``out``, film it."""
    from dataclasses import asdict

    from lor_sim.experiments.episodes.replay import replay as run_replay

    target = writable(out)
    result = run_replay(trajectory, target, width=width, height=height, camera=camera)
    if result.diverged_at is not None:
        raise ValueError(f"{trajectory}: replay diverged at {result.diverged_at}")
    text = (f"replayed {result.primitives} primitives in {len(result.games)} game(s): every discrete state "
            f"reproduced (largest state difference {result.max_state_error:.3g})")
    if len(result.games) > 1:
        text += "".join(f"\n  game {g['game']} from {g['start']}: {' '.join(g['actions'])} -> {g['states'][-1]}"
                        for g in result.games)
    if target is not None:
        text += f"\nwrote {target}"
    return Report({**asdict(result), "video": None if target is None else str(target)}, text)


__all__ = ["Report", "compare", "demo", "describe_task", "estimate_model", "export_minari", "learn", "methods", "model",
           "perception_eval", "perception_sweep", "record_demo", "render_policy", "replay", "reproduce",
           "reproduce_combined", "reproduce_scaling", "reproduce_table3_sweep", "reproduce_tasks", "scene",
           "serve_studio", "sweep_alpha", "watch"]
