"""The Python snippets of README.md and the site's pages run as written, each saved as a file of its
own and run as a script (no ``if __name__ == "__main__":`` guard), one after another in one empty
folder."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from tests.documents import documents, where
NEEDS = {"StudioClient(": "a running studio (`lor-sim studio`), which its own browser tests drive",
         "minari.load_dataset(": 'the dataset `lor-sim export-minari` makes and the "minari" extra; the Minari '
                                 "tests load an exported dataset"}
"""Snippets that need what a test cannot start for them here, and why they are not run."""
SLOW = ("lor_sim.demo(", "estimate_model(")
"""Snippets that run the main job or estimate the robot's model: minutes, in the slow tests."""


def snippets() -> list[tuple[str, str]]:
    """``("file line N", code)`` of every Python snippet, in the order of :func:`tests.documents.documents`."""
    found = []
    for path in documents():
        text = path.read_text()
        found += [(f"{where(path)} line {text[:m.start()].count(chr(10)) + 1}", m.group(1))
                  for m in re.finditer(r"```python\n(.*?)```", text, re.S)]
    return found


def _cases():
    for line, code in snippets():
        marks = []
        reason = next((why for needle, why in NEEDS.items() if needle in code), None)
        if reason:
            marks.append(pytest.mark.skip(reason=f"needs {reason}"))
        if any(needle in code for needle in SLOW):
            marks.append(pytest.mark.slow)
        yield pytest.param(line, code, id=line, marks=marks)


def test_the_readme_has_snippets():
    assert len(snippets()) >= 6


@pytest.mark.parametrize("line, code", list(_cases()))
def test_a_readme_snippet_runs_as_a_script(line, code, tmp_path_factory):
    folder = tmp_path_factory.getbasetemp() / "readme_snippets"  # one folder: a snippet may read another's file
    folder.mkdir(exist_ok=True)
    script = folder / f"snippet_{re.sub(r'[^a-z0-9]+', '_', line.lower())}.py"
    script.write_text(code)
    run = subprocess.run([sys.executable, str(script)], cwd=folder, capture_output=True, text=True, timeout=1200,
                         env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")})
    assert run.returncode == 0, f"{line}:\n{run.stderr[-3000:]}"
