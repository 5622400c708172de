"""One run at a time per result folder: a lock file ``.NAME.grfdist.lock`` beside the
folder holds the host and pid of the run writing it. A second run or sweep into the
same folder is refused in one line naming the holder; the lock of a process of this host
that no longer runs (killed, power loss) is taken over."""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path
from typing import Iterator

from .output import OutputError, _host, _pid_alive, resolve_target

__all__ = ["hold_folder", "lock_path"]

#: s after which an empty lock file (its writer died between creating and writing it) is stale
_EMPTY_LOCK_AGE = 5.0


def lock_path(target) -> Path:
    """The lock file of result folder ``target``: beside it, or in its closest existing
    ancestor when its parent does not exist yet (nothing is created before the run)."""
    target = Path(os.path.abspath(target))
    parent = target.parent
    while not parent.is_dir() and parent != parent.parent:
        parent = parent.parent
    rel = target.relative_to(parent).as_posix().replace("/", "%")
    return parent / f".{rel}.grfdist.lock"


def _holder(lock: Path) -> tuple[str, int] | None:
    try:
        host, pid = lock.read_text(encoding="utf-8").split()[:2]
        return host, int(pid)
    except (OSError, ValueError):
        return None


def _stale(lock: Path, holder) -> bool:
    if holder is None:
        try:
            return time.time() - lock.stat().st_mtime > _EMPTY_LOCK_AGE
        except OSError:
            return True
    return holder[0] == _host() and not _pid_alive(holder[1])


def _take(lock: Path) -> bool:
    """Create ``lock`` holding this process; False when it exists."""
    try:
        fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as handle:
        handle.write(f"{_host()} {os.getpid()}\n")
    return True


def _remove_stale(lock: Path) -> None:
    """Move a stale lock aside (a rename: of two processes taking it over, one wins)."""
    aside = lock.with_name(f"{lock.name}.{os.getpid()}.stale")
    with contextlib.suppress(OSError):
        os.replace(lock, aside)
        aside.unlink()


@contextlib.contextmanager
def hold_folder(target) -> Iterator[Path]:
    """Hold result folder ``target`` for this process while the block runs (module
    docstring); a place where no lock can be made is left to the folder checks, which
    name it."""
    target = resolve_target(target)
    lock = lock_path(target)
    owned = _acquire(target, lock)
    try:
        yield target
    finally:
        if owned and _holder(lock) == (_host(), os.getpid()):
            lock.unlink(missing_ok=True)


def _acquire(target: Path, lock: Path) -> bool:
    """Take ``lock``: True when this call made it, False when this process already holds
    it or no lock can be made there; OutputError when another live run holds it."""
    me = (_host(), os.getpid())
    try:
        for _attempt in range(50):
            if _take(lock):
                return True
            holder = _holder(lock)
            if holder == me:  # a nested hold of this process
                return False
            if holder is not None and not _stale(lock, holder):
                raise OutputError(f"output folder {target}: in use by another grfdist run "
                                  f"(host {holder[0]}, pid {holder[1]}); wait for it to finish "
                                  "or choose another folder")
            if _stale(lock, holder):
                _remove_stale(lock)
            else:
                time.sleep(0.1)  # being written by its new holder
    except OSError:
        return False  # unwritable: check_target and atomic_folder say so in one line
    raise OutputError(f"output folder {target}: could not take its lock {lock}; try again")
