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

    def windows(self, window: int) -> torch.Tensor:
        """Every run of ``window`` consecutive (observation, action) pairs inside one episode.

        :return: (N_windows, window, O + A) float32, in time order within each window.
        """
        order = self._time_order()
        if len(order) < window:
            return torch.zeros((0, window, self.obs_shape[0] + self.action_dim))
        pairs = np.concatenate(
            [
                self.observations[order].reshape(len(order), self.n_envs, -1),
                self.actions[order].reshape(len(order), self.n_envs, -1),
            ],
            axis=-1,
        )
        ends = self.dones[order].reshape(len(order), self.n_envs).astype(bool)
        chunks = []
        for env in range(self.n_envs):
            # A window starting at i is valid when none of steps i .. i + w - 2 ends an episode.
            crossing = (
                sliding_window_view(ends[:, env], window)[:, :-1].any(axis=1)
                if window > 1
                else np.zeros(len(order) - window + 1, bool)
            )
            starts = np.flatnonzero(~crossing)
            chunks.append(sliding_window_view(pairs[:, env], window, axis=0)[starts].swapaxes(1, 2))
        return torch.as_tensor(np.concatenate(chunks), dtype=torch.float32)
