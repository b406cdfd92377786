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
from regmpc.models import DenoisingAutoencoder, GaussianDensity, ProbabilisticDynamics, WindowRegularizer
from regmpc.models.propagation import check_propagation, particle_step
from regmpc.planning import (
    PLANNERS,
    AdamPlanner,
    CEMPlanner,
    ICEMPlanner,
    MPPIPlanner,
    Objective,
    Planner,
    RandomShootingPlanner,
    TrajectoryObjective,
)
from regmpc.planning.objective import ParticleObjective, RewardFn, TerminationFn

REGULARIZERS = ("dae", "gaussian", "none")
# Per-planner defaults for the shared keywords (None there): (iterations, population, elites).
PLANNER_DEFAULTS = {
    "cem": (5, 500, 50),
    "adam": (10, 500, 50),  # population and elites of the optional CEM iterations before Adam
    "mppi": (5, 500, 50),
    "random": (1, 500, 50),
    "icem": (3, 300, 10),
}


def make_regularizer(
    name: str,
    obs_dim: int,
    act_dim: int,
    window: int,
    hidden_sizes: Sequence[int],
    noise_std: float,
    stop_gradient: bool,
    activation: type[nn.Module],
) -> WindowRegularizer | None:
    if name == "dae":
        return DenoisingAutoencoder(obs_dim, act_dim, window, hidden_sizes, noise_std, stop_gradient, activation)
    if name == "gaussian":
        return GaussianDensity(obs_dim, act_dim, window)
    if name == "none":
        return None
    raise ValueError(f"Unknown regularizer {name!r}; choose one of {', '.join(REGULARIZERS)}.")


def make_planner(
    name: str,
    population_size: int | None,
    n_elites: int | None,
    iterations: int | None,
    cem_momentum: float,
    planner_lr: float,
    n_restarts: int,
    cem_init_iterations: int,
    mppi_temperature: float = 1.0,
    mppi_noise_std: float = 0.5,
    icem_beta: float = 2.0,
    icem_decay: float = 1.25,
    icem_keep_elites: float = 0.3,
) -> Planner:
    if name not in PLANNERS:
        raise ValueError(f"Unknown planner {name!r}; choose one of {', '.join(PLANNERS)}.")
    default_iterations, default_population, default_elites = PLANNER_DEFAULTS[name]
    iterations = default_iterations if iterations is None else iterations
    population_size = default_population if population_size is None else population_size
    n_elites = default_elites if n_elites is None else n_elites
    if name == "icem":
        return ICEMPlanner(population_size, n_elites, iterations, icem_beta, icem_decay, icem_keep_elites, cem_momentum)
    if name == "cem":
        return CEMPlanner(population_size, n_elites, iterations, cem_momentum)
    if name == "mppi":
        return MPPIPlanner(population_size, iterations, mppi_temperature, mppi_noise_std)
    if name == "random":
        return RandomShootingPlanner(population_size)
    cem = CEMPlanner(population_size, n_elites, max(cem_init_iterations, 1), cem_momentum)
    return AdamPlanner(planner_lr, iterations, n_restarts, cem_init_iterations, cem)


def shift_one_step(sequences: torch.Tensor) -> torch.Tensor:
    """(..., H, A) -> the same sequences advanced one step along H, a zero action appended."""
    return torch.cat([sequences[..., 1:, :], torch.zeros_like(sequences[..., :1, :])], dim=-2)


class MPCPolicy(BasePolicy):
    """Model-predictive control with a learned model and a regularised planning objective.

    At every call it optimises an action sequence of ``horizon`` steps from each observation and
    returns the first action. The warm-start plan travels in ``predict``'s ``state``: a tuple whose
    first array (n_envs, horizon, action_dim) holds scaled actions in [-1, 1], already shifted by
    one step (iCEM adds its kept elites, (n_envs, K, horizon, action_dim)); rows whose
    ``episode_start`` is true start again from zeros.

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
        self.net_arch = list(net_arch) if net_arch is not None else [200, 200, 200]
        self.dae_net_arch = list(dae_net_arch) if dae_net_arch is not None else list(self.net_arch)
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
        self.dynamics = ProbabilisticDynamics(obs_dim, act_dim, self.net_arch, ensemble_size, reward_fn is None, activation_fn)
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

    def objective(self, start_obs: torch.Tensor) -> Objective:
        """The regularised objective over scaled action sequences from ``start_obs`` (B, O).

        A single network plans on its mean prediction; an ensemble propagates ``n_particles``
        particles per candidate (``propagation``) and the objective averages over them.
        """
        single_mean = self.ensemble_size == 1 and self.propagation == "expectation"
        step = self.dynamics.mean_step() if single_mean else particle_step(self.dynamics, self.propagation, self.n_particles)
        objective = TrajectoryObjective(
            start_obs, step, self.reward_fn, self.termination_fn, self.regularizer, self.reg_weight, self.env_action
        )
        return ParticleObjective(objective, self.n_particles) if self.n_particles > 1 else objective

    def plan(
        self, obs: torch.Tensor, initial_plan: torch.Tensor, previous_elites: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        """Optimise plans for a batch of observations.

        :param obs: (B, O) float32 observations.
        :param initial_plan: (B, H, A) scaled warm-start plans.
        :param previous_elites: (B, K, H, A) the last step's elites, shifted (iCEM only; else ignored).
        :return: plans (B, H, A) and info: ``imagined_rewards`` (B, H) and ``imagined_return`` (B,)
            of the plan without penalty,
            ``penalty`` (B,) or None, ``failed`` (B,), ``plan_seconds`` and, for iCEM, ``elites``.
        """
        started = time.perf_counter()
        objective = self.objective(obs)
        low, high = -torch.ones(self.act_dim, device=obs.device), torch.ones(self.act_dim, device=obs.device)
        if isinstance(self.planner, ICEMPlanner):
            plan, info = self.planner.plan(objective, initial_plan, low, high, previous_elites)
        else:
            plan, info = self.planner.plan(objective, initial_plan, low, high)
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

    def initial_plans(
        self, state: tuple[np.ndarray, ...] | None, episode_start: np.ndarray | None, n_obs: int
    ) -> torch.Tensor:
        """Warm starts (n_obs, H, A) from ``predict``'s state; zeros where there is none or an episode starts."""
        return self._state_tensor(state, 0, episode_start, (n_obs, self.horizon, self.act_dim), "plans")

    def previous_elites(
        self, state: tuple[np.ndarray, ...] | None, episode_start: np.ndarray | None, n_obs: int
    ) -> torch.Tensor | None:
        """iCEM's carried elites (n_obs, K, H, A) from ``predict``'s state, or None.

        Where an episode starts they become zero plans, the same as the reset warm start.
        """
        if not isinstance(self.planner, ICEMPlanner) or state is None or len(state) < 2:
            return None
        shape = (n_obs, self.planner.n_kept, self.horizon, self.act_dim)
        return self._state_tensor(state, 1, episode_start, shape, "iCEM elites")

    def _state_tensor(
        self,
        state: tuple[np.ndarray, ...] | None,
        index: int,
        episode_start: np.ndarray | None,
        shape: tuple[int, ...],
        what: str,
    ) -> torch.Tensor:
        if state is None:
            return torch.zeros(shape, device=self.device)
        values = np.asarray(state[index], dtype=np.float32)
        if values.shape != shape:
            raise ValueError(
                f"state holds {what} of shape {values.shape}, expected {shape} (n_envs first): "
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
            step and, for iCEM, its elites (n_envs, K, H, A) shifted the same way.
        """
        self.set_training_mode(False)
        obs_tensor, vectorized = self.obs_to_tensor(observation)
        assert isinstance(obs_tensor, torch.Tensor), "MPCPolicy supports Box observations only"
        obs_tensor = obs_tensor.float().reshape(-1, self.obs_dim)
        initial = self.initial_plans(state, episode_start, obs_tensor.shape[0])
        elites = self.previous_elites(state, episode_start, obs_tensor.shape[0])
        with torch.no_grad():
            plan, info = self.plan(obs_tensor, initial, elites)
        self.last_plan_info = info
        actions = plan[:, 0].cpu().numpy()
        if not deterministic and self.exploration_noise_std > 0:
            actions = np.clip(actions + self.exploration_noise_std * np.random.randn(*actions.shape), -1.0, 1.0)
        actions = self.unscale_action(actions).reshape((-1, *self.action_space.shape))  # type: ignore[misc]
        next_state: tuple[np.ndarray, ...] = (shift_one_step(plan).cpu().numpy(),)
        if "elites" in info:
            next_state += (shift_one_step(info["elites"]).cpu().numpy(),)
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

        :return: ``model_nll``, ``model_val_mse``, ``model_seconds`` and, with a regulariser,
            ``regularizer_loss`` and ``regularizer_seconds``.
        """
        data = {key: value.to(self.device) for key, value in replay_buffer.transitions().items()}
        model_metrics = self.dynamics.fit(
            data["observations"],
            data["actions"],
            data["next_observations"],
            data["rewards"],
            epochs=epochs,
            batch_size=batch_size,
            learning_rate=learning_rate,
            val_fraction=val_fraction,
            progress=progress,
        )
        metrics = {f"model_{key}": value for key, value in model_metrics.items()}
        if self.regularizer is not None:
            windows = replay_buffer.windows(self.dae_window)
            if len(windows) > 0:
                reg_metrics = self.regularizer.fit(
                    windows.to(self.device),
                    epochs=epochs if regularizer_epochs is None else regularizer_epochs,
                    batch_size=batch_size,
                    learning_rate=learning_rate,
                    progress=progress,
                )
                metrics.update({f"regularizer_{key}": value for key, value in reg_metrics.items()})
        return metrics


MlpPolicy = MPCPolicy
