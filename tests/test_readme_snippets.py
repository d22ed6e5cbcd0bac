"""The README's Python snippets run as written, each saved as a file of its own and run as a script
(no ``if __name__ == "__main__":`` guard), one after another in one empty folder."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
NEEDS = {"StudioClient(": "a running studio (`lor-sim studio`), which its own browser tests drive",
         "minari.load_dataset(": 'the dataset `lor-sim export-minari` makes and the "minari" extra; the Minari '
                                 "tests load an exported dataset"}
"""Snippets that need what a test cannot start for them here, and why they are not run."""
SLOW = ("lor_sim.demo(", "estimate_model(")
"""Snippets that run the main job or estimate the robot's model: minutes, in the slow tests."""


def snippets() -> list[tuple[int, str]]:
    text = README.read_text()
    return [(text[:m.start()].count("\n") + 1, m.group(1)) for m in re.finditer(r"```python\n(.*?)```", text, re.S)]


def _cases():
    for line, code in snippets():
        marks = []
        reason = next((why for needle, why in NEEDS.items() if needle in code), None)
        if reason:
            marks.append(pytest.mark.skip(reason=f"needs {reason}"))
        if any(needle in code for needle in SLOW):
            marks.append(pytest.mark.slow)
        yield pytest.param(line, code, id=f"README line {line}", marks=marks)


def test_the_readme_has_snippets():
    assert len(snippets()) >= 6


@pytest.mark.parametrize("line, code", list(_cases()))
def test_a_readme_snippet_runs_as_a_script(line, code, tmp_path_factory):
    folder = tmp_path_factory.getbasetemp() / "readme_snippets"  # one folder: a snippet may read another's file
    folder.mkdir(exist_ok=True)
    script = folder / f"snippet_{line}.py"
    script.write_text(code)
    run = subprocess.run([sys.executable, str(script)], cwd=folder, capture_output=True, text=True, timeout=1200,
                         env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")})
    assert run.returncode == 0, f"README line {line}:\n{run.stderr[-3000:]}"
