"""The API of tasks beyond the recycling game: ``task describe`` and ``reproduce tasks``."""

from __future__ import annotations

from lor_sim.api.common import Report, finish, resolve_task, writable
from lor_sim.experiments.commands.combined import DEFAULT_OUT as COMBINED_OUT
from lor_sim.experiments.commands.tasks import DEFAULT_OUT as TASKS_OUT
from lor_sim.experiments.tables import combined as CB, tasks as TK
from lor_sim.options import takes


@takes("task describe")
def describe_task(*, task, json=None) -> Report:
    """What a task is (:func:`lor_sim.task.describe.describe`): sizes, terminal and goal states,
    the optimal value from its start, the share of states with tied optimal actions."""
    from lor_sim.task.describe import describe, describe_text

    out = writable(json)
    data = describe(resolve_task(task))
    return finish(data, describe_text(data), out)


@takes("reproduce tasks")
def reproduce_tasks(*, tasks=TK.DEFAULT_TASKS, seeds=TK.DEFAULT_SEEDS, runs=TK.DEFAULT_RUNS, seed=0, json=None,
                    out=str(TASKS_OUT), workers=None, resume=False, executor="local", ray_address=None,
                    progress=True) -> Report:
    """The methods on tasks lor_sim did not write (:mod:`lor_sim.experiments.tables.tasks`): per task
    (default names or ``--task`` strings), Table 1 (``seeds`` runs per cell), the steps to 90 % of
    the optimal share, Table 4's emulation and imitation rows and Method 4.2.2 beside maximum causal
    entropy IRL on the same demonstrations (``runs`` each), with the figure and the checkpoint in
    ``out``, spread over ``workers`` or Ray."""
    from lor_sim.experiments.commands.tasks import run_tasks

    target = writable(json)
    data = run_tasks(out=out, json=target, tasks=list(tasks), seeds=seeds, runs=runs, seed=seed, workers=workers,
                     resume=resume, progress=progress, executor=executor, ray_address=ray_address)
    text = f"{data['markdown']}\nwrote {data['figure']}"
    return Report(data, text if target is None else f"{text}\nwrote {target}")


@takes("reproduce combined")
def reproduce_combined(*, slots=CB.DEFAULT_SLOTS, tasks=None, runs=CB.DEFAULT_RUNS, seeds=CB.DEFAULT_SEEDS, seed=0,
                       json=None, out=str(COMBINED_OUT), workers=None, resume=False, executor="local",
                       ray_address=None, progress=True) -> Report:
    """Methods in combination with neither the reward nor the model known
    (:mod:`lor_sim.experiments.tables.combined`): per game size in ``slots`` (and task in ``tasks``),
    expert and demonstration length, each combination against its parts alone and the learners that
    know the task, ``runs`` demonstrations of ``seeds`` learners each, with the figure and the
    checkpoint in ``out``, spread over ``workers`` or Ray."""
    from lor_sim.experiments.commands.combined import run_combined

    target = writable(json)
    data = run_combined(out=out, json=target, slots=list(slots), tasks=list(tasks or ()), runs=runs, seeds=seeds,
                        seed=seed, workers=workers, resume=resume, progress=progress, executor=executor,
                        ray_address=ray_address)
    text = f"{data['markdown']}\nwrote {data['figure']}"
    return Report(data, text if target is None else f"{text}\nwrote {target}")
