"""RegularizedMPC's shipped settings: ``from_config`` builds the zoo config's entry for an id, and
a bare constructor on an id that has one says so once (a mixin the algorithm class lists first)."""

from __future__ import annotations

import logging
from typing import Any, TypeVar

import gymnasium as gym
import numpy as np
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.vec_env import VecEnv

from regmpc.common.configs import config_settings, has_own_entry, shipped_config, with_action_noise
from regmpc.planning import planner_names

logger = logging.getLogger("regmpc")
_HINTED: set[tuple[str, str]] = set()  # (algorithm, env id) pairs told of their shipped settings in this process
SelfShipped = TypeVar("SelfShipped", bound="ShippedConfigs")


class ShippedConfigs:
    """The shipped zoo configs (``zoo_configs/``) as constructors of the algorithm class."""

    algorithm: str

    @classmethod
    def config_name(cls, planner: str) -> str:
        """The shipped zoo config (and rl_zoo3 algorithm) of this class planning with ``planner``:
        ``regmpc`` for CEM, ``regmpc_<planner>`` for the others."""
        return "regmpc" if planner == "cem" else f"regmpc_{planner}"

    @classmethod
    def from_config(cls: type[SelfShipped], env: GymEnv | str, planner: str = "cem", **kwargs: Any) -> SelfShipped:
        """The agent with the shipped, tuned settings for ``env``: the entry for its id in the zoo
        config of ``planner`` (``zoo_configs/<config_name(planner)>.yml``; its ``default`` entry for
        an id without one), with ``kwargs`` replacing any of them.

        ``RegularizedMPC.from_config("HalfCheetah-v5", planner="adam").learn(10_000)`` is the
        configuration of the README's results.

        :param env: an environment id, a gymnasium.Env or a VecEnv (looked up by its spec's id).
        :param planner: which shipped config: "cem", "adam", "mppi", "icem" or "random".
        :raises ValueError: no config is shipped for ``planner``.
        """
        algo = cls.config_name(planner)
        if shipped_config(algo) is None:
            raise ValueError(f"regmpc ships no {cls.__name__} config for planner {planner!r} (no zoo_configs/{algo}.yml).")
        if isinstance(env, str):
            env = gym.make(env)
        env_id = _spec_id(env)
        settings = with_action_noise(config_settings(algo, env_id or "default"), int(np.prod(env.action_space.shape or ())))
        return cls(env, **{**settings, **kwargs})  # type: ignore[call-arg]

    def _hint_shipped_config(self, env_id: str) -> None:
        """Say once per process that an id built with the defaults has tuned settings shipped for it."""
        planners = [name for name in planner_names() if has_own_entry(self.config_name(name), env_id)]
        if not planners or (self.algorithm, env_id) in _HINTED:
            return
        _HINTED.add((self.algorithm, env_id))
        routes = " or ".join(f"{self.algorithm}.from_config({env_id!r}, planner={name!r})" for name in planners)
        logger.warning(
            "%s on %s was built with the generic defaults; the settings tuned for it are shipped: %s.",
            self.algorithm,
            env_id,
            routes,
        )


def _spec_id(env: Any) -> str | None:
    """The Gymnasium id of ``env`` (a gymnasium.Env or a VecEnv's first env), or None."""
    spec = env.get_attr("spec", [0])[0] if isinstance(env, VecEnv) else getattr(env, "spec", None)
    return spec.id if spec is not None else None


# Settings whose constructor defaults are the generic ones a shipped config replaces (the "bare" constructor).
