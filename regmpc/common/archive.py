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
import zlib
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


class SavedFileError(ValueError):
    """A saved file (an agent archive, a replay buffer, a checkpoint, a run's result, a grid) that
    cannot be loaded: ``str(error)`` names the file and says what is wrong with it.

    :param path: the file.
    :param problem: what is wrong, as the end of a sentence that starts with the file's name.
    """

    def __init__(self, path: str | pathlib.Path, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path, self.problem = pathlib.Path(path), problem


# What a saved agent's entries may hold at most, checked from the zip's directory before an entry is
# read: its settings and progress are a few kilobytes (a 1 000-episode history about 1 MB).
MAX_DATA_BYTES = 16 * 2**20


def read_json_entry(archive: zipfile.ZipFile, name: str, path: pathlib.Path, max_bytes: int = MAX_DATA_BYTES) -> Any:
    """Entry ``name`` of ``archive`` (the file at ``path``) parsed as JSON, read once and only after
    its size in the zip's directory is found within ``max_bytes``.

    :raises SavedFileError: no such entry, too large, damaged, or not JSON.
    """
    try:
        info = archive.getinfo(name)
    except KeyError:
        raise SavedFileError(path, f"it has no {name!r} entry (truncated, or a zip of something else).") from None
    if info.file_size > max_bytes:
        raise SavedFileError(path, f"its {name!r} entry would expand to {info.file_size} bytes; at most {max_bytes} are read.")
    try:
        return json.loads(archive.read(info))
    except (zipfile.BadZipFile, EOFError, OSError, zlib.error, NotImplementedError) as error:
        raise SavedFileError(path, f"its {name!r} entry is damaged ({error}).") from None
    except (ValueError, RecursionError):  # JSONDecodeError, UnicodeDecodeError, nesting too deep
        raise SavedFileError(path, f"its {name!r} entry is not JSON.") from None


def open_zip(path: pathlib.Path, what: str) -> zipfile.ZipFile:
    """:raises FileNotFoundError: nothing at ``path``; :raises SavedFileError: not a readable zip."""
    if not path.is_file():
        raise FileNotFoundError(f"No {what} at {path}.")
    try:
        return zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as error:
        raise SavedFileError(path, f"not a {what}: not a readable zip file (truncated, or another format: {error}).") from None


def read_agent_data(path: str | pathlib.Path, algorithm: str) -> tuple[pathlib.Path, dict[str, Any]]:
    """The archive at ``path`` (or ``path.zip``) and its ``data`` entry, checked to be an intact
    archive saved by ``algorithm``: the one reading of ``data`` that loading makes.

    :raises FileNotFoundError: nothing at ``path`` (nor at ``path.zip``).
    :raises SavedFileError: not a zip archive, truncated or corrupted, or saved by another algorithm.
    """
    candidate = existing_archive(path)
    with open_zip(candidate, f"saved {algorithm} agent") as archive:
        data = read_json_entry(archive, "data", candidate)
        if "policy.pth" not in archive.namelist():
            raise SavedFileError(candidate, f"not a complete {algorithm} archive: it has no 'policy.pth' (the weights).")
    if not isinstance(data, dict):
        raise SavedFileError(candidate, f"not a {algorithm} archive: its 'data' entry is a JSON {type(data).__name__}.")
    if data.get("algorithm") != algorithm or ARCHIVE_MARKER not in data:
        policy_class = data.get("policy_class")
        saved_by = (
            data.get("algorithm") or (isinstance(policy_class, dict) and policy_class.get("__module__")) or "another algorithm"
        )
        raise SavedFileError(
            candidate,
            f"not saved by {algorithm} (it looks like {saved_by!s:.100}); "
            "load it with the class that saved it, e.g. stable_baselines3.SAC.load for a SAC zip.",
        )
    return candidate, data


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


BOX_DTYPES = ("float32", "float64")
MAX_SPACE_SIZE = 100_000
"""Numbers in a saved observation or action space at most (Ant's observation has 105)."""


def box_from_json(data: Any) -> spaces.Box:
    """The Box described by :func:`box_to_json`'s output.

    :raises ValueError: anything else: another kind of space, a dtype other than float32/float64,
        bounds that are not equal-shaped arrays of numbers, or more than ``MAX_SPACE_SIZE`` of them.
    """
    if not isinstance(data, dict) or data.get("type") != "Box" or set(data) != {"type", "low", "high", "dtype"}:
        raise ValueError(f"a space described as {data!s:.200}: only Box spaces ({{type, low, high, dtype}}) are saved")
    if data["dtype"] not in BOX_DTYPES:
        raise ValueError(f"a Box of dtype {data['dtype']!s:.50}; saved spaces are {' or '.join(BOX_DTYPES)}")
    bounds = []
    for name in ("low", "high"):
        try:
            values = np.array(data[name], dtype=data["dtype"])
        except (TypeError, ValueError, RecursionError):
            raise ValueError(f"a Box whose {name} is not an array of numbers") from None
        if values.size == 0 or values.size > MAX_SPACE_SIZE:
            raise ValueError(f"a Box of {values.size} numbers; saved spaces have 1 to {MAX_SPACE_SIZE}")
        bounds.append(values)
    if (
        bounds[0].shape != bounds[1].shape
        or np.isnan(bounds[0]).any()
        or np.isnan(bounds[1]).any()
        or (bounds[0] > bounds[1]).any()
    ):
        raise ValueError("a Box whose low and high differ in shape, hold NaN or have low > high")
    return spaces.Box(bounds[0], bounds[1], dtype=data["dtype"])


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


def read_weights(path: pathlib.Path, max_bytes: int) -> dict[str, torch.Tensor]:
    """The tensors of the archive's ``policy.pth``, the one entry unpickled (with ``weights_only``,
    which builds tensors and containers and nothing else), after the zip's directory shows it within
    ``max_bytes``.

    :raises SavedFileError: too large, damaged, or not a dict of named tensors.
    """
    with open_zip(path, "saved agent") as archive:
        try:
            info = archive.getinfo("policy.pth")
        except KeyError:
            raise SavedFileError(path, "it has no 'policy.pth' (the weights).") from None
        if info.file_size > max_bytes:
            raise SavedFileError(
                path,
                f"its 'policy.pth' would expand to {info.file_size} bytes; its settings' networks take {max_bytes}.",
            )
        try:
            weights = torch.load(io.BytesIO(archive.read(info)), map_location="cpu", weights_only=True)
        except Exception as error:  # torch.load raises many kinds; its advice (weights_only=False) would run code
            raise SavedFileError(path, f"its 'policy.pth' is not a file of weights ({type(error).__name__}).") from None
    if not (isinstance(weights, dict) and all(isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in weights.items())):
        raise SavedFileError(path, "its 'policy.pth' is not a dict of named tensors.")
    return weights


def read_pickled(path: pathlib.Path, names: list[str], trusted: bool) -> dict[str, Any]:
    """The ``pickled/<name>`` entries ``names`` of an archive from :func:`write_archive`, unpickled:
    only when ``trusted`` (unpickling runs whatever code they contain).

    :raises SavedFileError: there are such entries and ``trusted`` is False (naming them), or one is missing.
    """
    if not names:
        return {}
    if not trusted:
        listed = ", ".join(repr(f"{PICKLED_PREFIX}{name}") for name in names)
        raise SavedFileError(
            path,
            f"it holds pickled objects ({listed}): unpickling runs whatever code they contain. "
            "Load it only if you trust its source: load(path, trusted=True) (regmpc evaluate --trusted), "
            "or pass the objects yourself: load(path, custom_objects={name: ...}).",
        )
    with open_zip(path, "saved agent") as archive:
        try:
            return {name: cloudpickle.loads(archive.read(f"{PICKLED_PREFIX}{name}")) for name in names}
        except KeyError as error:
            raise SavedFileError(path, f"it lists a pickled entry it does not hold ({error}).") from None
