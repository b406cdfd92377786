"""SB3's replay buffer, plus the two views a model-based agent needs: every stored transition, and
windows of consecutive steps that never cross an episode boundary; saved as plain arrays (no pickle)."""

from __future__ import annotations

import json
import pathlib
import warnings
import zipfile
import zlib
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from numpy.lib.stride_tricks import sliding_window_view
from stable_baselines3.common.buffers import ReplayBuffer

from regmpc.common.archive import SavedFileError, atomic_destination, open_zip
from regmpc.common.checks import LIMITS, check_integer

BUFFER_FORMAT = "regmpc-replay-buffer-1"


class EpisodeReplayBuffer(ReplayBuffer):
    """A ``ReplayBuffer`` that also serves chronological transitions and episode-aware windows.

    Actions are stored as SB3 stores them for Box spaces: scaled to [-1, 1]. The ``dones`` array
    marks the last step of every episode (terminated or truncated), which is what separates windows.
    A transition with a non-finite observation, action or reward (a sensor glitch, a wrapper bug)
    is stored but never served: one NaN would turn the model's normalisers and weights NaN.
    """

    def _time_order(self) -> np.ndarray:
        """Row indices of the stored steps, oldest first."""
        if self.full:
            return np.concatenate([np.arange(self.pos, self.buffer_size), np.arange(self.pos)])
        return np.arange(self.pos)

    def _finite(self, order: np.ndarray, warn: bool) -> np.ndarray:
        """(T, n_envs) bool: the stored steps ``order`` whose values are all finite (``warn``: say how many are not)."""
        finite = np.ones((len(order), self.n_envs), dtype=bool)
        for array in (self.observations, self.next_observations, self.actions, self.rewards):
            finite &= np.isfinite(array[order].reshape(len(order), self.n_envs, -1)).all(axis=-1)
        if warn and not finite.all():
            first = int(np.flatnonzero(~finite.all(axis=1))[0])
            warnings.warn(
                f"The replay buffer holds {int((~finite).sum())} of {finite.size} transitions with non-finite values "
                f"(the first at stored step {first}); they are left out of model and regulariser fitting.",
                stacklevel=3,
            )
        return finite

    def transitions(self) -> dict[str, torch.Tensor]:
        """All stored transitions with finite values as float32 tensors: ``observations`` (N, O),
        ``actions`` (N, A), ``next_observations`` (N, O), ``rewards`` (N,), ``dones`` (N,); env columns concatenated."""
        order = self._time_order()
        keep = self._finite(order, warn=True).T.reshape(-1)  # the same (env, time) order as the rows

        def flat(array: np.ndarray) -> torch.Tensor:
            rows = array[order].swapaxes(0, 1)  # (n_envs, T, ...) keeps each env's steps contiguous
            return torch.as_tensor(rows.reshape(len(order) * self.n_envs, -1)[keep], dtype=torch.float32)

        return {
            "observations": flat(self.observations),
            "actions": flat(self.actions),
            "next_observations": flat(self.next_observations),
            "rewards": flat(self.rewards).squeeze(-1),
            "dones": flat(self.dones).squeeze(-1),
        }

    def latest_episode(self, env: int = 0) -> dict[str, torch.Tensor]:
        """The steps of env ``env``'s last finished episode (or its unfinished tail when none has
        finished), in time order, as float32 tensors: ``observations`` (T, O), ``actions`` (T, A),
        ``next_observations`` (T, O), ``rewards`` (T,); its non-finite steps left out."""
        order = self._time_order()
        ends = np.flatnonzero(self.dones[order, env])
        last = ends[-1] if len(ends) else len(order) - 1
        first = ends[-2] + 1 if len(ends) > 1 else 0
        steps = order[first : last + 1]
        steps = steps[self._finite(steps, warn=False)[:, env]]
        return {
            key: torch.as_tensor(getattr(self, key)[steps, env], dtype=torch.float32).reshape(len(steps), -1)
            for key in ("observations", "actions", "next_observations")
        } | {"rewards": torch.as_tensor(self.rewards[steps, env], dtype=torch.float32)}

    def _window_index(self, window: int, warn: bool = False) -> np.ndarray:
        """(N_windows, window) rows into the (time, env)-flattened storage of every run of ``window``
        consecutive steps inside one episode, in time order; env by env."""
        order = self._time_order()
        if len(order) < window:
            return np.zeros((0, window), dtype=np.int64)
        ends = self.dones[order].reshape(len(order), self.n_envs).astype(bool)
        broken = ~self._finite(order, warn)
        offsets = np.arange(window)
        chunks = []
        for env in range(self.n_envs):
            # A window starting at i is valid when none of steps i .. i + w - 2 ends an episode
            # and all of steps i .. i + w - 1 are finite.
            crossing = (
                sliding_window_view(ends[:, env], window)[:, :-1].any(axis=1)
                if window > 1
                else np.zeros(len(order) - window + 1, bool)
            )
            crossing |= sliding_window_view(broken[:, env], window).any(axis=1)
            starts = np.flatnonzero(~crossing)
            chunks.append(order[starts[:, None] + offsets] * self.n_envs + env)
        return np.concatenate(chunks)

    def _flat(self, array: np.ndarray) -> np.ndarray:
        return array.reshape(self.buffer_size * self.n_envs, -1)

    def windows(self, window: int) -> torch.Tensor:
        """Every run of ``window`` consecutive (observation, action) pairs inside one episode.

        :return: (N_windows, window, O + A) float32, in time order within each window.
        """
        index = self._window_index(window)
        pairs = np.concatenate([self._flat(self.observations)[index], self._flat(self.actions)[index]], axis=-1)
        return torch.as_tensor(pairs, dtype=torch.float32)

    def transition_windows(self, window: int) -> dict[str, torch.Tensor]:
        """Every run of ``window`` consecutive transitions inside one episode, for sequence models.

        :return: ``observations`` (N, window, O), ``actions`` (N, window, A) and ``next_observations``
            (N, window, O), float32.
        """
        index = self._window_index(window, warn=True)
        return {
            key: torch.as_tensor(self._flat(getattr(self, key))[index], dtype=torch.float32)
            for key in ("observations", "actions", "next_observations")
        }


_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def buffer_path(path: str | pathlib.Path) -> pathlib.Path:
    """Where a buffer for ``path`` is (or goes): ``.npz`` added to a path without suffix, and put in
    place of SB3's ``.pkl`` (CheckpointCallback's name), which would promise a pickle."""
    path = pathlib.Path(path)
    return path.with_suffix(".npz") if path.suffix in ("", ".pkl") else path


def save_buffer(buffer: EpisodeReplayBuffer, path: str | pathlib.Path) -> pathlib.Path:
    """Write the stored steps of ``buffer`` as a NumPy ``.npz`` (no pickle), atomically: an
    interrupted save leaves an existing file at ``path`` intact. Written at :func:`buffer_path` of ``path``."""
    destination = buffer_path(path)
    rows = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {name: getattr(buffer, name)[:rows] for name in _ARRAYS}
    meta = {
        "format": BUFFER_FORMAT,
        "buffer_size": buffer.buffer_size,
        "n_envs": buffer.n_envs,
        "pos": buffer.pos,
        "full": buffer.full,
    }
    with atomic_destination(destination) as temporary, open(temporary, "wb") as handle:
        np.savez(handle, meta=np.array(json.dumps(meta)), **arrays)
    return destination


MAX_META_BYTES = 2**16


def _buffer_meta(path: pathlib.Path, meta: Any, n_envs: int) -> tuple[int, int, bool]:
    """(buffer_size, pos, full) of a saved buffer's ``meta``, checked for this agent's ``n_envs``."""
    if not isinstance(meta, dict) or set(meta) != {"format", "buffer_size", "n_envs", "pos", "full"}:
        raise SavedFileError(path, f"its meta entry is not a regmpc replay buffer's ({meta!r:.200}).")
    if meta["format"] != BUFFER_FORMAT or meta["n_envs"] != n_envs:
        raise SavedFileError(
            path,
            f"it holds a buffer for {meta['n_envs']!r:.20} envs (format {meta['format']!r:.50}); this agent has {n_envs}.",
        )
    try:
        buffer_size = check_integer("buffer_size", meta["buffer_size"])
        pos = check_integer("pos", meta["pos"], 0, buffer_size)
    except ValueError as error:
        raise SavedFileError(path, f"its meta entry is damaged: {error}") from None
    if not isinstance(meta["full"], bool) or (buffer_size * n_envs > LIMITS["buffer_size"][1]):
        raise SavedFileError(path, f"its meta entry is damaged (full={meta['full']!r:.20}, {buffer_size} x {n_envs} steps).")
    return buffer_size, pos, meta["full"]


def load_buffer(
    path: str | pathlib.Path, observation_space: spaces.Box, action_space: spaces.Box, n_envs: int, device: Any
) -> EpisodeReplayBuffer:
    """A buffer saved by :func:`save_buffer`, checked against the agent's spaces and env count; reads
    no pickle, and reads an array only after the zip's directory shows it no larger than its shape allows.

    :raises FileNotFoundError: nothing at ``path``.
    :raises SavedFileError: not such a file, a damaged one, or one for other spaces or another number of envs.
    """
    path = pathlib.Path(path)
    pickled_hint = (
        "A pickled buffer (regmpc 0.1, SB3) can run code when loaded: load it only if you trust its source, "
        "with load_replay_buffer(path, trusted=True)."
    )
    try:
        with open_zip(path, "replay buffer") as archive:
            sizes = {info.filename: info.file_size for info in archive.infolist()}
    except SavedFileError as error:
        raise SavedFileError(path, f"{error.problem} {pickled_hint}") from None
    if set(sizes) != {f"{name}.npy" for name in ("meta", *_ARRAYS)}:
        raise SavedFileError(
            path, f"not a replay buffer saved by regmpc 0.2 or later (it holds {sorted(sizes)!s:.200}). {pickled_hint}"
        )
    if sizes["meta.npy"] > MAX_META_BYTES:
        raise SavedFileError(
            path, f"its meta entry would expand to {sizes['meta.npy']} bytes; at most {MAX_META_BYTES} are read."
        )
    expected = {
        "observations": observation_space.shape,
        "next_observations": observation_space.shape,
        "actions": action_space.shape,
        "rewards": (),
        "dones": (),
        "timeouts": (),
    }
    try:
        with np.load(path, allow_pickle=False) as data:
            buffer_size, pos, full = _buffer_meta(path, json.loads(str(data["meta"])), n_envs)
            rows = buffer_size if full else pos
            arrays = {}
            for name, shape in expected.items():
                largest = rows * n_envs * int(np.prod(shape)) * 8 + 4096  # float64 values and the .npy header
                if sizes[f"{name}.npy"] > largest:
                    raise SavedFileError(
                        path, f"its {name} would expand to {sizes[f'{name}.npy']} bytes; {rows} rows take {largest}."
                    )
                arrays[name] = data[name]
    except SavedFileError:
        raise
    except (ValueError, KeyError, OSError, EOFError, zipfile.BadZipFile, zlib.error, RecursionError) as error:
        raise SavedFileError(
            path, f"not a readable replay buffer ({type(error).__name__}: {error!s:.200}). {pickled_hint}"
        ) from None
    for name, shape in expected.items():
        if arrays[name].shape != (rows, n_envs, *shape) or not np.issubdtype(arrays[name].dtype, np.number):
            raise SavedFileError(
                path,
                f"{name} has shape {arrays[name].shape} ({arrays[name].dtype}), "
                f"expected numbers of shape ({rows}, {n_envs}, {', '.join(map(str, shape))}).",
            )
    buffer = EpisodeReplayBuffer(buffer_size, observation_space, action_space, device=device, n_envs=n_envs)
    for name, values in arrays.items():
        getattr(buffer, name)[:rows] = values
    buffer.pos, buffer.full = pos % buffer_size, full
    return buffer
