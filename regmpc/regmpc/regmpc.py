"""RegularizedMPC: model-based RL with trajectory optimisation regularised by a denoising autoencoder.

Boney et al., "Regularizing Trajectory Optimization with Denoising Autoencoders", NeurIPS 2019.
"""

from __future__ import annotations

import inspect
import warnings
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule

from regmpc.common.archive import ARCHIVE_MARKER
from regmpc.common.buffers import EpisodeReplayBuffer
from regmpc.common.checks import check_integer
from regmpc.common.mujoco_log import route_mujoco_warnings
from regmpc.common.parts import accepted_keywords, unknown_keywords
from regmpc.common.reporting import EpisodeTable, drop_stdout_table, has_callback
from regmpc.common.rewards import known_reward, named_reward
from regmpc.regmpc.agent_setup import AgentSetup
from regmpc.regmpc.fit_schedule import FitSchedule
from regmpc.regmpc.legacy import LEGACY_NAMES
from regmpc.regmpc.live_settings import LiveSettings
from regmpc.regmpc.policies import MPCPolicy, MPCSettings
from regmpc.regmpc.saving import AgentArchive
from regmpc.regmpc.settings_checks import check_fade, check_training_settings, checked_train_freq
from regmpc.regmpc.shipped import ShippedConfigs
from regmpc.regmpc.training_steps import TrainingSteps
from regmpc.version import __version__

SelfRegularizedMPC = TypeVar("SelfRegularizedMPC", bound="RegularizedMPC")

DEFAULT_EPISODE_LENGTH = 1000


class RegularizedMPC(LiveSettings, AgentSetup, AgentArchive, ShippedConfigs, TrainingSteps, FitSchedule, OffPolicyAlgorithm):  # type: ignore[misc]  # save/load: another format than SB3's
    """Model-predictive control on a learned dynamics model, regularised by a denoising autoencoder.

    Training follows the paper's Algorithm 1: random actions for ``learning_starts`` steps, then
    after every episode (every ``train_freq``) the dynamics model and the regulariser are fitted on all
    data collected so far, and the next episode is played by planning at every step (MPC). The planning objective
    is the imagined return minus ``reg_weight`` times the regulariser's penalty.

    :param policy: "MlpPolicy" / "MPCPolicy" (or the class). An environment id in this position
        with no ``env`` is accepted too: ``RegularizedMPC("HalfCheetah-v5")``.
    :param env: the environment (an id, a gymnasium.Env or a VecEnv). Box observations and actions.
    :param planner: the trajectory optimiser by name: "cem" (cross-entropy method), "adam"
        (gradient-based planning), "mppi", "icem" (Pinneri et al. 2020) or "random" (random
        shooting, the MB-MPC baseline); any planner registered in ``regmpc.planning``.
    :param planner_kwargs: the planner's own settings (population, iterations, learning rate, ...),
        keywords of its class; its defaults for the rest (``regmpc.planning.planner_settings(name)`` lists them).
    :param horizon: planning horizon H in steps (paper: 25 Cartpole/Reacher/Pusher, 30 Half-cheetah, 35 Ant).
    :param regularizer: "dae" (the paper's method), "gaussian" (its baseline) or "none".
    :param reg_weight: penalty weight alpha (>= 0).
    :param reg_weight_warmup: planned episodes over which the penalty weight rises to ``reg_weight``, so the
        first plans may leave the little data there is (exploration the regulariser would forbid): the episode
        planned after the k-th fit plans with ``reg_weight * min(1, k / (reg_weight_warmup + 1))``. 0: the whole
        weight from the first planned episode (the paper).
    :param reg_weight_fade: ``(first, last)`` fits over which the penalty weight falls to 0, for a long run in which
        the regulariser's hold on the data helps early and holds the plans back later: the episode planned after the
        k-th fit plans with ``reg_weight`` times ``(last - k) / (last - first)``, within [0, 1] (the whole weight up to
        the first fit, none from the last). Multiplies ``reg_weight_warmup``'s ramp. None (the default, the paper): no fade.
    :param regularizer_kwargs: the regulariser's settings: ``window`` (pairs per window w),
        ``noise_std`` (DAE noise sigma), ``stop_gradient``, ``hidden_sizes``, ``activation``.
    :param regularizer_epochs: regulariser passes per fit (default: ``model_epochs``).
    :param dynamics: "probabilistic" (the paper's MLP of the state change; an ensemble with
        ``dynamics_kwargs=dict(ensemble_size=5)``) or "recurrent" (an LSTM over the observation
        and action history, for partially observed tasks; needs a known reward).
    :param dynamics_kwargs: the model's settings: ``hidden_sizes``, ``ensemble_size``,
        ``activation``; for "recurrent" ``hidden_sizes`` (its layers), ``window`` and ``scaling``.
    :param n_particles: particles per candidate for an ensemble (PETS: 20).
    :param propagation: "expectation" (the members' mean; a single model's mean), "ts_inf" (each
        particle keeps one member for the whole horizon) or "ts1" (members reshuffled every step).
    :param exploration_bonus: optimism for training plans (``predict(deterministic=False)``; evaluations plan
        without it): each plan's objective gains this times its particles' spread, the variance across a
        candidate's particles of each predicted state in units of the data's spread, averaged over entries and
        summed over the horizon, which grows where an ensemble's members disagree. Needs ``n_particles >= 2`` and
        "ts_inf" or "ts1". 0 (the default, the paper): none.
    :param exploration_measure: what ``exploration_bonus`` rewards the spread of: "state_spread" (the default,
        above) or "return_std", the standard deviation of the particles' predicted returns (reward units, without
        the penalty): an upper confidence bound on what the plan earns.
    :param planning_dtype: what the planning rollouts' networks compute in: "auto" (bfloat16 on a CPU
        with AMX or an AMD CPU's AVX512-BF16 and on a CUDA device with bfloat16, else float32), "float32" or
        "bfloat16". Only the hidden layers change: states, rewards, penalties and the planner's
        statistics stay float32. The recurrent model plans in float32.
    :param fit_dtype: what the fits' matrix products compute in: "auto" (bfloat16 where ``planning_dtype="auto"``
        would choose it, else float32), "float32" or "bfloat16". The networks' weights, Adam's state, the losses and the
        reported validation error stay float32. The recurrent and GP models always fit in float32.
    :param planning_compile: compile the planning rollout with ``torch.compile`` for the iterations of a
        gradient-based planner (Adam), the ones autograd records: one compilation per process (tens of
        seconds; needs a C++ compiler, and plans eagerly with a warning where compiling fails), then plans equal
        up to rounding, faster (BENCHMARKS.md, "Speed of the shipped configs"). Other planners and evaluations run eagerly.
    :param train_freq: how often the model and regulariser are fitted once ``learning_starts`` steps are
        collected, SB3's meaning: ``(n, "episode")``, ``(n, "step")`` or an int n (steps). Default: after every
        episode (the paper), or every episode's step limit with several environments. A fit every 200 steps of
        a 1000-step episode plans the rest of the episode on a model that has seen its start.
    :param model_epochs: passes over all data at every fit ("Epochs": 100-1000 in the paper).
    :param fit_samples: a bound on each fit's work, in samples (transitions x passes), for the model and the
        regulariser alike: a fit over N transitions makes ``min(model_epochs, max(1, fit_samples // N))`` passes
        (``regularizer_epochs`` likewise), so an episode's fitting time stops growing once the data passes
        ``fit_samples / model_epochs`` transitions (until N reaches ``fit_samples``). None: ``model_epochs`` passes always.
    :param learning_rate: Adam learning rate of the dynamics model and the regulariser.
    :param batch_size: minibatch size of that training.
    :param model_val_fraction: share of transitions held out to report the model's validation error.
    :param learning_starts: random steps before the first fit (default: one episode's step limit).
    :param buffer_size: replay capacity in steps.
    :param reward_fn: ``(obs, action, next_obs) -> reward`` in torch, actions in env units; default:
        the environment's own ``torch_reward_functions()`` if it has one, else the function
        registered for its id (``regmpc.common.rewards``), else the model learns the reward (with a warning);
        or the name of a registered one, such as "HalfCheetah-v5/upright" (the reward less a cost for
        pitching past pi/2, for planning; the environment still pays its own).
    :param termination_fn: ``(obs, action, next_obs) -> bool``; no reward after imagined termination.
    :param action_noise: SB3's ``ActionNoise`` (e.g. ``NormalActionNoise``), added to the executed
        (scaled) action of every planned training step, as the paper's exploration experiment does;
        the zoo's ``noise_type`` / ``noise_std`` make one. 0.1's ``exploration_noise_std=s`` is
        translated to ``NormalActionNoise(0, s)``.
    :param policy_kwargs: SB3's route to the policy; regmpc's policy takes its settings from the
        keywords above (0.1's ``net_arch``, ``dae_net_arch`` and ``activation_fn`` here are translated).

    regmpc 0.1's flat planner, DAE and model keywords (``population_size``, ``icem_beta``,
    ``dae_window``, ``recurrent_window``, ``ensemble_size``, ...) are still accepted, with a
    ``DeprecationWarning``, and moved into the ``*_kwargs`` above.
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpPolicy": MPCPolicy, "MPCPolicy": MPCPolicy}
    policy: MPCPolicy
    replay_buffer: EpisodeReplayBuffer | None  # type: ignore[assignment]

    def __init__(
        self,
        policy: str | type[MPCPolicy] | GymEnv = "MlpPolicy",
        env: GymEnv | str | None = None,
        planner: str = "cem",
        planner_kwargs: dict[str, Any] | None = None,
        horizon: int = 30,
        regularizer: str = "dae",
        reg_weight: float = 0.1,
        reg_weight_warmup: int = 0,
        reg_weight_fade: tuple[int, int] | list[int] | None = None,
        regularizer_kwargs: dict[str, Any] | None = None,
        regularizer_epochs: int | None = None,
        dynamics: str = "probabilistic",
        dynamics_kwargs: dict[str, Any] | None = None,
        n_particles: int = 1,
        propagation: str = "expectation",
        exploration_bonus: float = 0.0,
        exploration_measure: str = "state_spread",
        planning_dtype: str = "auto",
        fit_dtype: str = "auto",
        planning_compile: bool = False,
        model_epochs: int = 100,
        train_freq: int | tuple[int, str] | list[Any] | None = None,
        fit_samples: int | None = None,
        learning_rate: float | Schedule = 1e-3,
        batch_size: int = 256,
        model_val_fraction: float = 0.1,
        learning_starts: int | None = None,
        buffer_size: int = 1_000_000,
        reward_fn: Any = None,
        termination_fn: Any = None,
        action_noise: ActionNoise | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: torch.device | str = "auto",
        _init_setup_model: bool = True,
        **legacy_settings: Any,
    ) -> None:
        unknown = sorted(set(legacy_settings) - set(LEGACY_NAMES))
        if unknown:
            accepted = [name for name in accepted_keywords(RegularizedMPC, ("self", "policy")) if name[0] != "_"]
            raise TypeError(f"{type(self).__name__} got unexpected keyword argument(s) {unknown_keywords(unknown, accepted)}")
        given = locals()
        bare = not legacy_settings and all(
            given[name] is default or (type(given[name]) is type(default) and given[name] == default)
            for name, default in _TUNED_DEFAULTS.items()
        )
        MPCSettings(  # refuses a planning setting that cannot work before anything is made
            planner,
            planner_kwargs,
            horizon,
            regularizer,
            reg_weight,
            regularizer_kwargs,
            dynamics,
            dynamics_kwargs,
            n_particles,
            propagation,
            planning_dtype,
            fit_dtype,
            planning_compile,
            exploration_bonus,
            exploration_measure,
        )
        if train_freq is not None:
            train_freq = checked_train_freq(train_freq)
        check_training_settings(
            learning_rate,
            buffer_size,
            batch_size,
            learning_starts,
            model_epochs,
            regularizer_epochs,
            fit_samples,
            reg_weight_warmup,
            reg_weight_fade,
            model_val_fraction,
            action_noise,
            replay_buffer_kwargs,
            stats_window_size,
            tensorboard_log,
            verbose,
            seed,
        )
        is_policy = policy in self.policy_aliases if isinstance(policy, str) else isinstance(policy, type)
        if env is None and not is_policy:
            policy, env = "MlpPolicy", policy  # RegularizedMPC("HalfCheetah-v5") or RegularizedMPC(env)
        if isinstance(env, str):
            route_mujoco_warnings()  # SB3 makes it: a MuJoCo model's deprecations would be printed and logged to a file
        if env is None and _init_setup_model:
            raise ValueError("RegularizedMPC needs an environment: an id such as 'Pendulum-v1', a gymnasium.Env or a VecEnv.")
        super().__init__(
            policy,  # type: ignore[arg-type]
            env,  # type: ignore[arg-type]
            learning_rate,
            buffer_size=buffer_size,
            learning_starts=0,
            batch_size=batch_size,
            tau=1.0,
            gamma=1.0,
            train_freq=(1, "episode"),
            gradient_steps=1,
            replay_buffer_class=EpisodeReplayBuffer,
            replay_buffer_kwargs=replay_buffer_kwargs,
            action_noise=action_noise,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            support_multi_env=True,
            seed=seed,
            sde_support=False,
        )
        self.planner, self.planner_kwargs, self.horizon = planner, planner_kwargs, horizon
        self.regularizer, self.reg_weight, self.regularizer_kwargs = regularizer, reg_weight, regularizer_kwargs
        self.dynamics, self.dynamics_kwargs = dynamics, dynamics_kwargs
        self.n_particles, self.propagation, self.planning_dtype = n_particles, propagation, planning_dtype
        self.fit_dtype, self.planning_compile = fit_dtype, planning_compile
        self.exploration_bonus, self.exploration_measure = exploration_bonus, exploration_measure
        self.model_epochs, self.regularizer_epochs, self.model_val_fraction = (
            model_epochs,
            regularizer_epochs,
            model_val_fraction,
        )
        self.fit_samples, self.reg_weight_warmup = fit_samples, reg_weight_warmup
        self.reg_weight_fade = None if reg_weight_fade is None else check_fade(reg_weight_fade)
        self.reward_fn, self.termination_fn = reward_fn, termination_fn
        self.__dict__.update(legacy_settings)
        self._translate_settings(from_constructor=True)
        self.algorithm = type(self).__name__
        setattr(self, ARCHIVE_MARKER, __version__)
        self.n_model_fits = 0
        self.last_fit_metrics: dict[str, float] = {}
        self.episode_history: list[dict[str, Any]] = []  # one row per finished training episode
        # Seconds spent planning and fitting since this object was made (or loaded); what a benchmark splits a run into.
        self.seconds_spent = {"planning": 0.0, "model_fit": 0.0, "regularizer_fit": 0.0}
        self.env_id: str | None = None
        self.reward_origin: dict[str, Any] = {}  # where the reward functions came from (what save stores)
        self._plan_state: tuple[np.ndarray, ...] | None = None
        self._episode_log: list[dict[str, list[float]]] = []
        if isinstance(reward_fn, str):
            self._use_reward(named_reward(reward_fn), termination_fn)
        if self.env is not None:
            spec = self._env_spec()
            self.env_id = spec.id if spec is not None else None
            episode_length = (
                int(spec.max_episode_steps) if spec is not None and spec.max_episode_steps else DEFAULT_EPISODE_LENGTH
            )
            self.learning_starts = episode_length if learning_starts is None else learning_starts
            if train_freq is not None:
                self.train_freq = checked_train_freq(train_freq, self.n_envs)
            elif self.n_envs > 1:
                self.train_freq = (episode_length, "step")  # SB3 allows episodic training with one env only
            known = known_reward(self.env) if reward_fn is None else None
            if known is not None:
                self._use_reward(known, termination_fn)
            elif _init_setup_model and reward_fn is None:
                warnings.warn(
                    f"No reward function is registered for {self.env_id or 'this environment'}: the dynamics model "
                    "will learn the reward too. Pass reward_fn=(obs, action, next_obs) -> reward to use a known one.",
                    stacklevel=2,
                )
        if _init_setup_model:
            self._setup_model()
            if bare and self.env_id is not None:
                self._hint_shipped_config(self.env_id)

    # ----------------------------------------------------------------------------- Algorithm 1
    def learn(
        self: SelfRegularizedMPC,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "RegularizedMPC",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRegularizedMPC:
        """Run the paper's loop for ``total_timesteps`` environment steps.

        Random actions until the first fit (``learning_starts`` steps); then, after every episode,
        fit the model and regulariser on all data so far and play the next episode with MPC.
        ``log_interval`` counts episodes. With ``verbose=1`` a table row per episode is printed
        (:class:`regmpc.common.reporting.EpisodeTable`), with ``verbose=2`` also SB3's logger table
        and every fit's epochs; ``progress_bar=True`` shows the fits' epochs too.
        """
        check_integer("total_timesteps", total_timesteps, 0)
        if self.env is None:
            raise ValueError(
                "This agent has no environment to learn in (it was loaded without one): agent.set_env(env) first."
            )
        if self.replay_buffer is None:
            self.replay_buffer = self._make_replay_buffer()
        if self.verbose >= 1 and not has_callback(callback, EpisodeTable):
            callback = [EpisodeTable(), *(callback if isinstance(callback, list) else [] if callback is None else [callback])]
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        if not self._custom_logger and self.verbose < 2:
            # SB3 prints its whole logger table after every episode; the one row per episode above is what to read
            # (the table: verbose=2; TensorBoard and CSV outputs are kept).
            drop_stdout_table(self._logger)
        self._fit_progress = progress_bar
        callback.on_training_start(locals(), globals())
        assert self.env is not None
        while self.num_timesteps < total_timesteps:
            rollout = self.collect_rollouts(
                self.env,
                train_freq=self.train_freq,  # type: ignore[arg-type]
                action_noise=self.action_noise,
                callback=callback,
                learning_starts=self.learning_starts,
                replay_buffer=self.replay_buffer,
                log_interval=log_interval,
            )
            if not rollout.continue_training:
                break
            if self.num_timesteps >= self.learning_starts:
                self.train(gradient_steps=1, batch_size=self.batch_size)
        callback.on_training_end()
        return self


_TUNED_DEFAULTS = {
    name: parameter.default
    for name, parameter in inspect.signature(RegularizedMPC.__init__).parameters.items()
    if parameter.default is not inspect.Parameter.empty
    and name not in ("env", "policy", "verbose", "seed", "device", "tensorboard_log", "stats_window_size", "_init_setup_model")
}
