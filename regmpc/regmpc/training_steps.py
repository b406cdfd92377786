"""RegularizedMPC's steps of training, SB3's per-step hooks: the action (random before the first fit,
then the plan, with the plan's imagined return and time logged) and the stored transition, and the
record of a finished episode (return, imagined vs real H-step returns, planning time and gain, and
how the model that planned it did on it), kept in ``episode_history`` and logged; a mixin the
algorithm class lists before SB3's base."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise

from regmpc.common.reporting import episode_row
from regmpc.regmpc.diagnostics import episode_diagnostics, observation_groups


class TrainingSteps:
    """Chooses each training action, collects each env's steps of the running episode
    (``_episode_log``) and turns a finished one into a row of ``episode_history``."""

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
    _last_obs: Any
    _plan_state: Any
    action_space: Any
    seconds_spent: dict[str, float]

    def _ensure_episode_log(self, n_envs: int) -> None:
        if len(self._episode_log) != n_envs:
            keys = ("imagined_return", "plan_seconds", "planning_gain", "plan_spread", "rewards")
            self._episode_log = [{key: [] for key in keys} for _ in range(n_envs)]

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
        for key in [*diagnostics, "planning_gain", "plan_spread"]:
            if key in row and not isinstance(row[key], list):  # the per-observation lists stay in episode_history
                self.logger.record(f"diagnostics/{key}", row[key])

    def _sample_action(
        self, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.n_model_fits == 0:
            env_actions = np.array([self.action_space.sample() for _ in range(n_envs)])
        else:
            assert self._last_obs is not None
            env_actions, self._plan_state = self.policy.predict(
                self._last_obs,  # type: ignore[arg-type]
                state=self._plan_state,
                episode_start=self._last_episode_starts,
                deterministic=False,
            )
            info = self.policy.last_plan_info
            self.seconds_spent["planning"] += info["plan_seconds"]
            self._ensure_episode_log(n_envs)
            gain = info.get("planning_gain")
            for env_index, log in enumerate(self._episode_log):
                log["imagined_return"].append(float(info["imagined_return"][env_index]))
                log["plan_seconds"].append(info["plan_seconds"])
                log["planning_gain"].append(float("nan") if gain is None else float(gain[env_index]))
                log["plan_spread"].append(float(info["spread"][env_index]) if "spread" in info else float("nan"))
        scaled_actions = self.policy.scale_action(env_actions)
        if action_noise is not None and self.n_model_fits > 0:  # exploration around the plan
            scaled_actions = np.clip(scaled_actions + action_noise(), -1.0, 1.0)
        return self.policy.unscale_action(scaled_actions), scaled_actions
