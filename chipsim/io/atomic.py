"""Atomic file replacement: a reader sees the old file or the new one, never half of one.

The writer works on a temporary file in the same directory (same file system, so the final
``os.replace`` is a rename), which is flushed to disk with ``fsync`` before it is renamed onto the
final name; the directory is then fsync'ed so the rename itself survives a crash. If the writer
raises (or the process is interrupted by ``KeyboardInterrupt``), the temporary file is removed
and the file under the final name, if any, is left as it was.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

__all__ = ["atomic_write", "atomic_write_text", "temporary_name"]


def temporary_name(path: str | os.PathLike) -> Path:
    """The temporary file used while writing ``path``: ``dir/.{name}.tmp-{pid}``.

    Hidden (leading dot) so that globbing for ``*.h5`` or ``*.vtu`` does not pick it up. One
    process writes one final path at a time (the pid keeps concurrent processes apart).
    """
    path = Path(path)
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDWR | getattr(os, "O_BINARY", 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(directory: Path) -> None:
    # Makes the rename durable on POSIX; directories cannot be opened like this on Windows.
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_write(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path to write to; on success it replaces ``path`` atomically.

    >>> with atomic_write("out/state.h5") as tmp:
    ...     write_everything_to(tmp)          # may raise: out/state.h5 is left untouched

    The caller must have closed the temporary file when the ``with`` block ends. The
    temporary file is fsync'ed, ``os.replace``'d onto ``path`` and the directory fsync'ed.
    On any exception the temporary file is deleted and the exception propagates.
    """
    path = Path(path)
    tmp = temporary_name(path)
    try:
        yield tmp
        _fsync_file(tmp)
        os.replace(tmp, path)
    except BaseException:
        with suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (no newline translation)."""
    with atomic_write(path) as tmp:
        with open(tmp, "w", encoding=encoding, newline="") as f:
            f.write(text)
