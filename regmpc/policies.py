"""The MPC policy: owns the dynamics model, the regulariser and the planner, and plans at every call."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from regmpc.buffers import EpisodeReplayBuffer
from regmpc.components import make_dynamics, make_planner, make_regularizer
from regmpc.models.propagation import check_propagation, particle_step
from regmpc.models.recurrent import RecurrentDynamics, RecurrentPlanningStep
from regmpc.planning import Objective, TrajectoryObjective
from regmpc.planning.objective import ParticleObjective, RewardFn, TerminationFn

History = tuple[torch.Tensor, torch.Tensor, torch.Tensor]
"""A recurrent model's recent past per env: observations (B, K, O), scaled actions (B, K, A) and
valid (B, K) bool (False before the episode started), oldest first."""


def shift_one_step(sequences: torch.Tensor) -> torch.Tensor:
    """(..., H, A) -> the same sequences advanced one step along H, a zero action appended."""
    return torch.cat([sequences[..., 1:, :], torch.zeros_like(sequences[..., :1, :])], dim=-2)


def advance_history(history: History, obs: torch.Tensor, action: torch.Tensor) -> History:
    """Drop the oldest step and append (``obs`` (B, O), ``action`` (B, A)) as the newest, valid."""
    past_obs, past_actions, valid = history
    return (
        torch.cat([past_obs[:, 1:], obs[:, None]], dim=1),
        torch.cat([past_actions[:, 1:], action[:, None]], dim=1),
        torch.cat([valid[:, 1:], torch.ones_like(valid[:, :1])], dim=1),
    )


class MPCPolicy(BasePolicy):
    """Model-predictive control with a learned model and a regularised planning objective.

    At every call it optimises an action sequence of ``horizon`` steps from each observation and
    returns the first action. The warm-start plan travels in ``predict``'s ``state``: a tuple whose
    first array (n_envs, horizon, action_dim) holds scaled actions in [-1, 1], already shifted by
    one step; iCEM adds its kept elites (n_envs, K, horizon, action_dim); a recurrent model adds the
    recent history its LSTM is warmed up on (see :data:`History`, as arrays). Rows whose
    ``episode_start`` is true start again from zeros and an empty history.

    The settings are documented on :class:`regmpc.RegularizedMPC`, which passes them here.
    """

    action_low: torch.Tensor
    action_high: torch.Tensor

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: Sequence[int] | None = None,
        dae_net_arch: Sequence[int] | None = None,
        activation_fn: type[nn.Module] = nn.SiLU,
        dynamics: str = "probabilistic",
        recurrent_window: int = 50,
        recurrent_scaling: str = "derivative",
        ensemble_size: int = 1,
        reward_fn: RewardFn | None = None,
        termination_fn: TerminationFn | None = None,
        regularizer: str = "dae",
        reg_weight: float = 0.1,
        dae_window: int = 1,
        dae_noise_std: float = 0.1,
        dae_stop_gradient: bool = False,
        planner: str = "cem",
        horizon: int = 30,
        population_size: int | None = None,
        n_elites: int | None = None,
        planner_iterations: int | None = None,
        cem_momentum: float = 0.1,
        planner_lr: float = 0.1,
        n_restarts: int = 5,
        cem_init_iterations: int = 0,
        mppi_temperature: float = 1.0,
        mppi_noise_std: float = 0.5,
        icem_beta: float = 2.0,
        icem_decay: float = 1.25,
        icem_keep_elites: float = 0.3,
        exploration_noise_std: float = 0.0,
        n_particles: int = 1,
        propagation: str = "expectation",
    ) -> None:
        super().__init__(observation_space, action_space, squash_output=True)
        check_propagation(propagation, n_particles, ensemble_size)
        self.n_particles, self.propagation = n_particles, propagation
        assert isinstance(observation_space, spaces.Box) and isinstance(action_space, spaces.Box)
        if horizon < 1:
            raise ValueError(f"horizon must be at least 1, got {horizon}.")
        if recurrent_window < 2:
            raise ValueError(f"recurrent_window must be at least 2 steps, got {recurrent_window}.")
        self.dynamics_name, self.recurrent_window, self.recurrent_scaling = dynamics, recurrent_window, recurrent_scaling
        default_arch = [80] if dynamics == "recurrent" else [200, 200, 200]
        self.net_arch = list(net_arch) if net_arch is not None else default_arch
        if dae_net_arch is None:  # the model's own widths (the paper's choice); an LSTM's do not carry over
            dae_net_arch = [200, 200, 200] if dynamics == "recurrent" else self.net_arch
        self.dae_net_arch = list(dae_net_arch)
        self.activation_fn = activation_fn
        self.ensemble_size = ensemble_size
        self.reward_fn, self.termination_fn = reward_fn, termination_fn
        self.regularizer_name, self.reg_weight = regularizer, reg_weight
        self.dae_window, self.dae_noise_std, self.dae_stop_gradient = dae_window, dae_noise_std, dae_stop_gradient
        self.planner_name, self.horizon = planner, horizon
        self.planner_settings = dict(
            population_size=population_size,
            n_elites=n_elites,
            iterations=planner_iterations,
            cem_momentum=cem_momentum,
            planner_lr=planner_lr,
            n_restarts=n_restarts,
            cem_init_iterations=cem_init_iterations,
            mppi_temperature=mppi_temperature,
            mppi_noise_std=mppi_noise_std,
            icem_beta=icem_beta,
            icem_decay=icem_decay,
            icem_keep_elites=icem_keep_elites,
        )
        self.exploration_noise_std = exploration_noise_std

        obs_dim, act_dim = int(np.prod(observation_space.shape)), int(np.prod(action_space.shape))
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.dynamics = make_dynamics(
            dynamics, obs_dim, act_dim, self.net_arch, ensemble_size, reward_fn is None, activation_fn, recurrent_scaling
        )
        # The LSTM is warmed up on this many past steps, so warm-up plus imagined rollout spans
        # about one training window (the lengths it was trained on).
        self.history_length = max(1, recurrent_window - horizon) if dynamics == "recurrent" else 0
        self.regularizer = make_regularizer(
            regularizer, obs_dim, act_dim, dae_window, self.dae_net_arch, dae_noise_std, dae_stop_gradient, activation_fn
        )
        self.planner = make_planner(planner, **self.planner_settings)  # type: ignore[arg-type]
        self.register_buffer("action_low", torch.as_tensor(action_space.low, dtype=torch.float32), persistent=False)
        self.register_buffer("action_high", torch.as_tensor(action_space.high, dtype=torch.float32), persistent=False)
        self.last_plan_info: dict[str, Any] = {}

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            dae_net_arch=self.dae_net_arch,
            activation_fn=self.activation_fn,
            dynamics=self.dynamics_name,
            recurrent_window=self.recurrent_window,
            recurrent_scaling=self.recurrent_scaling,
            ensemble_size=self.ensemble_size,
            reward_fn=self.reward_fn,
            termination_fn=self.termination_fn,
            regularizer=self.regularizer_name,
            reg_weight=self.reg_weight,
            dae_window=self.dae_window,
            dae_noise_std=self.dae_noise_std,
            dae_stop_gradient=self.dae_stop_gradient,
            planner=self.planner_name,
            horizon=self.horizon,
            planner_iterations=self.planner_settings["iterations"],
            exploration_noise_std=self.exploration_noise_std,
            n_particles=self.n_particles,
            propagation=self.propagation,
            **{k: v for k, v in self.planner_settings.items() if k != "iterations"},
        )
        return data

    # ----------------------------------------------------------------------------- planning
    def env_action(self, scaled_action: torch.Tensor) -> torch.Tensor:
        """Scaled actions in [-1, 1] -> the environment's units."""
        return self.action_low + (scaled_action + 1.0) * 0.5 * (self.action_high - self.action_low)

    def objective(self, start_obs: torch.Tensor, history: History | None = None) -> Objective:
        """The regularised objective over scaled action sequences from ``start_obs`` (B, O).

        A single network plans on its mean prediction; an ensemble propagates ``n_particles``
        particles per candidate (``propagation``) and the objective averages over them; a recurrent
        model starts every rollout from its LSTM state after ``history`` (none: a fresh state).
        """
        if isinstance(self.dynamics, RecurrentDynamics):
            if history is None:
                empty = start_obs.new_zeros(start_obs.shape[0], 0, self.obs_dim)
                history = (empty, start_obs.new_zeros(start_obs.shape[0], 0, self.act_dim), empty[..., 0].bool())
            step: Any = RecurrentPlanningStep(self.dynamics, self.dynamics.warm_state(*history))
        elif self.ensemble_size == 1 and self.propagation == "expectation":
            step = self.dynamics.mean_step()
        else:
            step = particle_step(self.dynamics, self.propagation, self.n_particles)
        objective = TrajectoryObjective(
            start_obs, step, self.reward_fn, self.termination_fn, self.regularizer, self.reg_weight, self.env_action
        )
        return ParticleObjective(objective, self.n_particles) if self.n_particles > 1 else objective

    def plan(
        self,
        obs: torch.Tensor,
        initial_plan: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        history: History | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        """Optimise plans for a batch of observations.

        :param obs: (B, O) float32 observations.
        :param initial_plan: (B, H, A) scaled warm-start plans.
        :param previous_elites: (B, K, H, A) the last step's elites, shifted (planners with ``n_kept``).
        :param history: the recent past a recurrent model is warmed up on (else ignored).
        :return: plans (B, H, A) and info: ``imagined_rewards`` (B, H) and ``imagined_return`` (B,)
            of the plan without penalty,
            ``penalty`` (B,) or None, ``failed`` (B,), ``plan_seconds`` and, for iCEM, ``elites``.
        """
        started = time.perf_counter()
        objective = self.objective(obs, history)
        low, high = -torch.ones(self.act_dim, device=obs.device), torch.ones(self.act_dim, device=obs.device)
        plan, info = self.planner.plan(objective, initial_plan, low, high, previous_elites)
        with torch.no_grad():
            _, evaluation = objective(plan.unsqueeze(1))
        info.update(
            imagined_rewards=evaluation["rewards"][:, 0],
            imagined_return=evaluation["rewards"].sum(-1)[:, 0],
            penalty=None if evaluation["penalty"] is None else evaluation["penalty"][:, 0],
            plan_seconds=time.perf_counter() - started,
            trajectory=evaluation["observations"][:, 0],
        )
        return plan, info

    # ----------------------------------------------------------------------------- predict's state
    def _state_slots(self) -> dict[str, int]:
        """Where each part of ``predict``'s state sits in the tuple."""
        names = ["plans"]
        if self.planner.n_kept:
            names.append("elites")
        if self.history_length:
            names += ["history_obs", "history_actions", "history_valid"]
        return {name: index for index, name in enumerate(names)}

    def initial_plans(
        self, state: tuple[np.ndarray, ...] | None, episode_start: np.ndarray | None, n_obs: int
    ) -> torch.Tensor:
        """Warm starts (n_obs, H, A) from ``predict``'s state; zeros where there is none or an episode starts."""
        return self._state_tensor(state, "plans", episode_start, (n_obs, self.horizon, self.act_dim))

    def previous_elites(
        self, state: tuple[np.ndarray, ...] | None, episode_start: np.ndarray | None, n_obs: int
    ) -> torch.Tensor | None:
        """iCEM's carried elites (n_obs, K, H, A) from ``predict``'s state, or None.

        Where an episode starts they become zero plans, the same as the reset warm start.
        """
        if not self.planner.n_kept or state is None:
            return None
        shape = (n_obs, self.planner.n_kept, self.horizon, self.act_dim)
        return self._state_tensor(state, "elites", episode_start, shape)

    def recent_history(
        self, state: tuple[np.ndarray, ...] | None, episode_start: np.ndarray | None, n_obs: int
    ) -> History | None:
        """A recurrent model's last ``history_length`` steps per env from ``predict``'s state (else None);
        empty (nothing valid) where there is no state or an episode starts."""
        if not self.history_length:
            return None
        steps = self.history_length
        obs = self._state_tensor(state, "history_obs", episode_start, (n_obs, steps, self.obs_dim))
        actions = self._state_tensor(state, "history_actions", episode_start, (n_obs, steps, self.act_dim))
        valid = self._state_tensor(state, "history_valid", episode_start, (n_obs, steps)) > 0.5
        return obs, actions, valid

    def _state_tensor(
        self, state: tuple[np.ndarray, ...] | None, slot: str, episode_start: np.ndarray | None, shape: tuple[int, ...]
    ) -> torch.Tensor:
        slots = self._state_slots()
        if state is None:
            return torch.zeros(shape, device=self.device)
        if len(state) != len(slots):
            raise ValueError(
                f"state has {len(state)} parts, this policy's has {len(slots)} ({', '.join(slots)}): "
                "pass the state this policy returned, or None."
            )
        values = np.asarray(state[slots[slot]], dtype=np.float32)
        if values.shape != shape:
            raise ValueError(
                f"state holds {slot.replace('_', ' ')} of shape {values.shape}, expected {shape} (n_envs first): "
                "pass the state this policy returned for the same number of environments, or None."
            )
        tensor = torch.as_tensor(values, device=self.device).clone()
        if episode_start is not None:
            tensor[torch.as_tensor(np.asarray(episode_start, dtype=bool).reshape(shape[0]), device=self.device)] = 0.0
        return tensor

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Plan for one observation or a batch (n_envs, O) and return the first actions.

        :return: actions in the environment's units, and the next state: the plans shifted by one
            step; for iCEM its elites (n_envs, K, H, A) shifted the same way; for a recurrent model
            the history advanced by this step's observation and executed action.
        """
        self.set_training_mode(False)
        obs_tensor, vectorized = self.obs_to_tensor(observation)
        assert isinstance(obs_tensor, torch.Tensor), "MPCPolicy supports Box observations only"
        obs_tensor = obs_tensor.float().reshape(-1, self.obs_dim)
        n_obs = obs_tensor.shape[0]
        initial = self.initial_plans(state, episode_start, n_obs)
        elites = self.previous_elites(state, episode_start, n_obs)
        history = self.recent_history(state, episode_start, n_obs)
        with torch.no_grad():
            plan, info = self.plan(obs_tensor, initial, elites, history)
        self.last_plan_info = info
        scaled_actions = plan[:, 0].cpu().numpy()
        if not deterministic and self.exploration_noise_std > 0:
            noise = self.exploration_noise_std * np.random.randn(*scaled_actions.shape)
            scaled_actions = np.clip(scaled_actions + noise, -1.0, 1.0).astype(np.float32)
        actions = self.unscale_action(scaled_actions).reshape((-1, *self.action_space.shape))  # type: ignore[misc]
        next_state: tuple[np.ndarray, ...] = (shift_one_step(plan).cpu().numpy(),)
        if self.planner.n_kept:
            next_state += (shift_one_step(info["elites"]).cpu().numpy(),)
        if history is not None:
            executed = torch.as_tensor(scaled_actions, device=self.device)
            next_state += tuple(part.cpu().numpy() for part in advance_history(history, obs_tensor, executed))
        if not vectorized:
            actions = actions.squeeze(axis=0)
        return actions, next_state

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> torch.Tensor:
        assert isinstance(observation, torch.Tensor), "MPCPolicy supports Box observations only"
        initial = torch.zeros((observation.shape[0], self.horizon, self.act_dim), device=self.device)
        plan, _ = self.plan(observation.float().reshape(-1, self.obs_dim), initial)
        return plan[:, 0]

    # ----------------------------------------------------------------------------- learning
    def fit(
        self,
        replay_buffer: EpisodeReplayBuffer,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        regularizer_epochs: int | None = None,
        val_fraction: float = 0.1,
        progress: bool = False,
    ) -> dict[str, float]:
        """Fit the dynamics model and the regulariser on everything in ``replay_buffer``.

        :return: ``model_nll`` (a recurrent model: ``model_train_mse``), ``model_val_mse``,
            ``model_seconds`` and, with a regulariser, ``regularizer_loss`` and ``regularizer_seconds``.
        """
        training = dict(epochs=epochs, batch_size=batch_size, learning_rate=learning_rate, val_fraction=val_fraction)
        if isinstance(self.dynamics, RecurrentDynamics):
            windows = self._recurrent_windows(replay_buffer)
            model_metrics = self.dynamics.fit_windows(
                windows["observations"],
                windows["actions"],
                windows["next_observations"],
                **training,  # type: ignore[arg-type]
                progress=progress,
            )
        else:
            data = {key: value.to(self.device) for key, value in replay_buffer.transitions().items()}
            model_metrics = self.dynamics.fit(
                data["observations"],
                data["actions"],
                data["next_observations"],
                data["rewards"],
                **training,  # type: ignore[arg-type]
                progress=progress,
            )
        metrics = {f"model_{key}": value for key, value in model_metrics.items()}
        if self.regularizer is not None:
            pair_windows = replay_buffer.windows(self.dae_window)
            if len(pair_windows) > 0:
                reg_metrics = self.regularizer.fit(
                    pair_windows.to(self.device),
                    epochs=epochs if regularizer_epochs is None else regularizer_epochs,
                    batch_size=batch_size,
                    learning_rate=learning_rate,
                    progress=progress,
                )
                metrics.update({f"regularizer_{key}": value for key, value in reg_metrics.items()})
        return metrics

    def _recurrent_windows(self, replay_buffer: EpisodeReplayBuffer) -> dict[str, torch.Tensor]:
        """Transition windows of ``recurrent_window`` steps, shorter while no episode is that long."""
        window = self.recurrent_window
        while True:
            windows = replay_buffer.transition_windows(window)
            if len(windows["observations"]) > 0 or window == 1:
                return {key: value.to(self.device) for key, value in windows.items()}
            window = max(1, window // 2)


MlpPolicy = MPCPolicy
