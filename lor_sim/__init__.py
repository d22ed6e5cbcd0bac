"""lor_sim: learning by observation and reinforcement (LOR) on the recycling game.

Layers, one way: ``lor_sim.mdp`` (numpy MDP math) <- ``lor_sim.game`` (the symbolic
recycling game) <- ``lor_sim.lor`` (demonstrations and Methods 4.1.1-4.2.2);
``lor_sim.sim`` (the MuJoCo scene) is grounded in the game by one small module;
``lor_sim.experiments`` and ``lor_sim.cli`` compose them.  Importing this package
does not import MuJoCo.
"""

from lor_sim.mdp import value_iteration

__version__ = "0.1.0"

__all__ = ["value_iteration", "__version__"]

from lor_sim.envs import register_envs as _register_envs

_register_envs()
