"""SB3's replay buffer, plus the two views a model-based agent needs: every stored transition, and
windows of consecutive steps that never cross an episode boundary."""

from __future__ import annotations

import numpy as np
import torch
from numpy.lib.stride_tricks import sliding_window_view
from stable_baselines3.common.buffers import ReplayBuffer


class EpisodeReplayBuffer(ReplayBuffer):
    """A ``ReplayBuffer`` that also serves chronological transitions and episode-aware windows.

    Actions are stored as SB3 stores them for Box spaces: scaled to [-1, 1]. The ``dones`` array
    marks the last step of every episode (terminated or truncated), which is what separates windows.
    """

    def _time_order(self) -> np.ndarray:
        """Row indices of the stored steps, oldest first."""
        if self.full:
            return np.concatenate([np.arange(self.pos, self.buffer_size), np.arange(self.pos)])
        return np.arange(self.pos)

    def transitions(self) -> dict[str, torch.Tensor]:
        """All stored transitions as float32 tensors: ``observations`` (N, O), ``actions`` (N, A),
        ``next_observations`` (N, O), ``rewards`` (N,), ``dones`` (N,); env columns concatenated."""
        order = self._time_order()

        def flat(array: np.ndarray) -> torch.Tensor:
            rows = array[order].swapaxes(0, 1)  # (n_envs, T, ...) keeps each env's steps contiguous
            return torch.as_tensor(rows.reshape(len(order) * self.n_envs, -1), dtype=torch.float32)

        return {
            "observations": flat(self.observations),
            "actions": flat(self.actions),
            "next_observations": flat(self.next_observations),
            "rewards": flat(self.rewards).squeeze(-1),
            "dones": flat(self.dones).squeeze(-1),
        }

    def _window_index(self, window: int) -> np.ndarray:
        """(N_windows, window) rows into the (time, env)-flattened storage of every run of ``window``
        consecutive steps inside one episode, in time order; env by env."""
        order = self._time_order()
        if len(order) < window:
            return np.zeros((0, window), dtype=np.int64)
        ends = self.dones[order].reshape(len(order), self.n_envs).astype(bool)
        offsets = np.arange(window)
        chunks = []
        for env in range(self.n_envs):
            # A window starting at i is valid when none of steps i .. i + w - 2 ends an episode.
            crossing = (
                sliding_window_view(ends[:, env], window)[:, :-1].any(axis=1)
                if window > 1
                else np.zeros(len(order) - window + 1, bool)
            )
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
        index = self._window_index(window)
        return {
            key: torch.as_tensor(self._flat(getattr(self, key))[index], dtype=torch.float32)
            for key in ("observations", "actions", "next_observations")
        }
