"""RegularizedMPC's setup: where its reward functions come from, the check of the spaces, the policy built
from the agent's settings, seeding and the replay buffer; a mixin the algorithm class lists before SB3's base
(``set_random_seed`` and ``_wrap_env`` extend SB3's)."""

from __future__ import annotations

from typing import Any

from gymnasium import spaces
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.vec_env import VecEnv

from regmpc.common.buffers import EpisodeReplayBuffer
from regmpc.common.rewards import RewardSpec
from regmpc.regmpc.legacy import translate_agent_attributes
from regmpc.regmpc.policies import MPCSettings


class AgentSetup:
    """Builds what an agent plans and learns with from its attributes (the settings' one home)."""

    env: Any
    seed: int | None
    policy: Any
    policy_class: Any
    policy_kwargs: dict[str, Any] | None
    observation_space: Any
    action_space: Any
    lr_schedule: Any
    device: Any
    buffer_size: int
    n_envs: int
    replay_buffer: Any
    replay_buffer_kwargs: dict[str, Any]
    reward_fn: Any
    termination_fn: Any
    reward_origin: dict[str, Any]
    _plan_state: Any
    _episode_log: list[dict[str, list[float]]]
    _setup_lr_schedule: Any
    _convert_train_freq: Any

    def _use_reward(self, spec: RewardSpec, termination_fn: Any) -> None:
        self.reward_fn = spec.reward_fn
        self.reward_origin = {"reward_fn": spec.origin}
        if termination_fn is None:
            self.termination_fn = spec.termination_fn
            self.reward_origin["termination_fn"] = spec.origin

    @staticmethod
    def _wrap_env(env: GymEnv, verbose: int = 0, monitor_wrapper: bool = True) -> VecEnv:
        """SB3's wrapping, then a check of the spaces: before SB3's own, which would suggest a policy regmpc has not."""
        wrapped = OffPolicyAlgorithm._wrap_env(env, verbose, monitor_wrapper)
        for name, space in (("observation", wrapped.observation_space), ("action", wrapped.action_space)):
            if not isinstance(space, spaces.Box):
                raise ValueError(
                    f"RegularizedMPC supports Box (continuous) observation and action spaces; the {name} space is "
                    f"{type(space).__name__}. Flatten it (gymnasium.wrappers.FlattenObservation for a Dict) or wrap the "
                    "environment to give a Box space."
                )
        return wrapped

    def _env_spec(self) -> Any:
        """The first environment's Gymnasium spec (id, step limit), or None for an unregistered one."""
        assert self.env is not None
        try:
            return self.env.get_attr("spec", [0])[0]
        except (AttributeError, IndexError):
            return None

    def _settings(self) -> MPCSettings:
        """The policy's settings, read from this agent's attributes (their one home)."""
        return MPCSettings(**{name: getattr(self, name) for name in MPCSettings.names()})

    def _setup_model(self) -> None:
        self._translate_settings(from_constructor=False)  # an archive saved by 0.1 (SB3's load)
        self.__dict__.update(self.__dict__.pop("_load_overrides", {}))  # load()'s keywords win over the file
        self._setup_lr_schedule()
        self.set_random_seed(self.seed)
        if self.policy_kwargs:
            raise ValueError(
                f"policy_kwargs {self.policy_kwargs!r}: regmpc's policy takes no keywords there; the model's settings go in "
                "dynamics_kwargs, the regulariser's in regularizer_kwargs, the planner's in planner_kwargs."
            )
        self.policy = self.policy_class(  # type: ignore[assignment]
            self.observation_space, self.action_space, self.lr_schedule, settings=self._settings()
        ).to(self.device)
        self.policy.seed_planning(self.seed)
        self._convert_train_freq()
        self.replay_buffer = None  # allocated by learn(): a model loaded for evaluation needs none
        self._plan_state = None
        self._episode_log = []

    def _translate_settings(self, from_constructor: bool) -> None:
        """Move 0.1's flat settings (``icem_beta``, ``dae_window``, ...; from the constructor or an
        archive saved by 0.1) into the parts' ``*_kwargs``."""
        translate_agent_attributes(self.__dict__, from_constructor)

    def set_random_seed(self, seed: int | None = None) -> None:
        """SB3's seeding (Python, NumPy, torch, the action space), and the planners' own generator."""
        super().set_random_seed(seed)  # type: ignore[misc]  # SB3's, later among the agent's bases
        if seed is not None and getattr(self, "policy", None) is not None:
            self.policy.seed_planning(seed)

    def _make_replay_buffer(self) -> EpisodeReplayBuffer:
        assert self.env is not None
        return EpisodeReplayBuffer(
            self.buffer_size,
            self.observation_space,
            self.action_space,
            device=self.device,
            n_envs=self.n_envs,
            **self.replay_buffer_kwargs,
        )
