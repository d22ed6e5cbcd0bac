"""Any finite task for the paper's learners: :class:`Task` and its constructors.

``mdp`` (arrays) <- ``game`` (the recycling game) <- ``task`` <- ``lor`` (the learners): a task
is one frozen finite MDP, whatever made it; the learners read only a task.

    from lor_sim.task import Task, from_gymnasium
    lake = from_gymnasium("FrozenLake-v1", map_name="8x8")      # the slip stays in the model
    Task.from_game(lor_sim.Game(slots=3))                         # the recycling game
"""

from lor_sim.task.task import Task, TaskError
from lor_sim.task.sources import as_task, from_arrays, from_game, from_gymnasium, highest_reward_states
from lor_sim.task.spec import parse_task, task_from_record, task_record
from lor_sim.task import files as _files


def _env(task: Task, render_mode: str | None = None):
    """A Gymnasium env over the task (:class:`lor_sim.task.env.TaskEnv`; Gymnasium is imported then)."""
    from lor_sim.task.env import TaskEnv

    return TaskEnv(task, render_mode)


# The class names its constructors, its file and its env, which live beside their sources (one
# way: those modules import the class, the class imports none of them).
Task.from_game = staticmethod(from_game)
Task.from_gymnasium = staticmethod(from_gymnasium)
Task.from_arrays = staticmethod(from_arrays)
Task.load = staticmethod(_files.load)
Task.save = _files.save
Task.env = _env

__all__ = ["Task", "TaskError", "as_task", "from_arrays", "from_game", "from_gymnasium", "highest_reward_states",
           "parse_task", "task_from_record", "task_record"]
