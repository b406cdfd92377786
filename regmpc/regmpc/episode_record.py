"""RegularizedMPC's per-episode record: a row per finished training episode (return, imagined vs
real H-step returns, planning time and gain, and how the model that planned it did on it), kept in
``episode_history`` and logged; a mixin the algorithm class lists before SB3's base."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer

from regmpc.common.reporting import episode_row
from regmpc.regmpc.diagnostics import episode_diagnostics, observation_groups


class EpisodeRecord:
    """Collects each env's steps of the running episode (``_episode_log``) and turns a finished one
    into a row of ``episode_history``."""

    _episode_log: list[dict[str, list[float]]]
    episode_history: list[dict[str, Any]]
    last_fit_metrics: dict[str, float]
    n_model_fits: int
    num_timesteps: int
    env: Any
    policy: Any
    replay_buffer: Any
    logger: Any
    _last_episode_starts: Any

    def _ensure_episode_log(self, n_envs: int) -> None:
        if len(self._episode_log) != n_envs:
            self._episode_log = [
                {"imagined_return": [], "plan_seconds": [], "planning_gain": [], "rewards": []} for _ in range(n_envs)
            ]

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)  # type: ignore[misc]
        self._last_episode_starts = dones
        self._ensure_episode_log(len(dones))
        for env_index, log in enumerate(self._episode_log):
            log["rewards"].append(float(reward[env_index]))
            if dones[env_index]:
                self._record_episode(log, env_index)
                for values in log.values():
                    values.clear()

    def _record_episode(self, log: dict[str, list[float]], env_index: int) -> None:
        """Log a finished episode's statistics (see ``reporting.episode_row``) and, once a model
        planned it, how that model did on it (``diagnostics.episode_diagnostics``); kept in ``episode_history``."""
        row: dict[str, Any] = episode_row(
            log, self.policy.settings.horizon, self.num_timesteps, len(self.episode_history) + 1, self.n_model_fits
        )
        diagnostics: dict[str, float | list[float]] = {}
        if self.n_model_fits > 0 and self.replay_buffer is not None:
            groups = observation_groups(self.env) if self.env is not None else {}
            diagnostics = episode_diagnostics(self.policy, self.replay_buffer.latest_episode(env_index), groups)
        row.update(diagnostics)
        row.update({f"last_fit_{key}": value for key, value in self.last_fit_metrics.items()})
        self.episode_history.append(row)
        for key in ("ep_return", "plan_ms", "imagined_return", "real_return_over_horizon"):
            if key in row:
                self.logger.record(f"rollout/{key}", row[key])
        for key in [*diagnostics, "planning_gain"]:
            if key in row and not isinstance(row[key], list):  # the per-observation lists stay in episode_history
                self.logger.record(f"diagnostics/{key}", row[key])
