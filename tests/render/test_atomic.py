"""Atomic outputs: temp file beside the target, renamed only on success."""

from __future__ import annotations

import os
import stat

import pytest

from lor_sim.io import OutputPathError, atomic_path, atomic_write_bytes, leftover_temp_files


def test_success_renames_the_temp_over_the_target(tmp_path):
    target = tmp_path / "table.json"
    target.write_text("old")
    with atomic_path(target) as temp:
        assert temp.parent == tmp_path and temp.suffix == ".json"
        assert temp.name.startswith(".table.json.tmp-")
        assert leftover_temp_files(target) == [temp]
        temp.write_text("new")
        assert target.read_text() == "old"
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["table.json"]


def test_exception_keeps_the_target_and_removes_the_temp(tmp_path):
    target = tmp_path / "table.json"
    target.write_text("old")
    with pytest.raises(ZeroDivisionError):
        with atomic_path(target) as temp:
            temp.write_text("half")
            1 / 0
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["table.json"]


def test_empty_result_is_not_committed(tmp_path):
    with pytest.raises(RuntimeError, match="nothing was written"):
        with atomic_path(tmp_path / "x.png"):
            pass
    assert list(tmp_path.iterdir()) == []


def test_written_files_get_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        path = atomic_write_bytes(tmp_path / "a.bin", b"\x00\x01")
    finally:
        os.umask(umask)
    assert path.read_bytes() == b"\x00\x01"
    mode = stat.S_IMODE(path.stat().st_mode)
    assert mode & 0o044, f"file is private ({oct(mode)})"


def test_missing_folder_is_named(tmp_path):
    with pytest.raises(OutputPathError, match="nowhere"):
        atomic_write_bytes(tmp_path / "nowhere" / "a.bin", b"x")
