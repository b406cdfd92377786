"""The MPC policy: builds the dynamics model, the regulariser and the planner from its settings, and
plans at every call. ``predict``'s state is packed by :mod:`regmpc.regmpc.plan_state`. Fitting and
planning flush subnormal floats to zero (:mod:`regmpc.common.denormals`): on a CPU they would slow
a product a hundredfold, and the SiLU networks make them."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule

from regmpc.common.buffers import EpisodeReplayBuffer
from regmpc.common.checks import MAX_PLANNING_ROWS, check_integer, check_number
from regmpc.common.denormals import flush_denormals
from regmpc.common.types import History, RewardFn, TerminationFn
from regmpc.models import Dynamics, WindowRegularizer, make_dynamics, make_regularizer
from regmpc.models.frozen import check_dtype_name, resolve_planning_dtype
from regmpc.models.training import resolve_fit_dtype
from regmpc.planning import Objective, Planner, TrajectoryObjective, make_planner
from regmpc.planning.objective import SPREAD_MEASURES, ParticleObjective
from regmpc.regmpc.plan_state import PlanState, PlanStateLayout


def observation_seed(planning_seed: int, observations: torch.Tensor) -> int:
    """A 64-bit seed from ``planning_seed`` and the bytes of ``observations`` (B, O): the same
    observation plans from the same draws, and the steps of an episode from fresh ones (a seed of the
    planning seed alone would replay one set of candidates, restarts and particles at every step,
    which costs a sampling planner much of its return: benchmarks/LOG.md, "What deterministic=True
    replayed").
    """
    digest = hashlib.blake2b(f"{planning_seed}|".encode(), digest_size=8)
    digest.update(observations.detach().cpu().numpy().tobytes())
    return int.from_bytes(digest.digest(), "little")


@dataclass(frozen=True)
class MPCSettings:
    """Everything the policy plans with; documented, with defaults, on :class:`regmpc.RegularizedMPC`."""

    planner: str
    planner_kwargs: dict[str, Any] | None
    horizon: int
    regularizer: str
    reg_weight: float
    regularizer_kwargs: dict[str, Any] | None
    dynamics: str
    dynamics_kwargs: dict[str, Any] | None
    n_particles: int
    propagation: str
    planning_dtype: str = "auto"
    fit_dtype: str = "auto"
    planning_compile: bool = False
    exploration_bonus: float = 0.0
    exploration_measure: str = "state_spread"
    reward_fn: RewardFn | None = field(default=None, compare=False)
    termination_fn: TerminationFn | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        check_integer("horizon", self.horizon)
        check_integer("n_particles", self.n_particles)
        check_number("reg_weight", self.reg_weight, low=0)
        check_number("exploration_bonus", self.exploration_bonus, low=0)
        if self.exploration_bonus and (self.n_particles < 2 or self.propagation == "expectation"):
            raise ValueError(
                f"exploration_bonus rewards the spread of a candidate's particles, which needs n_particles >= 2 and "
                f"propagation 'ts_inf' or 'ts1' (got n_particles={self.n_particles}, propagation={self.propagation!r}); "
                "use an ensemble, e.g. dynamics_kwargs={'ensemble_size': 5}, n_particles=5, propagation='ts_inf'."
            )
        if self.exploration_measure not in SPREAD_MEASURES:
            raise ValueError(
                f"exploration_measure must be one of {SPREAD_MEASURES} (what exploration_bonus rewards the spread of), "
                f"got {self.exploration_measure!r:.100}."
            )
        for name in ("planner", "regularizer", "dynamics", "propagation"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"{name} must be a name (a string), got {getattr(self, name)!r:.100}.")
        for name in ("planner_kwargs", "regularizer_kwargs", "dynamics_kwargs"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), dict):
                raise ValueError(f"{name} must be a dict of keywords or None, got {getattr(self, name)!r:.100}.")
        check_dtype_name("planning_dtype", self.planning_dtype)
        check_dtype_name("fit_dtype", self.fit_dtype)
        if not isinstance(self.planning_compile, bool):
            raise ValueError(f"planning_compile must be True or False, got {self.planning_compile!r:.100}.")

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(item.name for item in fields(cls))


# The settings a built policy reads at every planning step: changing them on a built agent takes effect.
LIVE_SETTINGS = ("reg_weight", "n_particles", "propagation", "exploration_bonus", "exploration_measure")

Result = TypeVar("Result")
_ONE_AT_A_TIME = threading.RLock()


def one_at_a_time(method: Callable[..., Result]) -> Callable[..., Result]:
    """Run ``method`` under one process-wide lock: planning and fitting share a policy's planning
    generator and torch's process-wide denormal mode, so calls from several threads would see each
    other's draws (concurrent deterministic predicts then differ from sequential ones)."""

    @functools.wraps(method)
    def locked(*args: Any, **kwargs: Any) -> Result:
        with _ONE_AT_A_TIME:
            return method(*args, **kwargs)

    return locked


_OWN: Any = object()  # "the policy's own" for plan()'s overrides, where None means "none"


class MPCPolicy(BasePolicy):
    """Model-predictive control with a learned model and a regularised planning objective.

    At every call it optimises an action sequence of ``horizon`` steps from each observation and
    returns the first action; the plan, the planner's kept sequences and the model's history
    travel to the next call in ``predict``'s state (see :mod:`regmpc.regmpc.plan_state`).

    :param settings: what to build and how to plan (:class:`MPCSettings`).
    """

    action_low: torch.Tensor
    action_high: torch.Tensor
    dynamics: Dynamics
    regularizer: WindowRegularizer | None

    def __init__(
        self, observation_space: spaces.Space, action_space: spaces.Space, lr_schedule: Schedule, settings: MPCSettings
    ):
        super().__init__(observation_space, action_space, squash_output=True)
        assert isinstance(observation_space, spaces.Box) and isinstance(action_space, spaces.Box)
        self.settings = settings
        self.register_buffer("action_low", torch.as_tensor(action_space.low, dtype=torch.float32), persistent=False)
        self.register_buffer("action_high", torch.as_tensor(action_space.high, dtype=torch.float32), persistent=False)
        self.obs_dim, self.act_dim = int(np.prod(observation_space.shape)), int(np.prod(action_space.shape))
        learn_reward = settings.reward_fn is None
        self.dynamics = make_dynamics(settings.dynamics, self.obs_dim, self.act_dim, learn_reward, settings.dynamics_kwargs)
        self.regularizer = make_regularizer(settings.regularizer, self.obs_dim, self.act_dim, settings.regularizer_kwargs)
        self.planner = make_planner(settings.planner, settings.planner_kwargs)
        if self.regularizer is not None and self.regularizer.window > settings.horizon:
            raise ValueError(
                f"The regulariser's window ({self.regularizer.window} steps) is longer than the horizon ({settings.horizon}): "
                "no window would fit in a plan and the penalty would always be zero. Use a window <= horizon."
            )
        self._check_particles(settings)
        self.state_layout = PlanStateLayout(
            settings.horizon, self.obs_dim, self.act_dim, self.planner.n_kept, self.dynamics.history_length(settings.horizon)
        )
        device = self.action_low.device
        self.planning_dtype = resolve_planning_dtype(settings.planning_dtype, device, settings.planning_compile)
        self.fit_dtype = resolve_fit_dtype(settings.fit_dtype, device)
        self.last_plan_info: dict[str, Any] = {}
        self.planning_seed: int | None = None
        self.generator: torch.Generator | None = None

    def _check_particles(self, settings: MPCSettings) -> None:
        """Fails here, not at the first plan, when the particles do not fit the model or the planning step."""
        if self.planner.candidates * settings.n_particles > MAX_PLANNING_ROWS:
            raise ValueError(
                f"{self.planner.candidates} candidates x {settings.n_particles} particles would put "
                f"{self.planner.candidates * settings.n_particles} rows through the model per planning step; "
                f"at most {MAX_PLANNING_ROWS} are planned with (a smaller population or fewer particles)."
            )
        self.dynamics.planning_step(self._empty_history(1), settings.n_particles, settings.propagation)

    def change_settings(self, **changes: Any) -> None:
        """Plan from now on with ``changes`` (names in :data:`LIVE_SETTINGS`), checked as at construction.

        :raises ValueError: a name outside :data:`LIVE_SETTINGS` (what the built networks, the planner or the
            plan state's layout depend on), or a value the constructor would refuse.
        """
        fixed = sorted(set(changes) - set(LIVE_SETTINGS))
        if fixed:
            raise ValueError(
                f"{', '.join(fixed)} cannot change once the policy is built (its networks, planner and plan state were "
                f"made for them); these can: {', '.join(LIVE_SETTINGS)}. Make a new agent, or pass the setting to load()."
            )
        settings = dataclasses.replace(self.settings, **changes)
        self._check_particles(settings)
        self.settings = settings

    def seed_planning(self, seed: int | None) -> None:
        """Own a generator for every random draw of planning, seeded with ``seed`` (None: draw from
        torch's global generator, as an unseeded SB3 agent does)."""
        self.planning_seed = seed
        self.generator = None if seed is None else torch.Generator(device=self.action_low.device).manual_seed(seed)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "settings": self.settings}

    # ----------------------------------------------------------------------------- planning
    def env_action(self, scaled_action: torch.Tensor) -> torch.Tensor:
        """Scaled actions in [-1, 1] -> the environment's units."""
        return self.action_low + (scaled_action + 1.0) * 0.5 * (self.action_high - self.action_low)

    def _empty_history(self, n_obs: int) -> History | None:
        if not self.dynamics.history_length(self.settings.horizon):
            return None
        empty = torch.zeros(n_obs, 0, self.obs_dim, device=self.action_low.device)
        return empty, torch.zeros(n_obs, 0, self.act_dim, device=empty.device), empty[..., 0].bool()

    def objective(
        self,
        start_obs: torch.Tensor,
        history: History | None = None,
        reg_weight: float | None = None,
        regularizer: WindowRegularizer | None = _OWN,
        exploring: bool = False,
    ) -> Objective:
        """The regularised objective over scaled action sequences from ``start_obs`` (B, O).

        :param history: the recent past a model with memory is warmed up on (None: a fresh start).
        :param reg_weight: the penalty weight (default: the policy's ``reg_weight``).
        :param regularizer: another regulariser, or None for no penalty (default: the policy's).
        :param exploring: add the ``exploration_bonus`` (a training plan's; evaluations plan without it).
        """
        settings = self.settings
        if history is None:
            history = self._empty_history(start_obs.shape[0])
        step = self.dynamics.planning_step(
            history, settings.n_particles, settings.propagation, self.generator, self.planning_dtype
        )
        regularizer = self.regularizer if regularizer is _OWN else regularizer
        objective = TrajectoryObjective(
            start_obs,
            step,
            settings.reward_fn,
            settings.termination_fn,
            None if regularizer is None else regularizer.planning_penalty(self.planning_dtype),
            settings.reg_weight if reg_weight is None else reg_weight,
            self.env_action,
            compile=settings.planning_compile,
        )
        if settings.n_particles == 1:
            return objective
        bonus = settings.exploration_bonus if exploring else 0.0
        scale = getattr(self.dynamics, "observation_std", None)
        return ParticleObjective(objective, settings.n_particles, bonus, scale, settings.exploration_measure)

    @one_at_a_time
    @flush_denormals()
    def plan(
        self,
        obs: torch.Tensor,
        initial_plan: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        history: History | None = None,
        reg_weight: float | None = None,
        regularizer: WindowRegularizer | None = _OWN,
        planner: Planner | None = None,
        exploring: bool = False,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        """Optimise plans for a batch of observations.

        :param obs: (B, O) float32 observations.
        :param initial_plan: (B, H, A) scaled warm-start plans.
        :param previous_elites: (B, K, H, A) the last step's elites, shifted (planners with ``n_kept``).
        :param history: the recent past a model with memory is warmed up on (else ignored).
        :param reg_weight, regularizer: as in :meth:`objective`; ``planner``: another planner
            (default: the policy's). None of them changes the policy.
        :param exploring: as in :meth:`objective`.
        :return: plans (B, H, A) and info: ``imagined_rewards`` (B, H) and ``imagined_return`` (B,)
            of the plan without penalty, ``penalty`` (B,) or None, ``trajectory`` (B, H + 1, O),
            ``failed`` (B,), ``plan_seconds``, the planner's ``iteration_best`` (iterations, B) with
            ``planning_gain`` (B,), its last minus its first (the objective the iterations added),
            for iCEM ``elites``, and with an exploration bonus the plan's particles' ``spread`` (B,).
        """
        started = time.perf_counter()
        objective = self.objective(obs, history, reg_weight, regularizer, exploring)
        low, high = -torch.ones(self.act_dim, device=obs.device), torch.ones(self.act_dim, device=obs.device)
        plan, info = (planner or self.planner).plan(objective, initial_plan, low, high, previous_elites, self.generator)
        best = info.get("iteration_best")
        if best is not None and len(best) > 0:
            info["planning_gain"] = best[-1] - best[0]
        with torch.no_grad():
            _, evaluation = objective(plan.unsqueeze(1))
        info.update(
            imagined_rewards=evaluation["rewards"][:, 0],
            imagined_return=evaluation["rewards"].sum(-1)[:, 0],
            penalty=None if evaluation["penalty"] is None else evaluation["penalty"][:, 0],
            plan_seconds=time.perf_counter() - started,
            trajectory=evaluation["observations"][:, 0],
        )
        if "spread" in evaluation:  # planned with an exploration bonus
            info["spread"] = evaluation["spread"][:, 0]
        return plan, info

    @one_at_a_time
    @flush_denormals()
    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray,
        state: PlanState | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, PlanState]:
        """Plan for one observation or a batch (n_envs, O) and return the first actions.

        With a planning seed (the agent's ``seed``), ``deterministic=True`` draws from the generator
        seeded with the planning seed and the observation's bytes, so the same observation and state
        give the same action, as for any SB3 agent, while successive steps of an episode see fresh
        draws (one set of draws replayed at every step cost a Reacher agent much of its return:
        see :func:`observation_seed`);
        ``deterministic=False`` continues one reproducible stream and plans with the ``exploration_bonus``
        (training's plans; ``deterministic=True``, an evaluation's, without it). (Exploration noise is the agent's
        ``action_noise``, added during training as SB3 does.) Calls from several threads plan one at
        a time (see :func:`one_at_a_time`), so they give the actions the same calls made in turn do.

        :return: actions in the environment's units, and the next state (see :mod:`regmpc.regmpc.plan_state`).
        """
        self.set_training_mode(False)
        obs_tensor, vectorized = self.obs_to_tensor(observation)
        assert isinstance(obs_tensor, torch.Tensor), "MPCPolicy supports Box observations only"
        obs_tensor = obs_tensor.float().reshape(-1, self.obs_dim)
        if obs_tensor.shape[0] == 0:
            raise ValueError(f"predict got an empty batch of observations {np.shape(observation)}; give at least one.")
        inputs = self.state_layout.unpack(state, episode_start, obs_tensor.shape[0], self.device)
        if deterministic and self.generator is not None:
            self.generator.manual_seed(observation_seed(self.planning_seed, obs_tensor))  # type: ignore[arg-type]
        with torch.no_grad():
            plan, info = self.plan(
                obs_tensor, inputs.initial_plans, inputs.previous_elites, inputs.history, exploring=not deterministic
            )
        self.last_plan_info = info
        scaled_actions = plan[:, 0].cpu().numpy()
        actions = self.unscale_action(scaled_actions).reshape((-1, *self.action_space.shape))  # type: ignore[misc]
        executed = torch.as_tensor(scaled_actions, device=self.device)
        next_state = self.state_layout.pack(plan, info.get("elites"), inputs.history, obs_tensor, executed)
        if not vectorized:
            actions = actions.squeeze(axis=0)
        return actions, next_state

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> torch.Tensor:
        assert isinstance(observation, torch.Tensor), "MPCPolicy supports Box observations only"
        initial = torch.zeros((observation.shape[0], self.settings.horizon, self.act_dim), device=self.device)
        plan, _ = self.plan(observation.float().reshape(-1, self.obs_dim), initial, exploring=not deterministic)
        return plan[:, 0]

    # ----------------------------------------------------------------------------- learning
    @one_at_a_time
    @flush_denormals()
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
        model_metrics = self.dynamics.fit_buffer(
            replay_buffer, epochs, batch_size, learning_rate, val_fraction, progress, self.fit_dtype
        )
        metrics = {f"model_{key}": value for key, value in model_metrics.items()}
        if self.regularizer is not None:
            pair_windows = replay_buffer.windows(self.regularizer.window)
            if len(pair_windows) > 0:
                reg_metrics = self.regularizer.fit(
                    pair_windows.to(self.device),
                    epochs=epochs if regularizer_epochs is None else regularizer_epochs,
                    batch_size=batch_size,
                    learning_rate=learning_rate,
                    progress=progress,
                    matmul_dtype=self.fit_dtype,
                )
                metrics.update({f"regularizer_{key}": value for key, value in reg_metrics.items()})
        return metrics


MlpPolicy = MPCPolicy
