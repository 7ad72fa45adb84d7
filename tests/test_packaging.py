"""The wheel carries every file the packages read at run time (the full install is checked by
scripts/wheel_smoke.sh in CI: a fresh venv, the command line run from outside the checkout)."""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tracked(*paths: str) -> list[str]:
    return subprocess.run(["git", "-C", str(ROOT), "ls-files", *paths], capture_output=True, text=True,
                          check=True).stdout.split()


def test_the_wheel_holds_every_tracked_package_file(tmp_path: Path) -> None:
    """Built from a copy of the tracked files and the working tree's versions of them (no stale build/)."""
    src = tmp_path / "src"
    for f in _tracked("pyproject.toml", "setup.py", "README.md", "LICENSE", "symsup", "jaxsim"):
        if (ROOT / f).exists():
            (src / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, src / f)
    wanted = {f for f in _tracked("symsup", "jaxsim") if not f.endswith(".c")}  # the kernel's source: compiled
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
                    "-w", str(tmp_path / "dist"), str(src)], check=True, capture_output=True)
    wheel, = (tmp_path / "dist").glob("symsup-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert wanted - names == set()
    assert "symsup/cif/cif.lark" in names
