"""The MDP and game layers import without MuJoCo; the physics scene imports no learners."""

import subprocess
import sys
import textwrap


def run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120)


def test_math_and_game_layers_work_with_mujoco_unavailable():
    result = run(
        """
        import sys
        sys.modules["mujoco"] = None        # any import of mujoco now fails
        sys.modules["dm_control"] = None
        import lor_sim, lor_sim.mdp, lor_sim.game, lor_sim.game.env, lor_sim.lor.known_task
        import lor_sim.lor.unknown_task, lor_sim.lor.taxonomy, lor_sim.experiments.known_task, lor_sim.cli
        from lor_sim import value_iteration
        from lor_sim.game import transition_matrix, reward_vector
        V, Q = value_iteration(transition_matrix(), reward_vector(), 0.9)
        assert Q.shape == (16, 6)
        print("ok")
        """
    )
    assert result.returncode == 0, result.stderr
    assert "ok" in result.stdout


def test_mdp_layer_imports_nothing_of_the_game():
    result = run(
        """
        import sys
        import lor_sim.mdp.solvers, lor_sim.mdp.qlearning, lor_sim.mdp.estimation
        try:
            import lor_sim.mdp.birl
        except ImportError:
            pass
        bad = [m for m in sys.modules if m.startswith(("lor_sim.game", "lor_sim.sim", "lor_sim.lor", "mujoco"))]
        print(bad)
        assert not bad, bad
        """
    )
    assert result.returncode == 0, result.stdout + result.stderr


def _imports(path):
    import ast

    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_physics_scene_knows_no_learners_and_no_game():
    """Static check of the import lines: the scene modules name bodies and motions only;
    the grounding and the env may use the game's names, never a learner."""
    from pathlib import Path

    sim = Path(__file__).resolve().parents[1] / "lor_sim" / "sim"
    learners = ("lor_sim.lor", "lor_sim.experiments", "lor_sim.mdp")
    for path in sim.glob("*.py"):
        bad = [n for n in _imports(path) if n.startswith(learners)]
        assert not bad, f"{path.name} imports {bad}"
    for name in ("world.py", "primitives.py", "robot.py", "faults.py", "randomization.py"):
        bad = [n for n in _imports(sim / name) if n.startswith(("lor_sim.game",) + learners)]
        assert not bad, f"{name} imports {bad}"


def test_physics_scene_never_consults_the_games_outcome_rules():
    """No module of ``lor_sim.sim`` imports (or reaches through a module) the game's ``outcome``
    or ``transition_matrix``: what an action does on the robot is what the physics does."""
    import ast
    from pathlib import Path

    forbidden = {"outcome", "transition_matrix"}
    sim = Path(__file__).resolve().parents[1] / "lor_sim" / "sim"
    for path in sorted(sim.glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("lor_sim"):
                bad = forbidden & {alias.name for alias in node.names}
                assert not bad, f"{path.name} imports {sorted(bad)} from {node.module}"
            if isinstance(node, ast.Import):
                bad = [a.name for a in node.names if a.name.startswith("lor_sim.game.rules")]
                assert not bad, f"{path.name} imports the game's rules module {bad}"
            if isinstance(node, ast.Attribute) and node.attr in forbidden:
                raise AssertionError(f"{path.name} line {node.lineno} reaches {node.attr}")
