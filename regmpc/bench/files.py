"""What a campaign folder's runs leave behind, read back with checks: a run's ``result.json``, a
checkpoint's ``progress.json``; a damaged one is moved aside (never deleted) so the run is redone;
and the per-run lock that keeps two ``regmpc bench run`` processes from training one run twice."""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import pathlib
import socket
from collections.abc import Iterator
from typing import Any

from regmpc.common.archive import SavedFileError
from regmpc.common.checks import is_integer, is_number_list

DAMAGED = "damaged"  # <out>/damaged/: what a campaign moved aside
LOCKS = ".locks"  # <out>/.locks/: one lock file per run


def read_json_file(path: pathlib.Path, max_bytes: int = 64 * 2**20) -> Any:
    """:raises SavedFileError: unreadable, larger than ``max_bytes``, or not JSON."""
    try:
        if path.stat().st_size > max_bytes:
            raise SavedFileError(path, f"it holds {path.stat().st_size} bytes; at most {max_bytes} are read.")
        return json.loads(path.read_text())
    except OSError as error:
        raise SavedFileError(path, f"it cannot be read ({error.strerror or error}).") from None
    except (ValueError, RecursionError):
        raise SavedFileError(path, "it is not JSON (damaged, or cut short by a full disk).") from None


def _timing(value: Any) -> bool:
    return isinstance(value, dict) and is_number_list(list(value.values())) and all(isinstance(key, str) for key in value)


def read_result(path: pathlib.Path, run_id: str | None = None) -> dict[str, Any]:
    """A run's ``result.json``, checked: the run it belongs to, its episodes' returns, its final
    evaluation's mean and its timing.

    :raises SavedFileError: damaged, of another run, or missing one of those.
    """
    result = read_json_file(path)
    problem = None
    if not isinstance(result, dict):
        problem = f"it is a JSON {type(result).__name__}, not a run's result."
    elif run_id is not None and result.get("run_id") != run_id:
        problem = f"it is the result of run {result.get('run_id')!r:.100}, not of {run_id}."
    elif not (is_integer(result.get("episodes")) and is_number_list(result.get("train_returns"))):
        problem = "its episodes or train_returns are missing or not numbers."
    elif not (isinstance(result.get("eval_mean"), int | float) and _timing(result.get("timing"))):
        problem = "its eval_mean or timing are missing or not numbers."
    if problem is not None:
        raise SavedFileError(path, problem)
    return result


def _stats(stats: Any, n_episodes: int) -> bool:
    return isinstance(stats, dict) and all(
        isinstance(key, str) and is_number_list(values) and len(values) == n_episodes for key, values in stats.items()
    )


def read_progress(path: pathlib.Path) -> dict[str, Any]:
    """A checkpoint's ``progress.json``, checked: the run, its episodes' returns and lengths, the
    seconds so far and where it resumed before.

    :raises SavedFileError: damaged, or missing one of those.
    """
    progress = read_json_file(path)
    ok = (
        isinstance(progress, dict)
        and isinstance(progress.get("run"), dict)
        and is_number_list(progress.get("returns"))
        and is_number_list(progress.get("lengths"))
        and len(progress["returns"]) == len(progress["lengths"])
        and _timing(progress.get("timing"))
        and isinstance(progress.get("resumed"), list)
        and _stats(progress.get("stats", {}), len(progress["returns"]))
    )
    if not ok:
        raise SavedFileError(path, "it is not a checkpoint's progress (run, returns, lengths, timing, resumed).")
    return progress


def move_aside(out: pathlib.Path, damaged: pathlib.Path, problem: str) -> pathlib.Path:
    """Move ``damaged`` (a file or folder inside ``out``) to ``<out>/damaged/`` under a name that says
    where it was and when; print where it went. Returns the new path."""
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%S%fZ")
    target = out / DAMAGED / f"{'__'.join(damaged.relative_to(out).parts)}.{stamp}"
    target.parent.mkdir(parents=True, exist_ok=True)
    damaged.rename(target)
    print(f"  {damaged} does not validate ({problem}); moved to {target}, and the run is redone", flush=True)
    return target


@contextlib.contextmanager
def run_lock(out: pathlib.Path, run_id: str) -> Iterator[str | None]:
    """Hold the lock of run ``run_id`` in campaign ``out`` while the block runs; yields None when
    this process holds it, else who does (another ``regmpc bench run`` on the same folder, which
    is then left alone). The lock is the kernel's (``flock``): it is released when its holder
    ends, however it ends."""
    import fcntl

    path = out / LOCKS / f"{run_id.replace('/', '__')}.lock"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            yield handle.read().strip() or "another process"
            return
        handle.seek(0)
        handle.truncate()
        handle.write(f"process {os.getpid()} on {socket.gethostname()}")
        handle.flush()
        try:
            yield None
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
