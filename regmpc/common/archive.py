"""Saved agents: atomic writes (a failed save loses nothing), checks (a bad file fails clearly), and
an archive of plain data and tensors that loads without running code (pickle only on request)."""

from __future__ import annotations

import contextlib
import io
import json
import os
import pathlib
import tempfile
import zipfile
from collections.abc import Callable, Iterator
from typing import Any

import cloudpickle
import numpy as np
import torch
from gymnasium import spaces

ARCHIVE_MARKER = "regmpc_version"


def resolve_zip_path(path: str | pathlib.Path) -> pathlib.Path:
    """SB3's rule: a path without suffix means ``<path>.zip``."""
    path = pathlib.Path(path)
    return path.with_suffix(".zip") if path.suffix == "" else path


def existing_archive(path: str | pathlib.Path) -> pathlib.Path:
    """``path`` if it exists, else ``path.zip`` under SB3's rule (which may not exist either)."""
    candidate = pathlib.Path(path)
    return candidate if candidate.exists() else resolve_zip_path(path)


def check_agent_archive(path: str | pathlib.Path, algorithm: str) -> None:
    """Raise a clear error unless ``path`` is an intact archive saved by ``algorithm``.

    :raises FileNotFoundError: nothing at ``path`` (nor at ``path.zip``).
    :raises ValueError: not a zip archive, truncated or corrupted, or saved by another algorithm.
    """
    candidate = existing_archive(path)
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
            if "policy.pth" not in archive.namelist():
                raise ValueError(f"{candidate} is not a complete {algorithm} archive: it has no 'policy.pth' (the weights).")
            data = json.loads(archive.read("data"))
    except zipfile.BadZipFile as error:
        raise ValueError(
            f"{candidate} is not a {algorithm} archive: not a readable zip file (truncated, or another format)."
        ) from error
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ValueError(f"{candidate} is not a {algorithm} archive: its 'data' entry is not JSON.") from error
    if not isinstance(data, dict):
        raise ValueError(f"{candidate} is not a {algorithm} archive: its 'data' entry is a JSON {type(data).__name__}.")
    if data.get("algorithm") != algorithm or ARCHIVE_MARKER not in data:
        policy_class = data.get("policy_class")
        saved_by = (
            data.get("algorithm") or (isinstance(policy_class, dict) and policy_class.get("__module__")) or "another algorithm"
        )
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


# ----------------------------------------------------------------------------- data without code
PICKLED_PREFIX = "pickled/"


def to_json(value: Any) -> Any:
    """``value`` as plain JSON data: numbers, strings, lists, string-keyed dicts, and torch.nn
    module classes by name (``{"torch.nn": "SiLU"}``).

    :raises TypeError: anything else (a function, an object): it can only be pickled.
    """
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [to_json(item) for item in value]
    if isinstance(value, dict) and all(isinstance(key, str) for key in value):
        return {key: to_json(item) for key, item in value.items()}
    if isinstance(value, type) and issubclass(value, torch.nn.Module):
        name = value.__name__
        if getattr(torch.nn, name, None) is value:
            return {"torch.nn": name}
    raise TypeError(f"{type(value).__name__} {value!r} is not plain data")


def from_json(value: Any) -> Any:
    """The inverse of :func:`to_json`; a ``torch.nn`` name resolves only to a torch.nn module class."""
    if isinstance(value, list):
        return [from_json(item) for item in value]
    if isinstance(value, dict):
        if set(value) == {"torch.nn"}:
            module = getattr(torch.nn, str(value["torch.nn"]), None)
            if not (isinstance(module, type) and issubclass(module, torch.nn.Module)):
                raise ValueError(f"{value['torch.nn']!r} is not a torch.nn module")
            return module
        return {key: from_json(item) for key, item in value.items()}
    return value


def box_to_json(space: spaces.Box) -> dict[str, Any]:
    return {"type": "Box", "low": space.low.tolist(), "high": space.high.tolist(), "dtype": str(space.dtype)}


def box_from_json(data: Any) -> spaces.Box:
    if not isinstance(data, dict) or data.get("type") != "Box":
        raise ValueError(f"a space described as {data!r}: only Box spaces are saved")
    return spaces.Box(
        np.array(data["low"], dtype=data["dtype"]), np.array(data["high"], dtype=data["dtype"]), dtype=data["dtype"]
    )


def write_archive(
    path: str | pathlib.Path, data: dict[str, Any], weights: dict[str, dict[str, torch.Tensor]], pickled: dict[str, Any]
) -> pathlib.Path:
    """A zip of ``data`` (JSON), ``weights`` (``<name>.pth``, tensors only) and, for what is not plain
    data, ``pickled/<name>`` entries (cloudpickle), written atomically."""

    def write(temporary: pathlib.Path) -> None:
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("data", json.dumps(data, indent=1))
            for name, state in weights.items():
                buffer = io.BytesIO()
                torch.save(state, buffer)
                archive.writestr(f"{name}.pth", buffer.getvalue())
            for name, value in pickled.items():
                archive.writestr(f"{PICKLED_PREFIX}{name}", cloudpickle.dumps(value))

    return save_atomically(write, path)


def read_archive(
    path: str | pathlib.Path, trusted: bool = False, replaced: tuple[str, ...] = ()
) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """(data, weights by name, unpickled objects by name) of an archive from :func:`write_archive`.

    Weights load with ``weights_only=True``; ``pickled/`` entries are unpickled only when ``trusted``,
    except those named in ``replaced`` (the caller brings them itself), which are not read at all.

    :raises ValueError: the archive holds pickled entries and ``trusted`` is False (naming them).
    """
    with zipfile.ZipFile(existing_archive(path)) as archive:
        data = json.loads(archive.read("data"))
        names = archive.namelist()
        pickled_names = [
            name for name in names if name.startswith(PICKLED_PREFIX) and name[len(PICKLED_PREFIX) :] not in replaced
        ]
        if pickled_names and not trusted:
            listed = ", ".join(repr(name) for name in pickled_names)
            raise ValueError(
                f"{path} holds pickled objects ({listed}): unpickling runs whatever code they contain. "
                "Load it only if you trust its source: load(path, trusted=True) (regmpc evaluate --trusted), "
                "or pass the objects yourself: load(path, custom_objects={name: ...})."
            )
        weights = {
            name[: -len(".pth")]: torch.load(io.BytesIO(archive.read(name)), map_location="cpu", weights_only=True)
            for name in names
            if name.endswith(".pth") and "/" not in name
        }
        objects = {name[len(PICKLED_PREFIX) :]: cloudpickle.loads(archive.read(name)) for name in pickled_names}
    return data, weights, objects
