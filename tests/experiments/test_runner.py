import json

import numpy as np
import pytest

from lor_sim.experiments.core.runner import CheckpointError, run_units


def noisy_square(key: str) -> dict:
    """A unit whose randomness comes from its key alone."""
    rng = np.random.default_rng([7, int(key)])
    return {"value": int(key) ** 2, "noise": float(rng.random())}


class Interrupt(Exception):
    pass


def test_workers_do_not_change_results():
    keys = [str(i) for i in range(8)]
    one = run_units(keys, noisy_square, workers=1, progress=False)
    two = run_units(keys, noisy_square, workers=2, progress=False)
    assert one == two and list(one) == keys


def test_interrupted_run_resumes_to_the_same_result(tmp_path):
    keys = [str(i) for i in range(10)]
    checkpoint = tmp_path / "partial.json"
    calls = []

    def flaky(key):
        if len(calls) == 6:
            raise Interrupt
        calls.append(key)
        return noisy_square(key)

    with pytest.raises(Interrupt):
        run_units(keys, flaky, checkpoint=checkpoint, signature={"seed": 1}, progress=False)
    saved = json.loads(checkpoint.read_text())["results"]
    assert sorted(saved, key=int) == keys[:6]
    calls.clear()
    resumed = run_units(keys, flaky, checkpoint=checkpoint, signature={"seed": 1}, resume=True, progress=False)
    assert calls == keys[6:]  # only the missing units ran
    assert resumed == run_units(keys, noisy_square, progress=False)


def test_checkpoint_of_another_run_is_refused(tmp_path):
    checkpoint = tmp_path / "partial.json"
    run_units(["1"], noisy_square, checkpoint=checkpoint, signature={"seed": 1}, progress=False)
    with pytest.raises(CheckpointError, match="different run"):
        run_units(["1"], noisy_square, checkpoint=checkpoint, signature={"seed": 2}, resume=True, progress=False)
    checkpoint.write_text("{not json")
    with pytest.raises(CheckpointError, match="unreadable"):
        run_units(["1"], noisy_square, checkpoint=checkpoint, signature={"seed": 1}, resume=True, progress=False)


def test_one_checkpoint_name_beside_the_result_removed_once_it_is_safe(tmp_path):
    from lor_sim.experiments.core.runner import checkpoint_path, remove_checkpoint

    assert checkpoint_path("out/model.json").as_posix() == "out/model.json.partial.json"
    assert checkpoint_path(tmp_path / "table1") == tmp_path / "table1.partial.json"
    checkpoint = checkpoint_path(tmp_path / "result.json")
    run_units(["1", "2"], noisy_square, checkpoint=checkpoint, signature={"seed": 1}, progress=False)
    assert checkpoint.exists()
    remove_checkpoint(checkpoint)
    assert not checkpoint.exists()
    remove_checkpoint(checkpoint)  # already gone
    remove_checkpoint(None)  # a run without a checkpoint
