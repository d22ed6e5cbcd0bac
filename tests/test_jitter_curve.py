"""scripts/jitter_curve.py: points are estimate-model runs, cached by signature; the summary is honest."""

from __future__ import annotations

import json

import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def curve_script():
    return load_script("jitter_curve")


def _fake_estimate(calls):
    def estimate_model(*, rollouts, seed, workers, progress, world, checkpoint, resume, sample=None):
        calls.append((world.jitter, world.randomize, world.slots, sample))
        failures = int(round(1000 * world.jitter)) // 10  # one failing rollout per 10 mm
        pair = {"state": "(b, 0)", "action": "TL", "expected": "(b, 0)", "successes": rollouts - failures,
                "rollouts": rollouts, "faults": failures, "counts": {"(b, 0)": rollouts - failures}}
        trials = 90 * rollouts
        return {"agreement": {"successes": trials - failures, "trials": trials,
                              "success_rate": (trials - failures) / trials, "wilson95": [0.9, 1.0],
                              "mode_matches": 90, "pairs": 90},
                "faults": failures if rollouts % 2 else [[failures]], "per_action": {"TL": {"success_rate": 1.0}},
                "pairs": [pair] if failures else [],
                **({} if sample is None else {"sample": {"population": {"success_rate": 0.5}}})}
    return estimate_model


def test_points_are_cached_by_signature_and_the_summary_says_where_it_falls_off(curve_script, tmp_path,
                                                                                monkeypatch):
    from lor_sim.experiments.tables import model as E

    calls = []
    monkeypatch.setattr(E, "estimate_model", _fake_estimate(calls))
    curve = curve_script.jitter_curve(jitters_mm=[0, 15, 20, 30], rollouts=2, workers=1, cache=tmp_path,
                                      progress=False)
    assert len(calls) == 8 and curve["worlds"]["nominal"][3]["successes"] == 177
    again = curve_script.jitter_curve(jitters_mm=[0, 15, 20, 30], rollouts=2, workers=1, cache=tmp_path,
                                      progress=False)
    assert len(calls) == 8 and again["worlds"] == curve["worlds"]  # read back, not re-run
    curve_script.jitter_curve(jitters_mm=[0], rollouts=3, workers=1, cache=tmp_path, progress=False)
    assert len(calls) == 10  # another signature: run again
    text = "\n".join(curve_script.summary_lines(curve))
    assert "target nominal: >= 99.5 % at 20 mm: 98.89 % (NOT met)" in text
    assert "target randomized: >= 99 % at 15 mm: 99.44 % (met)" in text
    assert "nominal: below 99.5 % from 15 mm" in text
    assert curve_script.falls_off(curve["worlds"]["nominal"], 0.9) is None
    png = curve_script.plot(curve, tmp_path / "curve.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    json.dumps(curve)  # JSON-ready


def test_a_wide_table_is_its_own_curve_with_its_own_targets(curve_script, tmp_path, monkeypatch):
    from lor_sim.experiments.tables import model as E

    calls = []
    monkeypatch.setattr(E, "estimate_model", _fake_estimate(calls))
    curve_script.jitter_curve(jitters_mm=[20], rollouts=2, workers=1, cache=tmp_path, progress=False)
    wide = curve_script.jitter_curve(jitters_mm=[20], rollouts=2, workers=1, cache=tmp_path, progress=False,
                                     slots=4, sample=3)
    assert calls[-2:] == [(0.02, False, 4, 3), (0.02, True, 4, 3)], "the paper's table's points are not reused"
    assert wide["slots"] == 4 and wide["sample_per_stratum"] == 3
    assert wide["worlds"]["nominal"][0]["population_success_rate"] == 0.5, "the estimate over all the pairs"
    assert sorted(p.name for p in tmp_path.glob("*slots4_sample3.json")) == [
        "point_20mm_nominal_slots4_sample3.json", "point_20mm_randomized_slots4_sample3.json"]
    text = "\n".join(curve_script.summary_lines(wide))
    assert "target randomized: >= 99.5 % at 20 mm" in text, "both worlds are held to 99.5 % at 20 mm"
    assert curve_script.plot(wide, tmp_path / "w.png").read_bytes()[:4] == b"\x89PNG"


def test_bad_arguments_are_one_usage_error(curve_script, tmp_path, capsys):
    for argv in (["--jitters-mm", "50"], ["--jitters-mm", "-1"], ["--rollouts", "0"], ["--slots", "7"],
                 ["--slots", "3", "--sample", "0"],
                 ["--json", str(tmp_path / "no" / "c.json")]):
        with pytest.raises(SystemExit) as exit_info:
            curve_script.main(argv)
        assert exit_info.value.code == 2
        assert "error:" in capsys.readouterr().err
