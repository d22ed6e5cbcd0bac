"""Atomic file output: a reader never sees a half-written file.

Every file the package writes (JSON, PNG, MP4, NPZ) goes through
:func:`atomic_path`: the data is written to a temporary file beside the target,
flushed, and renamed over the target with ``os.replace`` (atomic within one file
system).  The temporary file keeps the target's extension, so tools that infer
the format from the name (ffmpeg, OpenCV, numpy) still work::

    results/demo.mp4  ->  results/.demo.mp4.tmp-k3j9x1.mp4

What a failure leaves behind:

* an exception inside ``with atomic_path(...)`` -> the temporary file is removed,
  the target is untouched;
* a hard kill (SIGKILL, power loss) -> the target is still untouched, but the
  temporary file may remain.  Its name starts with ``.`` and contains ``.tmp-``;
  :func:`leftover_temp_files` lists those belonging to one target so a caller
  can delete them.
"""


from __future__ import annotations

import contextlib
import os
import tempfile
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

_UMASK = os.umask(0)
os.umask(_UMASK)

TEMP_MARKER = ".tmp-"
"""Part of every temporary file name, between the target's name and a random tag."""


def _temp_prefix(target: Path) -> str:
    return f".{target.name}{TEMP_MARKER}"


def leftover_temp_files(path: str | os.PathLike[str]) -> list[Path]:
    """Temporary files of ``path`` left by a killed writer, sorted by name."""
    target = Path(path)
    folder = target.parent
    if not folder.is_dir():
        return []
    prefix = _temp_prefix(target)
    return sorted(p for p in folder.iterdir() if p.name.startswith(prefix))


def _fsync(path: Path) -> None:
    with open(path, "rb") as handle:
        os.fsync(handle.fileno())


def make_temp_path(path: str | os.PathLike[str]) -> Path:
    """Create an empty temporary file beside ``path`` (same extension); return its path.

    The target's folder must exist.  Pair with :func:`commit` or :func:`discard`.
    """
    target = check_writable(path)
    folder = target.parent
    fd, temp_name = tempfile.mkstemp(
        prefix=_temp_prefix(target), suffix=target.suffix, dir=folder
    )
    os.close(fd)
    temp = Path(temp_name)
    # mkstemp makes the file private (0600); give it the mode a plain open() would.
    os.chmod(temp, 0o666 & ~_UMASK)
    return temp


def commit(temp: Path, path: str | os.PathLike[str]) -> Path:
    """Flush ``temp`` to disk and rename it over ``path``; return ``path``.

    Raises ``RuntimeError`` (after removing ``temp``) if ``temp`` is missing or
    empty, so an empty result never replaces a good file.
    """
    target = Path(path)
    if not temp.exists() or temp.stat().st_size == 0:
        discard(temp)
        raise RuntimeError(
            f"nothing was written for {str(target)!r}; the previous file (if any) is kept"
        )
    _fsync(temp)
    os.replace(temp, target)
    return target


def discard(temp: Path) -> None:
    """Remove a temporary file if it is still there."""
    with contextlib.suppress(FileNotFoundError):
        temp.unlink()


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it over ``path``.

    The body writes the whole file to the yielded path (which exists, empty).  If
    the body raises, the temporary file is removed and ``path`` is left as it
    was; if it leaves the file empty, the same happens and ``RuntimeError`` is
    raised.
    """
    temp = make_temp_path(path)
    try:
        yield temp
    except BaseException:
        discard(temp)
        raise
    commit(temp, path)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    target = Path(path)
    with atomic_path(target) as temp:
        temp.write_bytes(data)
    return target


class OutputPathError(ValueError):
    """The output path cannot be written (missing or read-only folder)."""


def check_writable(path: str | os.PathLike) -> Path:
    """Raise :class:`OutputPathError` unless ``path``'s folder exists and is writable."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputPathError(f"{path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"{path}: the folder {folder} is not writable")
    if path.is_dir():
        raise OutputPathError(f"{path}: is a folder, not a file")
    return path


def check_folder(path: str | os.PathLike) -> Path:
    """Raise :class:`OutputPathError` unless ``path`` is a writable folder, or one that can be made:
    not a file, and below a writable folder (the nearest one that exists).  Nothing is made: a command
    calls it on its output folder before any work, then :func:`prepare_folder` when it writes."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise OutputPathError(f"{path}: is a file, not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputPathError(f"{path}: the folder is not writable")
        return path
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OutputPathError(f"{path}: the folder cannot be made, {parent} is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"{path}: the folder cannot be made, {parent} is not writable")
    return path


def prepare_folder(path: str | os.PathLike) -> Path:
    """:func:`check_folder`, then the folder made (its parents too); an ``OSError`` the check could
    not foresee (a full disk) is an :class:`OutputPathError` naming the folder."""
    path = check_folder(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputPathError(f"{path}: the folder cannot be made ({err.strerror or err})") from None
    return path


@contextlib.contextmanager
def output_folder(path: str | os.PathLike) -> Iterator[Path]:
    """:func:`prepare_folder` for the body's outputs; if the body raises, the folders this made that
    are still empty are removed again, so a command that fails before writing leaves nothing."""
    path = Path(path)
    made, folder = [], path
    while not folder.exists() and folder != folder.parent:
        made.append(folder)
        folder = folder.parent
    prepare_folder(path)
    try:
        yield path
    except BaseException:
        for folder in made:  # the deepest first; a folder that holds something stays
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike, data: Any) -> Path:
    """Write ``data`` as indented JSON atomically (NaN and infinities are refused)."""
    return atomic_write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def read_json_file(path: str | os.PathLike, error: type[Exception] = ValueError) -> Any:
    """Parse a JSON file strictly (``NaN``/``Infinity`` refused); failures raise ``error``
    with a message that starts with the file's path."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not a file") from None
    except UnicodeDecodeError:
        raise error(f"{path}: not a JSON file (not UTF-8 text: a picture, a video or another binary file?)") from None
    except OSError as err:
        raise error(f"{path}: cannot read: {err}") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as err:
        raise error(f"{path}: invalid JSON: {err}") from None


def _reject_constant(token: str) -> float:
    raise ValueError(f"{token} is not valid JSON")
