"""Atomic file output: a failed or interrupted write never leaves a half-written file."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ggtp.errors import OutputError


def _umask() -> int:
    """The process umask (reading it means setting it; put it straight back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    Parent folders are created. Any OSError becomes an :class:`OutputError` naming the path.
    """
    target = Path(path)
    blocker = next((p for p in target.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise OutputError(f"cannot write {target}: {blocker} is not a folder")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        os.close(fd)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    if target.is_dir():
        Path(tmp_name).unlink(missing_ok=True)
        raise OutputError(f"cannot write {target}: it is a directory")
    tmp = Path(tmp_name)
    try:
        yield tmp
        # mkstemp makes the file owner-only; give it the mode a plain open() would.
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2) -> Path:
    """Write JSON with sorted keys, so equal objects give equal bytes."""
    return write_text(path, json.dumps(obj, indent=indent, sort_keys=True) + "\n")


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Let ``writer`` fill a temporary file (e.g. ``fig.savefig``), then move it into place."""
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


def check_writable_dir(path: str | os.PathLike[str], what: str = "--out") -> Path:
    """Fail now, not after an hour of work, when files cannot be created in folder ``path``.

    Creates any missing folders to probe with a temporary file, then removes everything it
    created, so a later failure leaves nothing behind.
    """
    target = Path(path)
    created: list[Path] = []
    probe = target
    while not probe.exists():
        created.append(probe)
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise OutputError(f"cannot create {what} {target}: {probe} is not a folder")
    try:
        try:
            target.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot create {what} {target}: {exc.strerror or exc}") from None
        try:
            fd, tmp_name = tempfile.mkstemp(dir=target, prefix=".ggtp-probe.", suffix=".tmp")
            os.close(fd)
            os.unlink(tmp_name)
        except OSError as exc:
            raise OutputError(f"cannot write {what} {target}: {exc.strerror or exc}") from None
    finally:
        for folder in created:  # deepest first
            with contextlib.suppress(OSError):
                folder.rmdir()
    return target


def read_user_text(
    path: str | os.PathLike[str], what: str, error: Callable[[str], Exception]
) -> str:
    """A user's UTF-8 text file, or ``error(message)``: missing, a folder, unreadable, not UTF-8."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{what} {p} does not exist") from None
    except IsADirectoryError:
        raise error(f"{what} {p} is a folder, not a file") from None
    except OSError as exc:
        raise error(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise error(f"{what} {p} is not UTF-8 text (byte {exc.start}: {exc.reason})") from None


def parse_json(text: str, where: str, error: Callable[[str], Exception]) -> Any:
    """``json.loads`` whose every failure, deep nesting included, is ``error(message)``."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{where} is not JSON: {exc.msg} at line {exc.lineno}") from None
    except RecursionError:
        raise error(f"{where} is nested too deeply to be read") from None


def read_json(
    path: str | os.PathLike[str],
    what: str,
    error: Callable[[str], Exception],
) -> Any:
    """A user's JSON file, or ``error(message)`` naming the file and what is wrong with it.

    Covers every way such a file is bad: missing, a folder, unreadable, not UTF-8, not
    JSON, or nested too deeply for the parser (which would otherwise be a RecursionError).
    """
    return parse_json(read_user_text(path, what, error), f"{what} {Path(path)}", error)
