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
        import lor_sim, lor_sim.mdp, lor_sim.game, lor_sim.game.env, lor_sim.lor.initial_q
        import lor_sim.lor.unknown_task, lor_sim.lor.registry, lor_sim.experiments.tables.table1, lor_sim.cli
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
    for name in ("table_physics.py", "primitives.py", "robot.py", "faults.py", "randomization.py"):
        bad = [n for n in _imports(sim / name) if n.startswith(("lor_sim.game",) + learners)]
        assert not bad, f"{name} imports {bad}"


def test_perception_reads_pixels_and_data_only():
    """lor_sim.perception imports numpy, OpenCV and the game's names only (its labels and its
    specification, the names of a game of N slots): no MuJoCo, no dm_control, no scene, no
    renderer, no learner (static check of every import line), and it works with MuJoCo unavailable."""
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "lor_sim" / "perception"
    allowed_lor_sim = ("lor_sim.perception", "lor_sim.game.labels", "lor_sim.game.spec")
    for path in folder.glob("*.py"):
        for name in _imports(path):
            if name.startswith("lor_sim"):
                assert name.startswith(allowed_lor_sim), f"{path.name} imports {name}"
            else:
                assert name.split(".")[0] not in ("mujoco", "dm_control", "imageio", "imageio_ffmpeg"), \
                    f"{path.name} imports {name}"
    result = run(
        """
        import sys
        sys.modules["mujoco"] = None
        sys.modules["dm_control"] = None
        import lor_sim, lor_sim.game.labels, lor_sim.game.spec
        before = set(sys.modules)
        import lor_sim.perception.geometry, lor_sim.perception.state, lor_sim.perception.action
        import lor_sim.perception.watch, lor_sim.perception.frames, lor_sim.perception.degrade
        import lor_sim.perception.registration, lor_sim.perception.debug
        bad = [m for m in set(sys.modules) - before if m.startswith("lor_sim") and not m.startswith("lor_sim.perception")]
        assert not bad, bad
        print("ok")
        """
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "ok" in result.stdout


def test_sim_calibration_and_appearance_know_no_learner():
    from pathlib import Path

    sim = Path(__file__).resolve().parents[1] / "lor_sim" / "sim"
    for name in ("calibration.py", "appearance.py"):
        bad = [n for n in _imports(sim / name) if n.startswith(("lor_sim.game", "lor_sim.lor", "lor_sim.experiments",
                                                               "lor_sim.mdp", "lor_sim.render"))]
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


def test_optional_extras_are_imported_only_when_used():
    """Ray and Minari are extras: the runner, the executors, the Minari export and the CLI
    import with both unavailable, and the local executor runs."""
    result = run(
        """
        import sys
        sys.modules["ray"] = None
        sys.modules["minari"] = None
        import lor_sim.cli, lor_sim.experiments.core.runner, lor_sim.experiments.core.executors
        import lor_sim.experiments.commands.minari, lor_sim.experiments.tables.model
        from lor_sim.experiments.core.runner import run_units
        assert run_units(["1", "2"], str, progress=False) == {"1": "1", "2": "2"}
        print("ok")
        """
    )
    assert result.returncode == 0, result.stderr
    assert "ok" in result.stdout


def test_executors_know_no_experiment():
    """The executors run units; they import no game, learner, scene or experiment."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "lor_sim" / "experiments" / "core" / "executors.py"
    bad = [n for n in _imports(path) if n.startswith("lor_sim.") and n != "lor_sim"]
    assert not bad, f"executors.py imports {bad}"


def test_compare_and_the_table3_sweep_need_no_mujoco_in_the_symbolic_world():
    """Table 4 and the sweep compose the numpy layers; only the robot and the video need MuJoCo."""
    result = run(
        """
        import sys
        sys.modules["mujoco"] = None
        sys.modules["dm_control"] = None
        import lor_sim.lor.policy_file, lor_sim.experiments.tables.table3_sweep, lor_sim.experiments.reports.table3_sweep
        from lor_sim.experiments.commands.compare import compare
        data = compare(experts=["optimal-right-first"], methods=["4.2.1"], seeds=1, held_out=2, workers=1,
                       progress=False)
        assert data["rows"][1]["method"] == "4.2.1"
        print("ok")
        """
    )
    assert result.returncode == 0, result.stderr
    assert "ok" in result.stdout


def test_the_lor_layer_knows_no_experiment_and_no_physics():
    from pathlib import Path

    lor = Path(__file__).resolve().parents[1] / "lor_sim" / "lor"
    for path in lor.glob("*.py"):
        bad = [n for n in _imports(path) if n.startswith(("lor_sim.experiments", "lor_sim.sim", "lor_sim.render",
                                                         "mujoco", "dm_control"))]
        assert not bad, f"{path.name} imports {bad}"
