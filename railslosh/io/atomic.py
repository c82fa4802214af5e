"""Writing a file so that it is either complete or absent: write to ``NAME.part`` beside it,
then rename into place (``os.replace`` is atomic on one file system). A failure or an
interrupt while writing removes the partial file and leaves any earlier version in place."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path


def atomic_write(path: str | Path, write: Callable[[Path], object], fsync: bool = False) -> Path:
    """``write(tmp)`` writes the content to the temporary path; it then replaces ``path``.
    ``fsync``: flush the data to disk before the rename (for checkpoints)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        write(tmp)
        if fsync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.replace(tmp, path)
    except OSError as exc:  # a full disk, a file-size limit: name the file it was for
        tmp.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def atomic_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    return atomic_write(path, lambda p: p.write_text(text))
