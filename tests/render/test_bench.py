"""scripts/bench_render.py runs and reports the numbers scripts/bench.py will read."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

pytestmark = pytest.mark.render

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "bench_render.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("bench_render", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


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
