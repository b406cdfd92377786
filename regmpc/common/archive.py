"""Checks and atomic writes for saved agents, so a bad file fails clearly and a failed save loses nothing."""

from __future__ import annotations

import contextlib
import json
import os
import pathlib
import tempfile
import zipfile
from collections.abc import Callable, Iterator

ARCHIVE_MARKER = "regmpc_version"


def resolve_zip_path(path: str | pathlib.Path) -> pathlib.Path:
    """SB3's rule: a path without suffix means ``<path>.zip``."""
    path = pathlib.Path(path)
    return path.with_suffix(".zip") if path.suffix == "" else path


def check_agent_archive(path: str | pathlib.Path, algorithm: str) -> None:
    """Raise a clear error unless ``path`` is an intact archive saved by ``algorithm``.

    :raises FileNotFoundError: nothing at ``path`` (nor at ``path.zip``).
    :raises ValueError: not a zip archive, truncated or corrupted, or saved by another algorithm.
    """
    candidate = pathlib.Path(path)
    if not candidate.exists():
        candidate = resolve_zip_path(path)
    if not candidate.is_file():
        raise FileNotFoundError(f"No saved {algorithm} agent at {path!s} (nor {candidate!s}).")
    try:
        with zipfile.ZipFile(candidate) as archive:
            broken = archive.testzip()
            if broken is not None:
                raise ValueError(f"{candidate} is corrupted (entry {broken!r} fails its checksum); save the agent again.")
            if "data" not in archive.namelist():
                raise ValueError(
                    f"{candidate} is not a {algorithm} archive: it has no 'data' entry "
                    "(truncated, or a zip of something else)."
                )
            data = json.loads(archive.read("data"))
    except zipfile.BadZipFile as error:
        raise ValueError(
            f"{candidate} is not a {algorithm} archive: not a readable zip file (truncated, or another format)."
        ) from error
    if data.get("algorithm") != algorithm or ARCHIVE_MARKER not in data:
        saved_by = data.get("algorithm") or data.get("policy_class", {}).get("__module__", "another algorithm")
        raise ValueError(
            f"{candidate} was not saved by {algorithm} (it looks like {saved_by}); "
            f"load it with the class that saved it, e.g. stable_baselines3.SAC.load for a SAC zip."
        )


@contextlib.contextmanager
def atomic_destination(path: pathlib.Path) -> Iterator[pathlib.Path]:
    """Yield a temporary file beside ``path``; on success it replaces ``path``, on failure it is removed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp.zip", dir=path.parent)
    os.close(handle)
    try:
        yield pathlib.Path(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes 0600; a saved file gets the usual permissions
        os.replace(temporary, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)


def save_atomically(save: Callable[[pathlib.Path], None], path: str | pathlib.Path) -> pathlib.Path:
    """Run ``save(temporary_path)`` and move the result to ``path`` (``.zip`` added when it has no suffix)."""
    destination = resolve_zip_path(path)
    with atomic_destination(destination) as temporary:
        save(temporary)
    return destination
