"""Result folders: which folders a run may write (and replace), writing them atomically,
and the provenance manifest.

A result folder is recognised by its ``manifest.json``, which carries the marker key
:data:`MARKER` = ``{"kind": KIND, "format": 1}`` (KIND: ``run`` a single run,
``sweep`` a sweep, ``validation`` a validation over recorded data) and, except for
sweeps, the list of files the run wrote. Manifests of earlier grfdist versions (no
marker) are recognised by their keys. The rules (:func:`check_target`):

- a target that does not exist, or an empty folder, is written;
- a folder holding a grfdist result of the same kind is replaced, but only if it holds
  nothing but the files its manifest lists (a sweep folder is resumed in place, never
  replaced);
- anything else is refused with one line: a file, a folder of other files (e.g. a
  ``results/`` folder of several experiments), a result of another kind, ``.``, ``..``,
  the current folder or one of its parents, a symbolic link, an unwritable place.
  ``~`` is expanded to the home folder (``~user`` to that user's).

A folder is written into a staging folder beside the target,
``.NAME.grfdist-HOST-PID-RANDOM.partial``, renamed into place at the end and deleted
on every failure (exceptions, KeyboardInterrupt, and SIGTERM through
:func:`remove_active_staging`); staging folders left by processes that no longer run
(SIGKILL, power loss) are removed by the next run beside the same target.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import re
import secrets
import shutil
import socket
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Iterator

from .results import RunError

__all__ = ["MARKER", "OutputError", "atomic_folder", "check_target", "environment_versions",
           "file_checksums", "git_commit", "json_text", "read_manifest",
           "remove_active_staging", "resolve_target", "result_kind", "write_atomic", "write_json",
           "write_manifest"]

#: manifest key that marks a folder as a grfdist result
MARKER = "grfdist_result"
KINDS = {"run": "single run", "sweep": "sweep", "validation": "validation run"}

_VERSIONED = ("grfdist", "numpy", "scipy", "pandas", "pyarrow", "cvxpy", "clarabel", "qpsolvers",
              "daqp", "quadprog", "osqp", "pin", "pydantic", "pyyaml", "matplotlib")

#: staging folders of this process that are not yet renamed into place
_ACTIVE_STAGING: set[Path] = set()


class OutputError(RunError):
    """A result folder that cannot or may not be written (the message names the path)."""


# ---------------------------------------------------------------------------- targets
def resolve_target(target) -> Path:
    """``target`` as a Path, ``~`` expanded; ``.``, ``..``, the current folder, its
    parents and the filesystem root are refused."""
    if isinstance(target, bytes) or not isinstance(target, (str, os.PathLike)):
        raise OutputError(f"output folder must be a path, got {type(target).__name__} {target!r}")
    text = os.fspath(target)
    if not text.strip():
        raise OutputError("output folder: empty path")
    if "\x00" in text:
        raise OutputError(f"output folder {text!r}: a path cannot contain a NUL character")
    if any(ord(c) < 32 or ord(c) == 127 for c in text):  # a newline, a tab: a typo, never a folder
        raise OutputError(f"output folder {text!r}: a result folder's path cannot hold control "
                          "characters (newline, tab, ...)")
    path = Path(os.path.expanduser(text))
    if path.parts and path.parts[0].startswith("~"):
        raise OutputError(f"output folder {text}: cannot expand {path.parts[0]!r} (no such user)")
    if path.name in ("", ".", ".."):
        raise OutputError(f"output folder {text}: '.', '..' and '/' cannot be result folders; "
                          "name a new folder, e.g. results/NAME")
    try:
        resolved = path.resolve()
        cwd = Path.cwd().resolve()
    except (OSError, RuntimeError) as exc:
        raise OutputError(f"output folder {shorten(text)}: {getattr(exc, 'strerror', None) or exc}") from None
    if resolved == cwd or resolved in cwd.parents:
        raise OutputError(f"output folder {text}: is the current folder or one of its parents")
    return path


def check_target(target, kind: str) -> Path:
    """The result folder ``target`` (see :func:`resolve_target`) after checking that a
    ``kind`` result may be written there (module docstring); raises :class:`OutputError`
    naming the path and the reason otherwise. Writes nothing."""
    path = resolve_target(target)
    try:
        return _check_target(path, kind)
    except OSError as exc:  # e.g. a name too long for the file system
        raise OutputError(f"output folder {shorten(path)}: {exc.strerror or exc}") from None


def shorten(path, limit: int = 120) -> str:
    """``path`` as text, its middle elided beyond ``limit`` characters."""
    text = str(path)
    return text if len(text) <= limit else f"{text[: limit // 2]}...{text[-limit // 3:]}"


def _check_target(path: Path, kind: str) -> Path:
    if path.is_symlink():
        raise OutputError(f"output folder {path}: is a symbolic link; give the folder itself")
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"output folder {path}: is an existing file, not a result folder; "
                              "grfdist does not overwrite it")
        _check_replaceable(path, kind)
    _check_parent(path)
    return path


def _check_replaceable(path: Path, kind: str) -> None:
    try:
        entries = list(path.iterdir())
    except OSError as exc:
        raise OutputError(f"output folder {path}: cannot be read ({exc.strerror or exc})") from None
    if not entries:
        return
    manifest = read_manifest(path)
    found = result_kind(path, manifest)
    if found is None:
        raise OutputError(f"output folder {path}: holds files that are not a grfdist result "
                          f"(no grfdist manifest.json), e.g. {entries[0].name!r}; grfdist only "
                          "replaces its own results: choose a new or empty folder")
    if found != kind:
        raise OutputError(f"output folder {path}: holds a grfdist {KINDS[found]} result, "
                          f"not a {KINDS[kind]}; choose another folder")
    if kind == "sweep":
        return
    listed = manifest.get("files")
    if not isinstance(listed, list):
        raise OutputError(f"output folder {path}: its manifest.json lists no files (an older "
                          "grfdist result?); remove the folder yourself or choose another one")
    listed = set(map(str, listed))
    for item in sorted(path.rglob("*")):
        if item.is_dir() and not item.is_symlink():
            continue
        rel = item.relative_to(path).as_posix()
        if rel not in listed:
            raise OutputError(f"output folder {path}: holds {rel!r}, which grfdist did not write; "
                              "move it away or choose another folder")


def _check_parent(path: Path) -> None:
    """The closest existing ancestor of ``path`` must be a folder one can write in
    (probed by creating and removing a staging-named folder; nothing is left)."""
    existing = path.parent
    while not existing.exists():
        if existing.is_symlink():  # a dangling link
            raise OutputError(f"output folder {path}: {existing} is a broken symbolic link")
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"output folder {path}: {existing} is a file, not a folder")
    probe = existing / f".{path.name}.grfdist-{_host()}-{os.getpid()}-probe.partial"
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise OutputError(f"output folder {path}: cannot write in {existing} "
                          f"({exc.strerror or exc})") from None


# ---------------------------------------------------------------------------- manifests
def read_manifest(folder: Path) -> dict | None:
    """The mapping in ``folder/manifest.json``, or None (absent, unreadable, not JSON)."""
    try:
        data = json.loads((Path(folder) / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def result_kind(folder: Path, manifest: dict | None = None) -> str | None:
    """``run``, ``sweep`` or ``validation`` when ``folder`` holds a grfdist result
    (read from its manifest's :data:`MARKER`, or for earlier versions from its keys),
    else None."""
    manifest = read_manifest(folder) if manifest is None else manifest
    if not isinstance(manifest, dict):
        return None
    marker = manifest.get(MARKER)
    if isinstance(marker, dict):
        kind = marker.get("kind")
        return kind if kind in KINDS else None
    if not {"experiment", "config", "versions"} <= set(manifest):
        return None
    if "points" in manifest:
        return "sweep"
    return "validation" if "citation" in manifest else "run"


def write_manifest(folder: Path, kind: str, data: dict, *, complete: bool = True) -> None:
    """Write ``folder/manifest.json``: the :data:`MARKER` (with ``complete``), ``data``
    and (except for sweeps) the sorted list of the folder's files."""
    manifest = {MARKER: {"kind": kind, "format": 1, "complete": complete}, **data}
    if kind != "sweep":
        folder = Path(folder)
        manifest["files"] = sorted({p.relative_to(folder).as_posix() for p in folder.rglob("*")
                                    if not p.is_dir()} | {"manifest.json"})
        manifest["sha256"] = file_checksums(folder)
    write_atomic(Path(folder) / "manifest.json", json_text(manifest))


def file_checksums(folder: Path) -> dict[str, str]:
    """Relative path -> SHA-256 of every file under ``folder`` but ``manifest.json``."""
    folder = Path(folder)
    sums = {}
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder).as_posix()
        if rel != "manifest.json" and path.is_file() and not path.is_symlink():
            digest = hashlib.sha256()
            with open(path, "rb") as handle:
                for block in iter(lambda: handle.read(1 << 20), b""):
                    digest.update(block)
            sums[rel] = digest.hexdigest()
    return sums


def changed_files(folder: Path, manifest: dict) -> list[str] | None:
    """Files of ``folder`` whose content differs from the checksums its manifest lists
    (missing ones included); None when the manifest has no checksums."""
    listed = manifest.get("sha256")
    if not isinstance(listed, dict):
        return None
    found = file_checksums(folder)
    return sorted(k for k in set(listed) | set(found) if listed.get(k) != found.get(k))


# ---------------------------------------------------------------------------- atomic folders
def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname()) or "host"


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def clean_stale_staging(target: Path) -> list[Path]:
    """Remove the staging folders beside ``target`` that processes of this host left
    behind and that no longer run; returns what was removed."""
    target = Path(target)
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.grfdist-{_host()}-(\d+)-\w+\.(partial|old)$")
    removed = []
    try:
        siblings = list(target.parent.iterdir())
    except OSError:
        return removed
    for entry in siblings:
        match = pattern.match(entry.name)
        if match and not _pid_alive(int(match.group(1))) and not entry.is_symlink():
            if entry.is_dir():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                entry.unlink(missing_ok=True)
            removed.append(entry)
    return removed


def remove_active_staging() -> None:
    """Delete this process's unfinished staging folders (for signal handlers)."""
    for staging in list(_ACTIVE_STAGING):
        shutil.rmtree(staging, ignore_errors=True)
        _ACTIVE_STAGING.discard(staging)


@contextlib.contextmanager
def atomic_folder(target: Path, kind: str = "run") -> Iterator[Path]:
    """Yield a fresh staging folder beside ``target`` (checked by :func:`check_target`
    for a ``kind`` result); on success it replaces ``target`` by renames, on any error
    (KeyboardInterrupt included) it is deleted and ``target`` is untouched."""
    target = check_target(target, kind)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"output folder {target}: cannot create {target.parent} "
                          f"({exc.strerror or exc})") from None
    clean_stale_staging(target)
    staging = target.with_name(f".{target.name}.grfdist-{_host()}-{os.getpid()}-"
                               f"{secrets.token_hex(4)}.partial")
    try:
        staging.mkdir()
    except OSError as exc:
        raise OutputError(f"output folder {target}: cannot write in {target.parent} "
                          f"({exc.strerror or exc})") from None
    _ACTIVE_STAGING.add(staging)
    try:
        yield staging
        check_target(target, kind)  # nothing foreign appeared meanwhile
        old = None
        if target.exists():
            old = staging.with_name(staging.name[: -len(".partial")] + ".old")
            os.replace(target, old)
        os.replace(staging, target)
        _ACTIVE_STAGING.discard(staging)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        raise OutputError(f"output folder {target}: could not be written ({exc.strerror or exc})") from None
    finally:
        if staging in _ACTIVE_STAGING:
            shutil.rmtree(staging, ignore_errors=True)
            _ACTIVE_STAGING.discard(staging)


# ---------------------------------------------------------------------------- provenance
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
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``
    (the temporary file is removed if writing fails)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
