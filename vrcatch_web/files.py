"""Files written whole, atomically: a temporary file in the same folder, fsync, rename.

A reader (or a process started after a crash) sees either the old file or the new one, never a
half-written one: model files, session metadata, results, reports, figures and study outputs all
go through :func:`atomic_open` (or :func:`write_atomic` / :func:`write_json_atomic`).
:func:`check_writable` tells, before a long computation, whether its output can be written at
all.  The temporary file is hidden (``.NAME.PID.RANDOM.tmp``), created exclusively and never
through a symlink; it is removed when the write fails.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

__all__ = [
    "atomic_open",
    "check_writable",
    "fsync_dir",
    "save_figure",
    "write_atomic",
    "write_json_atomic",
]


def fsync_dir(path: Path | str) -> None:
    """fsync the folder ``path`` (makes a rename or a new entry in it durable)."""
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _temporary(path: Path) -> tuple[Path, int]:
    """A new hidden temporary file beside ``path``, opened for writing (never via a symlink)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    return tmp, os.open(tmp, flags, 0o644)


@contextlib.contextmanager
def atomic_open(
    path: Path | str, mode: str = "w", *, encoding: str = "utf-8", exclusive: bool = False
) -> Iterator[IO]:
    """Open ``path`` for writing whole (``mode`` ``"w"`` text or ``"wb"`` bytes).

    What is written goes to a temporary file in the same folder; when the ``with`` block ends
    without an exception it is flushed, fsynced and renamed over ``path`` and the folder is
    fsynced.  On an exception the temporary file is removed and ``path`` is left as it was.
    The folder must exist.  ``exclusive``: ``path`` is never replaced; a file that appeared
    there meanwhile makes it raise ``FileExistsError`` (the new file is linked into place,
    which fails when the name is taken).
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    path = Path(path)
    tmp, fd = _temporary(path)
    try:
        if mode == "w":
            fh = os.fdopen(fd, "w", encoding=encoding, newline="")
        else:
            fh = os.fdopen(fd, "wb")
    except BaseException:
        os.close(fd)
        tmp.unlink(missing_ok=True)
        raise
    try:
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if exclusive:
            _link_new(tmp, path)
        else:
            os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    fsync_dir(path.parent)


def _link_new(tmp: Path, path: Path) -> None:
    """Put ``tmp`` at ``path``, which must not exist (``FileExistsError``), then drop ``tmp``."""
    try:
        os.link(tmp, path, follow_symlinks=False)
    except FileExistsError:
        raise FileExistsError(f"{path}: exists (it appeared while it was being written)") from None
    except OSError:  # a file system without hard links: the name checked, then renamed
        if os.path.lexists(path):
            raise FileExistsError(f"{path}: exists") from None
        os.rename(tmp, path)
        return
    tmp.unlink()


def write_atomic(path: Path | str, data: str | bytes, *, exclusive: bool = False) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically (:func:`atomic_open`;
    ``exclusive``: never over a file that is there)."""
    path = Path(path)
    with atomic_open(path, "wb", exclusive=exclusive) as fh:
        fh.write(data.encode("utf-8") if isinstance(data, str) else data)
    return path


def write_json_atomic(
    path: Path | str,
    data: Any,
    *,
    indent: int | None = 2,
    default: Callable[[Any], Any] | None = None,
    allow_nan: bool = False,
) -> Path:
    """Write ``data`` as JSON (strict unless ``allow_nan``), with a final newline, to ``path``
    atomically; ``default`` as for ``json.dumps``."""
    text = json.dumps(data, indent=indent, allow_nan=allow_nan, default=default) + "\n"
    return write_atomic(path, text)


def save_figure(fig: Any, path: Path | str, **savefig: Any) -> Path:
    """``fig.savefig`` (matplotlib) to ``path`` atomically, in the format its suffix names."""
    path = Path(path)
    with atomic_open(path, "wb") as fh:
        fig.savefig(fh, format=path.suffix.lstrip(".") or None, **savefig)
    return path


def check_figure_format(path: Path | str, what: str = "figure") -> Path:
    """``ValueError`` naming ``what`` unless matplotlib can write a figure in the format
    ``path``'s suffix names (a suffix is needed: :func:`save_figure` takes the format from
    it); checked before a long computation, not after it."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(path)
    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in formats:
        raise ValueError(
            f"{what} {path}: a figure is written as one of {', '.join(f'.{f}' for f in sorted(formats))}"
            f" (its suffix names the format), not {path.suffix or 'a name without a suffix'}"
        )
    return path


def check_writable(path: Path | str, what: str = "output") -> Path:
    """Make sure a file can be written at ``path`` (its folder created if missing); return it.

    Writes and removes a temporary file beside it, so a read-only file system, a folder that is
    a file, or ``path`` being a folder are found now rather than after a long computation.
    ``OSError`` naming ``what`` and the path otherwise.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{what} {path}: is a folder; give a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp, fd = _temporary(path)
        os.close(fd)
        tmp.unlink()
    except OSError as exc:
        raise OSError(f"{what} {path}: cannot write there ({exc.strerror or exc})") from None
    return path
