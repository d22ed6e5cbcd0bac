"""The physics-estimated model: JSON shape, agreement, worker-count determinism."""

from __future__ import annotations

import numpy as np
import pytest

from lor_sim.experiments.estimate_model import estimate_model


@pytest.mark.slow
def test_estimate_model_shape_agreement_and_workers():
    single = estimate_model(rollouts=1, seed=3, workers=1, progress=False)
    double = estimate_model(rollouts=1, seed=3, workers=2, progress=False)
    assert single["counts"] == double["counts"]
    counts, P = np.array(single["counts"]), np.array(single["P"])
    assert counts.shape == P.shape == (6, 16, 16)
    np.testing.assert_allclose(P[:, 1:].sum(axis=2), 1.0)
    assert single["agreement"]["pairs"] == 90
    assert single["agreement"]["mode_matches"] >= 88
    assert set(single["per_action_success"]) == {"TL", "TR", "KL", "KR", "GL", "GR"}
    assert single["rollouts"] == 1 and len(single["model_hash"]) == 64
