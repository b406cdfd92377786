"""Gymnasium environments of the paper's experiments (import name ``regmpc_envs``).

Independent of regmpc: importing it registers every id under the ``regmpc/`` namespace (so
Gymnasium's ``gym.make("regmpc_envs:regmpc/CartpoleSwingup-v0")`` works too); ``register_envs()``
does it again, safely.
"""

from __future__ import annotations

from importlib import resources

import gymnasium as gym

# id -> (entry point, max_episode_steps)
ENVIRONMENTS: dict[str, tuple[str, int]] = {
    "regmpc/TwoPhaseReactor-v0": ("regmpc_envs.two_phase_reactor:TwoPhaseReactorEnv", 300),
    "regmpc/AntGear30-v5": ("regmpc_envs.ant_gear30:AntGear30Env", 1000),
    "regmpc/AntGear30Forward-v5": ("regmpc_envs.ant_gear30:AntGear30ForwardEnv", 1000),  # the paper's objective
    "regmpc/CartpoleSwingup-v0": ("regmpc_envs.pets_tasks:CartpoleSwingupEnv", 200),
    "regmpc/Reacher7DoF-v0": ("regmpc_envs.pets_tasks:Reacher7DoFEnv", 150),
    "regmpc/Pusher7DoF-v0": ("regmpc_envs.pets_tasks:Pusher7DoFEnv", 150),  # PETS's XML: the object cannot be pushed
    "regmpc/Pusher7DoF-v1": ("regmpc_envs.pets_tasks:Pusher7DoFV1Env", 150),
    "regmpc/HalfCheetahDisplacement-v5": ("regmpc_envs.displacement:HalfCheetahDisplacementEnv", 1000),
}


def register_envs() -> None:
    """Register every environment of this package with Gymnasium (safe to call twice)."""
    for env_id, (entry_point, max_steps) in ENVIRONMENTS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, max_episode_steps=max_steps)


register_envs()


def asset_path(name: str) -> str:
    """Absolute path of a MuJoCo model shipped in this package's assets/ folder (inside the wheel)."""
    return str(resources.files("regmpc_envs").joinpath("assets").joinpath(name))
