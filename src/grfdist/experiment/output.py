"""Writing a run's folder atomically, and the provenance manifest."""

from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import subprocess
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Iterator

__all__ = ["atomic_folder", "environment_versions", "git_commit", "json_text", "write_atomic", "write_json"]

_VERSIONED = ("grfdist", "numpy", "scipy", "pandas", "pyarrow", "cvxpy", "clarabel", "qpsolvers",
              "daqp", "quadprog", "osqp", "pin", "pydantic", "pyyaml", "matplotlib")


@contextlib.contextmanager
def atomic_folder(target: Path) -> Iterator[Path]:
    """Yield a fresh temporary folder beside ``target``; on success it replaces
    ``target`` by renames, on any error it is deleted and ``target`` is untouched."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.{os.getpid()}.old")
        os.replace(target, old)
    os.replace(staging, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def environment_versions() -> dict[str, str]:
    """Python, platform and the versions of the packages a result depends on."""
    versions = {"python": platform.python_version(), "platform": platform.platform()}
    for name in _VERSIONED:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def git_commit(folder: Path | None = None) -> str | None:
    """The git commit of the working tree holding grfdist's sources, when there is one."""
    folder = Path(folder or Path(__file__).resolve().parent)
    try:
        out = subprocess.run(["git", "-C", str(folder), "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=5)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def json_text(data) -> str:
    """Pretty JSON; numpy scalars and paths become plain values."""
    def default(obj):
        if hasattr(obj, "item"):
            return obj.item()
        if isinstance(obj, Path):
            return str(obj)
        raise TypeError(f"cannot write {type(obj).__name__} to JSON")
    return json.dumps(data, indent=2, default=default) + "\n"


def write_json(path: Path, data) -> None:
    """Write ``data`` as pretty JSON to ``path``."""
    Path(path).write_text(json_text(data))


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    tmp.write_text(text)
    os.replace(tmp, path)
