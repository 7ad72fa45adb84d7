"""Atomic file output: write to a temporary file in the target's directory, then rename it over the target.

* Readers see either the old file or the whole new one, and a failed or interrupted write leaves the old one.
* A symbolic link is written through: the file it points to is replaced, the link stays.
* An existing file keeps its permission bits; a new one gets those of ``open()`` under the umask (0666 & ~umask).
* Every failure is an :class:`~symsup.errors.InputError` that names the output path (exit status 2), and
  :func:`check_writable` (a file) and :func:`check_directory` (a folder to write into) find the usual ones (no
  such directory, a directory, read-only) before any work.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from symsup.errors import InputError


def resolved_target(path: str | os.PathLike) -> Path:
    """The file a write to ``path`` replaces: ``path`` with symbolic links followed (a dangling link: the
    file it names)."""
    if not str(path):
        raise InputError("the output path is empty")
    return Path(os.path.realpath(path))


def _probe(directory: Path) -> str | None:
    """None if ``directory`` takes a new file (a temporary one is made and removed, as the write will), else
    the reason."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".probe.", suffix=".tmp", dir=directory)
    except OSError as exc:
        return exc.strerror or str(exc)
    os.close(fd)
    os.unlink(tmp)
    return None


def check_writable(path: str | os.PathLike) -> Path:
    """Raise :class:`InputError` naming ``path`` unless a file can be written there: its directory exists
    and takes new files (tried with a temporary file, so read-only file systems and permissions count as the
    write will meet them), and ``path`` is not a directory. Returns :func:`resolved_target`."""
    target = resolved_target(path)
    if target.is_dir():
        raise InputError(f"{path}: is a directory, not a file")
    if not target.parent.is_dir():
        raise InputError(f"{path}: no such directory {target.parent}")
    reason = _probe(target.parent)
    if reason:
        raise InputError(f"{path}: cannot write in {target.parent}: {reason}")
    return target


def check_directory(path: str | os.PathLike, option: str) -> None:
    """Raise :class:`InputError` (naming ``option`` and ``path``) unless the directory ``path`` exists and takes
    new files, or can be created: its nearest existing ancestor is a directory that takes new entries."""
    p = Path(path)
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    if not p.is_dir():
        raise InputError(f"{option} {path}: {p} is not a directory")
    reason = _probe(p)
    if reason:
        raise InputError(f"{option} {path}: cannot {'write in' if p == Path(path) else 'create it in'} {p}: "
                         f"{reason}")


def _new_file_mode() -> int:
    """0666 less the process umask (read without changing it where /proc tells, else set and restored)."""
    try:
        with open("/proc/self/status") as fh:
            umask = next(int(ln.split()[1], 8) for ln in fh if ln.startswith("Umask:"))
    except (OSError, StopIteration, ValueError):
        umask = os.umask(0o022)
        os.umask(umask)
    return 0o666 & ~umask


def write_text_atomic(path: str | os.PathLike, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` atomically (see the module docstring)."""
    target = resolved_target(path)
    try:
        mode = target.stat().st_mode & 0o7777
    except FileNotFoundError:
        mode = _new_file_mode()
    except OSError as exc:
        raise InputError(f"{path}: {exc.strerror}") from None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise InputError(f"{path}: cannot write in {target.parent}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "w", encoding=encoding) as fh:
            fh.write(text)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
        raise
