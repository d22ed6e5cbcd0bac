"""scripts/registration_check.py: the camera fit measured against the moved camera's true pose."""

from __future__ import annotations

import json

import pytest

from tests.scripts import load_script

pytestmark = pytest.mark.render


def _script():
    return load_script("registration_check")


def test_bumped_cameras_are_found_again_within_a_few_pixels(tmp_path, capsys):
    out = tmp_path / "check.json"
    assert _script().main(["--draws", "2", "--seed", "5", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["summary"]["corrected"] == 2 and len(report["draws"]) == 2
    for draw in report["draws"]:
        assert draw["corrected"] and draw["registered_px"] < 3.0, draw
        assert draw["registered_px"] < draw["nominal_px"], draw
    assert "2/2 corrected" in capsys.readouterr().out
    again = tmp_path / "again.json"
    _script().main(["--draws", "2", "--seed", "5", "--json", str(again)])
    assert json.loads(again.read_text()) == report  # seeded: the same draws, the same fits


def test_no_draws_is_a_usage_error():
    with pytest.raises(SystemExit) as exit_info:
        _script().main(["--draws", "0"])
    assert exit_info.value.code == 2
