"""scripts/bench_render.py runs and reports the numbers scripts/bench.py will read."""

from __future__ import annotations

import json

import pytest

from tests.scripts import load_script

pytestmark = pytest.mark.render


def _load_script():
    return load_script("bench_render")


def test_bench_reports_render_and_encode_fps(tmp_path):
    bench = _load_script()
    out = tmp_path / "bench.json"
    assert bench.main(["--frames", "3", "--shadow-size", "1024", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert (result["width"], result["height"], result["camera"]) == (640, 480, "front")
    for key in ("render_fps_shadows", "render_fps_no_shadows", "encode_fps"):
        assert result[key] > 0
    assert result["shadow_size"] == 1024


def test_bench_takes_a_model_and_its_first_camera(camera_module, tiny_model):
    result = _load_script().run(tiny_model, n_frames=2)
    assert result["camera"] == "front" and result["render_fps_shadows"] > 0
