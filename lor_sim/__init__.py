"""lor_sim: learning by observation and reinforcement (LOR) on the recycling game.

Layers, one way: ``lor_sim.mdp`` (numpy MDP math) <- ``lor_sim.game`` (the symbolic
recycling game) <- ``lor_sim.task`` (any finite task, the game one of them) <- ``lor_sim.lor``
(demonstrations and Methods 4.1.1-4.2.2);
``lor_sim.sim`` (the MuJoCo scene) is grounded in the game by one small module;
``lor_sim.experiments`` and ``lor_sim.cli`` compose them.  Importing this package
does not import MuJoCo.

The Python API (:mod:`lor_sim.api`) has one function per ``lor-sim`` command, with
keyword arguments named like its options and their defaults (:mod:`lor_sim.options`),
each returning the dict its ``--json`` writes::

    import lor_sim
    lor_sim.demo(out="renders", games=3, seed=0)
    t1 = lor_sim.reproduce("table1", seeds=1000, world="symbolic")
    demo = lor_sim.record_demo(expert="optimal", kind="transitions", seed=3)
    lor_sim.learn(method="4.2.2", demo=demo, seed=1)["policy"]
    big = lor_sim.record_demo(expert="optimal", kind="transitions", seed=3, slots=4)  # 256 states
    lor_sim.reproduce_scaling(slots=[1, 2, 3], seeds=200)

The game is data (:class:`lor_sim.Game`): ``Game()`` is the paper's, ``Game(slots=4)`` the same
rules with four slots.  Any finite task is data too (:class:`lor_sim.Task`), and every symbolic
function takes one (``task=``: a ``Task``, a ``--task`` string where the API reads options)::

    lake = lor_sim.Task.from_gymnasium("FrozenLake-v1", map_name="8x8")
    demo = lor_sim.record_demo(task="gym:FrozenLake-v1", expert="optimal", kind="transitions", starts="uniform")
    lor_sim.learn(method="4.2.2", demo=demo)
"""

from lor_sim.envs import register_envs as _register_envs
from lor_sim.mdp import value_iteration

__version__ = "0.1.0"

API = ("Report", "compare", "demo", "describe_task", "estimate_model", "export_minari", "learn", "methods", "model",
       "perception_eval", "perception_sweep", "record_demo", "render_policy", "replay", "reproduce",
       "reproduce_combined", "reproduce_scaling", "reproduce_table3_sweep", "reproduce_tasks", "scene", "serve_studio", "sweep_alpha", "watch")
"""The names of :mod:`lor_sim.api`, loaded when one of them is first used: importing the
package (or any module of it) loads no command, option or experiment."""

__all__ = [*API, "Game", "Task", "value_iteration", "__version__"]


def __getattr__(name: str):
    if name == "Game":
        from lor_sim.game.spec import Game

        return Game
    if name == "Task":
        from lor_sim.task import Task

        return Task
    if name in API:
        from lor_sim import api

        globals()[name] = value = getattr(api, name)
        return value
    raise AttributeError(f"module 'lor_sim' has no attribute {name!r}")


_register_envs()
