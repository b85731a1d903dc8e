"""Output folders: file names that stay inside them, checks made before anything is computed, atomic writes.

Names that come from input files (a scenario's `name`, a campaign's name or method
labels) become file names only through `safe_name`, so they can never climb out of
the output folder (``../x``), name a hidden file or a device; `inside` checks it once
more on the final path. `check_out_folder` finds the problems an output folder can have
(an existing file of that name, no permission to create or write it) before a single
run is simulated, without creating anything. `atomic_write` writes a file so that a
reader (or a resumed campaign) sees either the old content or the whole new content,
never a half-written file.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

__all__ = ["safe_name", "inside", "check_out_folder", "atomic_write", "sha256_file", "OutputError"]

_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


class OutputError(ValueError):
    """An output folder or file name cannot be used (names the path and the reason)."""


def safe_name(name: str, fallback: str = "unnamed") -> str:
    """`name` as one file-name component: runs of characters other than letters, digits and
    ``. _ + -``, and runs of dots, become one ``_``; no dot, dash or underscore at either end (no hidden
    files, no ``..``, no option-like names); at most 120 characters."""
    s = _UNSAFE.sub("_", str(name))
    s = re.sub(r"_{2,}", "_", re.sub(r"\.{2,}", "_", s)).strip("._-")
    return s[:120].rstrip("._-") or fallback


def inside(folder: Path, name: str) -> Path:
    """``folder / name`` after checking that it does not leave `folder` (raises `OutputError`)."""
    folder = Path(folder)
    path = folder / name
    root = folder.resolve()
    if path.resolve().parent != root and root not in path.resolve().parents:
        raise OutputError(f"{path}: would be written outside the output folder {folder}")
    return path


def check_out_folder(out: Path, flag: str = "--out") -> None:
    """Raise `OutputError` if `out` cannot become a writable folder (creates nothing).

    An existing folder must be writable; a missing one needs its nearest existing
    ancestor to be a writable folder.
    """
    out = Path(out)
    if out.exists():
        if not out.is_dir():
            raise OutputError(f"{flag} {out}: exists and is not a folder")
        if not os.access(out, os.W_OK | os.X_OK):
            raise OutputError(f"{flag} {out}: no permission to write in this folder")
        return
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{flag} {out}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{flag} {out}: no permission to create it in {parent}")


def atomic_write(path: Path, data: bytes | str) -> None:
    """Write `data` to `path` through a temporary file in the same folder, flushed to disk, then renamed."""
    path = Path(path)
    if isinstance(data, str):
        data = data.encode("utf-8")
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. platforms without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
