"""Bad input everywhere it enters, and interrupted runs that lose nothing.

Every bad input through the CLI must give one line beginning ``error:`` on stderr,
exit status 2, no traceback and no output file (whole or partial).  Demonstration
files are covered by the property test of ``tests/test_malformed_inputs.py``; this
module covers trajectory files (``replay``, property-based), policy files
(``render --policy``), model files (``estimate-model --json`` output), CLI
arguments, actions passed to the envs, and ``estimate-model --resume``.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lor_sim.cli import main
from lor_sim.game.labels import ACTIONS, STATES


def fails_cleanly(capsys, argv, folder: Path, before: set[str]) -> str:
    """Run the CLI; assert exit 2, one ``error:`` line, no traceback, no new file. Returns the line."""
    code = main(argv)
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert code == 2, (argv, captured.err)
    assert lines and lines[-1].startswith("error:") and len([l for l in lines if l.startswith("error:")]) == 1
    assert {p.name for p in folder.iterdir()} == before, "a file was created or half-written"
    return lines[-1]


# ------------------------------------------------------------------ trajectory files


@functools.lru_cache(maxsize=1)
def valid_trajectory() -> dict[str, np.ndarray]:
    """The arrays of a short real recording (three primitives of the optimal expert)."""
    from lor_sim.experiments.episodes.play import TrajectoryRecorder, play
    from lor_sim.lor.experts import expert_policy
    from lor_sim.sim import RecyclingScene

    scene = RecyclingScene(seed=np.random.SeedSequence([4, 0]))
    with TrajectoryRecorder(scene, 4, "optimal") as recorder:
        play(scene, expert_policy("optimal"), np.random.default_rng([4, 1]), steps=3, observers=(recorder,))
    return recorder.recording.arrays()


FIELDS = sorted([
    "format", "version", "model_sha256", "mujoco_version", "control_dt", "physics_steps_per_control",
    "seed", "expert", "phase", "observations", "actions", "rewards", "jumps", "primitive_start",
    "primitive_end", "primitive_state", "primitive_next_state", "primitive_action", "primitive_game",
    "variation_start", "variation_mass", "variation_friction", "variation_size", "variation_actuator_gain",
])
JUNK_ARRAYS = st.one_of(
    st.sampled_from([np.array("lor-trajectory"), np.array("x"), np.array(2), np.array(-1), np.array(np.nan),
                     np.array(np.inf), np.array([1, 2, 3]), np.zeros((0,)), np.zeros((2, 2)),
                     np.array([np.nan, 1.0]), np.array([True, False]), np.array([99, -7]),
                     np.array([[1.5]]), np.array([None], dtype=object)]),
    st.lists(st.integers(-3, 3000), min_size=0, max_size=4).map(lambda v: np.array(v, dtype=np.int64)),
)


@st.composite
def malformed_trajectories(draw) -> tuple[dict[str, np.ndarray] | None, bytes | None]:
    arrays = {k: v.copy() for k, v in valid_trajectory().items()}
    for _ in range(draw(st.integers(1, 3))):
        how = draw(st.sampled_from(["drop", "junk", "perturb", "shift", "bytes"]))
        name = draw(st.sampled_from(FIELDS))
        if how == "drop":
            arrays.pop(name, None)
        elif how == "junk":
            arrays[name] = draw(JUNK_ARRAYS)
        elif how == "perturb" and name in arrays and np.issubdtype(arrays[name].dtype, np.number) and arrays[name].size:
            scale = draw(st.sampled_from([1e-3, 0.5, 10.0, 1e6, -1.0]))
            arrays[name] = (arrays[name] * (1 + scale)).astype(arrays[name].dtype)
        elif how == "shift" and name in arrays and np.issubdtype(arrays[name].dtype, np.integer) and arrays[name].size:
            arrays[name] = arrays[name] + draw(st.integers(-5, 5))
        elif how == "bytes":
            return None, draw(st.sampled_from([b"", b"PK\x03\x04", b"{}", b"\x00" * 64, b"not a zip"]))
    return arrays, None


def _write_npz(path: Path, arrays, raw: bytes | None, cut: int | None) -> None:
    if raw is not None:
        path.write_bytes(raw)
        return
    with open(path, "wb") as handle:
        np.savez_compressed(handle, **arrays)
    if cut is not None:
        data = path.read_bytes()
        path.write_bytes(data[: int(cut * len(data))])


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=malformed_trajectories(), cut=st.one_of(st.none(), st.floats(0, 0.99)))
def test_malformed_trajectories_fail_cleanly(tmp_path_factory, capsys, case, cut):
    arrays, raw = case
    folder = tmp_path_factory.mktemp("trajectory")
    path = folder / "episode.npz"
    _write_npz(path, arrays, raw, cut)
    code = main(["replay", str(path)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    assert sorted(p.name for p in folder.iterdir()) == ["episode.npz"]
    if code != 0:  # a mutation may leave a file that still replays (e.g. a perturbed seed)
        assert code == 2
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error:") and str(path) in lines[0]


@pytest.mark.parametrize("field, value, message", [
    ("format", np.array("lor-demonstration"), "field 'format'"),
    ("version", np.array(7), "field 'version'"),
    ("observations", None, "missing field 'observations'"),
    ("rewards", np.array([np.nan]), "field 'rewards'"),
    ("primitive_action", np.array([0, 9, 1]), "field 'primitive_action' = 9"),
    ("jumps", np.array([5, 3]), "field 'jumps'"),
    ("variation_start", np.array([3]), "field 'variation_start'"),
    ("variation_mass", np.array([[1.0, -1.0, 1.0, 1.0, 1.0, 1.0]]), "field 'variation_mass'"),
    ("variation_size", None, "missing field 'variation_size'"),
    ("variation_actuator_gain", np.array([[1.0, 1.0]]), "variation at step 0"),
])
def test_trajectory_errors_name_the_file_and_field_and_write_no_video(tmp_path, capsys, field, value, message):
    arrays = dict(valid_trajectory())
    if value is None:
        arrays.pop(field)
    else:
        arrays[field] = value
    path = tmp_path / "episode.npz"
    _write_npz(path, arrays, None, None)
    line = fails_cleanly(capsys, ["replay", str(path), "--out", str(tmp_path / "replay.mp4")],
                         tmp_path, {"episode.npz"})
    assert str(path) in line and message in line


def test_states_that_make_the_physics_diverge_fail_cleanly(tmp_path, capsys):
    arrays = dict(valid_trajectory())
    arrays["observations"] = arrays["observations"] * 1e6
    arrays["jumps"] = np.zeros(0, dtype=np.int64)
    path = tmp_path / "episode.npz"
    _write_npz(path, arrays, None, None)
    line = fails_cleanly(capsys, ["replay", str(path), "--out", str(tmp_path / "replay.mp4")],
                         tmp_path, {"episode.npz"})
    assert str(path) in line and "primitive 0, step" in line and "diverge" in line


def test_a_file_that_is_not_an_npz_says_so(tmp_path, capsys):
    path = tmp_path / "demo.npz"
    path.write_text('{"format": "lor-demonstration"}')
    line = fails_cleanly(capsys, ["replay", str(path)], tmp_path, {"demo.npz"})
    assert str(path) in line and "not a .npz" in line and "pickle" not in line


def test_a_valid_trajectory_replays(tmp_path, capsys):
    path = tmp_path / "episode.npz"
    _write_npz(path, valid_trajectory(), None, None)
    assert main(["replay", str(path)]) == 0
    assert "every discrete state reproduced" in capsys.readouterr().out


def test_a_version_1_trajectory_without_variations_still_replays(tmp_path, capsys):
    arrays = {k: v for k, v in valid_trajectory().items() if not k.startswith("variation_")}
    arrays["version"] = np.array(1)
    path = tmp_path / "episode.npz"
    _write_npz(path, arrays, None, None)
    assert main(["replay", str(path)]) == 0, capsys.readouterr().err


# ------------------------------------------------------------------ policy files


def _full_policy(**change) -> dict:
    policy = {label: "TL" for label in STATES}
    policy.update(change)
    return {"policy": policy}


POLICY_CASES = {
    "not-json": ('{"policy": {"(0, 0)": "TL"', "invalid JSON"),
    "not-utf8": (b"\xff\xfe\x00{", "not a JSON file"),
    "top-level-list": ("[1, 2]", "'policy' field"),
    "no-policy-field": ('{"steps": []}', "'policy' field"),
    "policy-not-object": ('{"policy": ["TL"]}', "'policy' field"),
    "missing-state": (json.dumps({"policy": {"(0, 0)": "TL"}}), "no action for state (0, B)"),
    "unknown-action": (json.dumps(_full_policy(**{"(c, b)": "JUMP"})), "'(c, b)': unknown action 'JUMP'"),
    "action-not-string": (json.dumps(_full_policy(**{"(c, b)": 4})), "unknown action 4"),
    "unknown-state": (json.dumps(_full_policy(**{"(q, b)": "TL"})), "unknown state label '(q, b)'"),
    "nan": ('{"policy": NaN}', "NaN is not valid JSON"),
}


@pytest.mark.parametrize("case", sorted(POLICY_CASES))
def test_malformed_policy_files_fail_cleanly(tmp_path, capsys, case):
    text, message = POLICY_CASES[case]
    path = tmp_path / "policy.json"
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    line = fails_cleanly(capsys, ["render", "--policy", str(path), "--out", str(tmp_path / "out.mp4")],
                         tmp_path, {"policy.json"})
    assert str(path) in line and message in line


def test_missing_policy_file_and_folder_as_policy(tmp_path, capsys):
    line = fails_cleanly(capsys, ["render", "--policy", str(tmp_path / "nope.json"), "--out",
                                  str(tmp_path / "out.mp4")], tmp_path, set())
    assert "nope.json: no such file" in line
    fails_cleanly(capsys, ["render", "--policy", str(tmp_path), "--out", str(tmp_path / "out.mp4")],
                  tmp_path, set())


# ------------------------------------------------------------------ model files


def _valid_model() -> dict:
    from lor_sim.game.rules import transition_matrix

    P = transition_matrix()
    return {"rollouts": 1, "seed": 0, "P": P.tolist(), "counts": (P > 0).astype(int).tolist(),
            "model_hash": "0" * 64}


def _model_with(path: list, value) -> dict:
    data = _valid_model()
    if len(path) == 1:
        if value is KeyError:
            data.pop(path[0])
        else:
            data[path[0]] = value
    else:
        data[path[0]][path[1]][path[2]][path[3]] = value
    return data


MODEL_CASES = {
    "truncated": ('{"rollouts": 1, "P": [[', "invalid JSON"),
    "top-level-list": ("[]", "JSON object"),
    "missing-P": (_model_with(["P"], KeyError), "missing field 'P'"),
    "rollouts-zero": (_model_with(["rollouts"], 0), "field 'rollouts'"),
    "seed-string": (_model_with(["seed"], "0"), "field 'seed'"),
    "P-wrong-shape": (_model_with(["P"], [[0.5, 0.5]]), "field 'P' has shape (1, 2)"),
    "P-ragged": (_model_with(["P"], [[[1.0], [0.5, 0.5]]]), "field 'P' must be nested lists"),
    "P-strings": (_model_with(["P", 0, 1, 0], "x"), "field 'P' must be nested lists"),
    "P-negative": (_model_with(["P", 2, 3, 5], -0.5), "field 'P' [KL][(0, b)][(B, B)]"),
    "P-nan-text": (json.dumps(_valid_model()).replace("0.0", "NaN", 1), "NaN is not valid JSON"),
    "P-row-sum": (_model_with(["P", 4, 10, 0], 0.5), "row [GL][(c, c)] sums to"),
    "counts-fraction": (_model_with(["counts", 0, 1, 1], 0.5), "field 'counts' [TL][(0, B)][(0, B)]"),
}


@pytest.mark.parametrize("case", sorted(MODEL_CASES))
def test_malformed_model_files_name_the_file_and_field(tmp_path, case):
    from lor_sim.experiments.tables.model import ModelFileError, load_model_file

    text, message = MODEL_CASES[case]
    path = tmp_path / "model.json"
    path.write_text(text if isinstance(text, str) else json.dumps(text))
    with pytest.raises(ModelFileError) as info:
        load_model_file(path)
    assert str(info.value).startswith(f"{path}: ") and message in str(info.value)


def test_a_valid_model_file_loads(tmp_path):
    from lor_sim.experiments.tables.model import load_model_file
    from lor_sim.game.rules import transition_matrix

    path = tmp_path / "model.json"
    path.write_text(json.dumps(_valid_model()))
    P, data = load_model_file(path)
    np.testing.assert_array_equal(P, transition_matrix())
    with pytest.raises(ValueError, match="no such file"):
        load_model_file(tmp_path / "missing.json")


# ------------------------------------------------------------------ CLI arguments


@pytest.fixture
def demo_file(tmp_path):
    from lor_sim.lor.demonstration import save_demonstration
    from lor_sim.lor.experts import record_demonstration

    path = tmp_path / "demo.json"
    save_demonstration(record_demonstration("optimal", "transition-rewards", seed=1, steps=30), path)
    return path


BAD_ARGUMENTS = {
    "unknown-method": (["learn", "--method", "4.9", "--demo", "{demo}", "--json", "{out}"], "unknown method '4.9'"),
    "unknown-command": (["teach"], "invalid choice"),
    "negative-seed": (["learn", "--method", "4.1.1", "--demo", "{demo}", "--seed", "-1", "--json", "{out}"],
                      "--seed: expected a non-negative integer, got -1"),
    "zero-steps": (["learn", "--method", "4.1.1", "--demo", "{demo}", "--steps", "0"], "--steps"),
    "word-steps": (["learn", "--method", "4.1.1", "--demo", "{demo}", "--steps", "many"], "--steps"),
    "zero-chain-steps": (["learn", "--method", "4.2.2", "--demo", "{demo}", "--chain-steps", "0"], "--chain-steps"),
    "alpha-zero": (["learn", "--method", "4.2.2", "--demo", "{demo}", "--alpha", "0"], "--alpha"),
    "alpha-negative": (["learn", "--method", "4.2.2", "--demo", "{demo}", "--alpha", "-2"], "--alpha"),
    "alpha-nan": (["learn", "--method", "4.2.2", "--demo", "{demo}", "--alpha", "nan"], "--alpha"),
    "alpha-inf": (["learn", "--method", "4.2.2", "--demo", "{demo}", "--alpha", "inf"], "--alpha"),
    "alphas-zero": (["sweep-alpha", "--demo", "{demo}", "--alphas", "1", "0", "--json", "{out}"], "--alphas"),
    "needs-demo": (["learn", "--method", "4.1.3", "--json", "{out}"], "needs --demo"),
    "seeds-zero": (["reproduce", "table1", "--seeds", "0", "--json", "{out}"], "--seeds"),
    "seeds-negative": (["reproduce", "table1", "--seeds", "-5", "--json", "{out}"], "--seeds"),
    "rollouts-zero": (["estimate-model", "--rollouts", "0", "--json", "{out}"], "--rollouts"),
    "workers-zero": (["estimate-model", "--workers", "0", "--json", "{out}"], "--workers"),
    "games-zero": (["demo", "--games", "0", "--out", "{folder}/renders"], "--games"),
    "record-steps-negative": (["record-demo", "--steps", "-3", "--out", "{out}"], "--steps"),
    "probability": (["record-demo", "--suboptimal-prob", "1.5", "--out", "{out}"], "--suboptimal-prob"),
    "gamma-one": (["model", "--gamma", "1", "--json", "{out}"], "--gamma"),
    "gamma-nan": (["model", "--gamma", "nan", "--json", "{out}"], "--gamma"),
    "resume-without-checkpoint": (["estimate-model", "--resume", "--rollouts", "1"], "--resume needs"),
    "missing-folder-model": (["model", "--json", "{folder}/nowhere/m.json"], "does not exist"),
    "missing-folder-learn": (["learn", "--method", "4.1.1", "--demo", "{demo}", "--json", "{folder}/no/o.json"],
                             "does not exist"),
    "missing-folder-record": (["record-demo", "--out", "{folder}/no/d.json"], "does not exist"),
    "missing-folder-table": (["reproduce", "table2", "--json", "{folder}/no/t.json"], "does not exist"),
    "missing-folder-estimate": (["estimate-model", "--rollouts", "1", "--json", "{folder}/no/m.json"],
                                "does not exist"),
    "missing-folder-render": (["render", "--policy", "{demo}", "--out", "{folder}/no/v.mp4"], "does not exist"),
    "out-is-a-folder": (["model", "--json", "{folder}"], "is a folder"),
    "missing-demo": (["learn", "--method", "4.1.1", "--demo", "{folder}/none.json"], "no such file"),
}


@pytest.mark.parametrize("case", sorted(BAD_ARGUMENTS))
def test_bad_arguments_fail_cleanly(tmp_path, capsys, demo_file, case):
    argv, message = BAD_ARGUMENTS[case]
    argv = [a.format(demo=demo_file, out=tmp_path / "out.json", folder=tmp_path) for a in argv]
    line = fails_cleanly(capsys, argv, tmp_path, {"demo.json"})
    assert message in line


def test_output_in_a_read_only_folder(tmp_path, capsys, demo_file, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    argv = ["learn", "--method", "4.1.1", "--demo", str(demo_file), "--json", str(locked / "out.json")]
    if os.geteuid() == 0:
        # root may write into a 0555 folder, and os.access says so: emulate an ordinary user's view
        import lor_sim.io

        real_access = os.access
        monkeypatch.setattr(lor_sim.io.os, "access",
                            lambda p, mode: False if Path(p) == locked else real_access(p, mode))
    try:
        line = fails_cleanly(capsys, argv, tmp_path, {"demo.json", "locked"})
        assert "is not writable" in line and list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)


# ------------------------------------------------------------------ env actions


def _envs():
    from lor_sim.game.env import RecyclingEnv
    from lor_sim.sim.env import RecyclingPhysicsEnv

    return {"symbolic": RecyclingEnv, "physics": RecyclingPhysicsEnv}


BAD_ACTIONS = [(-1, ValueError), (6, ValueError), (10**9, ValueError), (np.int64(7), ValueError),
               (1.0, TypeError), (np.float32(2), TypeError), ("GL", TypeError), (None, TypeError),
               (True, TypeError), (np.array([1, 2]), TypeError), ([0], TypeError)]


@pytest.fixture(scope="module", params=["symbolic", "physics"])
def any_env(request):
    env = _envs()[request.param]()
    env.reset(seed=5)
    yield env
    env.close()


@pytest.mark.parametrize("action, error", BAD_ACTIONS, ids=[repr(a) for a, _ in BAD_ACTIONS])
def test_envs_refuse_bad_actions_and_stay_usable(any_env, action, error):
    before = any_env.step(0)[4]["label"]
    with pytest.raises(error) as info:
        any_env.step(action)
    message = str(info.value)
    assert "0..5" in message and all(name in message for name in ACTIONS)
    observation, reward, *_ = any_env.step(np.int64(1))  # a refused action changed nothing
    assert any_env.observation_space.contains(observation) and before in STATES


def test_envs_take_numpy_and_zero_d_integer_actions(any_env):
    for action in (np.int32(3), np.array(2), 4):
        observation, reward, terminated, truncated, info = any_env.step(action)
        assert info["label"] == STATES[observation] and not terminated


# ------------------------------------------------------------------ estimate-model --resume


class Interrupted(KeyboardInterrupt):
    pass


def test_interrupted_estimate_model_resumes_to_the_same_json(tmp_path, capsys, monkeypatch):
    import lor_sim.experiments.tables.model as E

    base = ["estimate-model", "--rollouts", "1", "--seed", "5", "--no-progress"]
    whole = tmp_path / "whole.json"
    assert main(base + ["--json", str(whole)]) == 0
    assert not (tmp_path / "whole.json.partial.json").exists()  # removed once the result is safe

    out = tmp_path / "model.json"
    partial = tmp_path / "model.json.partial.json"
    real, calls = E._rollout_batch, []

    def interrupted_after_40(*args):
        if len(calls) == 40:
            raise Interrupted
        calls.append(args)
        return real(*args)

    monkeypatch.setattr(E, "_rollout_batch", interrupted_after_40)
    assert main(base + ["--json", str(out)]) == 130  # Ctrl-C: "error: interrupted"
    assert not out.exists() and len(json.loads(partial.read_text())["results"]) == 40
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]

    assert main(base + ["--seed", "6", "--json", str(out), "--resume"]) == 2  # another run's checkpoint
    assert "different run" in capsys.readouterr().err

    calls.clear()
    monkeypatch.setattr(E, "_rollout_batch", lambda *args: calls.append(args) or real(*args))
    assert main(base + ["--json", str(out), "--resume"]) == 0
    assert len(calls) == 96 - 40  # only the missing pairs were played
    assert json.loads(out.read_text()) == json.loads(whole.read_text())
    assert not partial.exists()


def test_a_tampered_checkpoint_is_refused(tmp_path, capsys):
    from lor_sim.experiments.tables.model import checkpoint_signature
    from lor_sim.experiments.core.runner import save_checkpoint

    partial = tmp_path / "model.json.partial.json"
    save_checkpoint(partial, checkpoint_signature(1, 0), {"0,0": [3, 4]})
    line = fails_cleanly(capsys, ["estimate-model", "--rollouts", "1", "--json", str(tmp_path / "model.json"),
                                  "--resume", "--no-progress"], tmp_path, {"model.json.partial.json"})
    assert "unit '0,0'" in line and "delete it" in line


@pytest.mark.slow
def test_estimate_model_killed_hard_resumes_to_the_same_json(tmp_path):
    """SIGKILL mid-run (no clean-up at all), then --resume: the same JSON as one whole run."""
    import signal
    import subprocess
    import sys
    import time

    base = [sys.executable, "-m", "lor_sim.cli", "estimate-model", "--rollouts", "1", "--seed", "2",
            "--no-progress"]
    whole, out = tmp_path / "whole.json", tmp_path / "model.json"
    partial = tmp_path / "model.json.partial.json"
    subprocess.run(base + ["--json", str(whole)], check=True, capture_output=True)
    process = subprocess.Popen(base + ["--json", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            if len(json.loads(partial.read_text())["results"]) >= 30:
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not out.exists()
    done = len(json.loads(partial.read_text())["results"])
    assert 30 <= done < 96
    subprocess.run(base + ["--json", str(out), "--resume"], check=True, capture_output=True)
    assert json.loads(out.read_text()) == json.loads(whole.read_text())
