"""Executors are interchangeable: Ray gives the local run's results bit for bit, with the
same checkpoints, resume and progress bar; a missing extra or an unreachable cluster is
one clean error before any work.

The Ray tests start their own local Ray instance (and one small cluster joined by
address); they skip where Ray is not installed (``pip install -e ".[ray]"``).
"""

from __future__ import annotations

import json
import socket
import sys
from pathlib import Path

import numpy as np
import pytest

from lor_sim.cli import main
from lor_sim.experiments.core import executors
from lor_sim.experiments.core.executors import ExecutorError
from lor_sim.experiments.core.runner import run_units

try:
    import ray
    import ray.cloudpickle
except ImportError:
    ray = None
else:  # ship this module's units by value: Ray's workers need not import the tests
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])

needs_ray = pytest.mark.skipif(ray is None, reason='Ray is the "ray" extra: pip install -e ".[ray]"')


def noisy_square(key: str) -> dict:
    """A unit whose randomness comes from its key alone."""
    rng = np.random.default_rng([11, int(key)])
    return {"value": int(key) ** 2, "noise": float(rng.random())}


def marked_unit(folder: str, fail_on: str | None, key: str) -> dict:
    """``noisy_square`` that leaves a marker file per call (seen across processes) and
    raises on ``fail_on``, as an interrupted run would stop."""
    if key == fail_on:
        raise RuntimeError(f"unit {key} interrupted")
    (Path(folder) / f"ran-{key}").touch()
    return noisy_square(key)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# ---------------------------------------------------------------- without Ray


def test_unknown_executor_and_stray_address_are_refused():
    with pytest.raises(ExecutorError, match="unknown executor 'dask'"):
        run_units(["1"], noisy_square, executor="dask", progress=False)
    with pytest.raises(ExecutorError, match="needs executor 'ray'"):
        run_units(["1"], noisy_square, ray_address="auto", progress=False)


def test_missing_ray_says_what_to_install(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now fails
    with pytest.raises(ExecutorError, match=r'pip install -e "\.\[ray\]"'):
        run_units(["1", "2"], noisy_square, executor="ray", progress=False, checkpoint=tmp_path / "c.json")
    assert not list(tmp_path.iterdir())
    out = tmp_path / "model.json"
    assert main(["estimate-model", "--rollouts", "1", "--executor", "ray", "--json", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and '".[ray]"' in err[0]
    assert not list(tmp_path.iterdir())


@needs_ray
def test_unreachable_cluster_is_one_error_and_nothing_written(tmp_path, capsys):
    out_dir = tmp_path / "physics"
    address = f"127.0.0.1:{free_port()}"  # nothing listens there
    for argv in (["estimate-model", "--rollouts", "1", "--json", str(tmp_path / "m.json")],
                 ["reproduce", "table1", "--world", "physics", "--out", str(out_dir), "--json", str(tmp_path / "t.json"),
                  "--model", str(tmp_path / "model.json")]):
        assert main(argv + ["--executor", "ray", "--ray-address", address]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: no Ray cluster reachable at {address}"), err
    assert not list(tmp_path.iterdir())
    assert not ray.is_initialized()


# ------------------------------------------------------------------ with Ray


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray instance of 2 CPUs, started as ``executor="ray"`` starts one."""
    if ray is None:
        pytest.skip('Ray is the "ray" extra: pip install -e ".[ray]"')
    if ray.is_initialized():
        ray.shutdown()
    executors.ray_connect(None, 2)
    yield ray
    ray.shutdown()


@needs_ray
def test_ray_units_equal_local_units_in_key_order(local_ray, capsys):
    keys = [str(i) for i in range(12)]
    local = run_units(keys, noisy_square, workers=1, progress=False)
    remote = run_units(keys, noisy_square, workers=2, executor="ray", progress=True, description="squares")
    assert remote == local and list(remote) == keys
    err = capsys.readouterr().err  # the same progress bar as a local run
    assert "squares: 100%" in err and "12/12" in err


def unit_process(key: str) -> int:
    import os

    return os.getpid()


@needs_ray
def test_ray_units_run_in_ray_worker_processes(local_ray):
    """A silent fallback to local work would run the units here, or in a process pool of our
    own: each unit reports its process, which must be a live Ray worker (Ray titles its
    workers ``ray::<task>``, ``ray::IDLE`` between tasks), never this process."""
    import os

    pids = set(run_units([str(i) for i in range(6)], unit_process, workers=2, executor="ray",
                         progress=False).values())
    assert os.getpid() not in pids
    for pid in pids:
        title = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
        assert title.startswith("ray::"), title.strip()


@needs_ray
def test_ray_checkpoint_and_resume_give_the_uninterrupted_result(local_ray, tmp_path):
    keys = [str(i) for i in range(10)]
    checkpoint, marks = tmp_path / "partial.json", tmp_path / "marks"
    marks.mkdir()
    with pytest.raises(RuntimeError, match="unit 7 interrupted"):
        run_units(keys, _partial(marked_unit, str(marks), "7"), executor="ray", workers=2,
                  checkpoint=checkpoint, signature={"seed": 11}, progress=False)
    saved = json.loads(checkpoint.read_text())["results"]
    assert "7" not in saved and saved  # what finished before the failure is kept
    for path in marks.iterdir():
        path.unlink()
    resumed = run_units(keys, _partial(marked_unit, str(marks), None), executor="ray", workers=2,
                        checkpoint=checkpoint, signature={"seed": 11}, resume=True, progress=False)
    ran = sorted(p.name[4:] for p in marks.iterdir())
    assert ran == sorted(set(keys) - set(saved), key=int)  # only the missing units ran again
    assert resumed == run_units(keys, noisy_square, progress=False)


def _partial(function, *args):
    from functools import partial

    return partial(function, *args)


@needs_ray
def test_estimate_model_on_ray_is_bit_for_bit_the_local_json(local_ray, tmp_path):
    from lor_sim.experiments.tables.model import estimate_model

    local = estimate_model(rollouts=1, seed=3, workers=1, progress=False)
    remote = estimate_model(rollouts=1, seed=3, workers=2, progress=False, executor="ray")
    assert json.dumps(remote, sort_keys=True) == json.dumps(local, sort_keys=True)


@needs_ray
def test_a_physics_table_stage_on_ray_is_bit_for_bit_the_local_one(local_ray, tmp_path):
    from lor_sim.experiments.tables import physics as T

    def settings(name, **executor):
        return T.PhysicsSettings(seeds=20, physics_seeds=2, steps=20, demo_steps=30, table_demo_steps=40,
                                 robot_games=2, rollouts=1, workers=2, out_dir=tmp_path / name, progress=False,
                                 **executor)

    local = T.record_demonstrations(settings("local"))
    remote = T.record_demonstrations(settings("ray", executor="ray"))
    assert json.dumps(remote, sort_keys=True) == json.dumps(local, sort_keys=True)
    assert sorted(local) == sorted(["pool/optimal/0", "pool/optimal/1", "pool/suboptimal/0", "pool/suboptimal/1",
                                    "table/optimal", "table/suboptimal"])


@needs_ray
def test_the_scaling_experiment_on_ray_is_bit_for_bit_the_local_one(local_ray):
    from lor_sim.experiments.tables.scaling import scaling

    settings = dict(slots=(1, 2), seeds=10, runs=1, progress=False)
    local = scaling(workers=1, **settings)
    remote = scaling(workers=2, executor="ray", **settings)
    assert json.dumps(remote["sizes"], sort_keys=True) == json.dumps(local["sizes"], sort_keys=True)


@needs_ray
def test_joining_a_running_cluster_by_address(tmp_path):
    """``ray_address=HOST:PORT`` joins a cluster someone else started (here Ray's own
    test cluster, on this machine), and the results are the local ones."""
    from ray.cluster_utils import Cluster

    if ray.is_initialized():
        ray.shutdown()
    cluster = Cluster(initialize_head=True, connect=False,
                      head_node_args={"num_cpus": 2, "object_store_memory": executors.LOCAL_OBJECT_STORE_BYTES,
                                      "include_dashboard": False})
    try:
        keys = [str(i) for i in range(6)]
        remote = run_units(keys, noisy_square, executor="ray", ray_address=cluster.address, progress=False)
        assert ray.is_initialized() and ray.cluster_resources().get("CPU") == 2
        assert remote == run_units(keys, noisy_square, progress=False)
    finally:
        ray.shutdown()
        cluster.shutdown()
