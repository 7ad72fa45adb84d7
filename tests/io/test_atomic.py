"""The atomic writer: permission bits, symbolic links, and clean errors that name the path."""
from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from symsup.errors import InputError
from symsup.io.atomic import check_writable, write_text_atomic


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.fixture
def umask():
    """Set the process umask for one test (restored after)."""
    old = os.umask(0o022)
    os.umask(old)
    yield os.umask
    os.umask(old)


@pytest.mark.parametrize("mask, mode", [(0o022, 0o644), (0o027, 0o640), (0o002, 0o664), (0o077, 0o600)])
def test_a_new_file_gets_the_umask_mode(tmp_path: Path, umask, mask: int, mode: int) -> None:
    umask(mask)
    write_text_atomic(tmp_path / "new.gen", "x")
    assert _mode(tmp_path / "new.gen") == mode


@pytest.mark.parametrize("mode", [0o644, 0o600, 0o755, 0o640])
def test_a_rewritten_file_keeps_its_mode(tmp_path: Path, umask, mode: int) -> None:
    umask(0o077)  # would give 0600 to a new file
    target = tmp_path / "old.gen"
    target.write_text("old")
    target.chmod(mode)
    write_text_atomic(target, "new")
    assert target.read_text() == "new" and _mode(target) == mode


def test_a_symlink_is_written_through(tmp_path: Path) -> None:
    real = tmp_path / "data" / "real.gen"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "link.gen"
    link.symlink_to(real)
    write_text_atomic(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"
    assert sorted(p.name for p in real.parent.iterdir()) == ["real.gen"]  # the temporary file beside the target


def test_a_dangling_symlink_creates_its_target(tmp_path: Path) -> None:
    link = tmp_path / "link.gen"
    link.symlink_to(tmp_path / "made.gen")
    write_text_atomic(link, "text")
    assert link.is_symlink() and (tmp_path / "made.gen").read_text() == "text"


def test_errors_name_the_path_and_leave_nothing(tmp_path: Path) -> None:
    (tmp_path / "dir").mkdir()
    cases = {tmp_path / "missing" / "x.gen": "no such directory",
             tmp_path / "dir": "is a directory",
             Path("/proc/self/x.gen"): "cannot write in"}
    for path, message in cases.items():
        with pytest.raises(InputError, match=message) as info:
            check_writable(path)
        assert str(info.value).startswith(f"{path}: ")
        with pytest.raises(InputError) as info:
            write_text_atomic(path, "x")
        assert str(info.value).startswith(f"{path}: ")
    with pytest.raises(InputError, match="empty"):
        check_writable("")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir"] and not list((tmp_path / "dir").iterdir())


def test_check_writable_leaves_no_file(tmp_path: Path) -> None:
    assert check_writable(tmp_path / "out.gen") == tmp_path / "out.gen"
    assert not list(tmp_path.iterdir())


def test_a_failed_replace_keeps_the_old_file(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "out.gen"
    target.write_text("previous")

    def fail(a, b):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr("symsup.io.atomic.os.replace", fail)
    with pytest.raises(InputError, match=f"{target}: cannot write: No space left on device"):
        write_text_atomic(target, "new")
    assert target.read_text() == "previous" and [p.name for p in tmp_path.iterdir()] == ["out.gen"]
