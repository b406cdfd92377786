"""``regmpc/AntGear30-v5``: Gymnasium's Ant-v5 with gear ratio 30 on all eight motors (Boney et al. 2019).

Everything but the gear is Ant-v5: reward (forward velocity + healthy 1 - 0.5 |a|^2 - contact cost),
termination (torso z outside [0.2, 1.0]) and 1000-step episodes. The observation is Ant-v5's 105
dimensions: 13 qpos (x, y dropped), 14 qvel, 78 clipped contact forces (the world body's always-
zero 6 dropped). The paper's 111 is the v2/v3 layout, which kept those 6 zeros after index 27.

``regmpc/AntGear30Forward-v5`` is the same robot paying the paper's objective: "the cost, similar to
Half-cheetah, is the negative forward velocity", here the forward velocity less Ant-v5's control cost,
with no healthy bonus and no contact cost. It still ends where Ant-v5 ends (torso z outside [0.2, 1.0])
and its ``info["ant_v5_reward"]`` is what Ant-v5 would have paid, so returns stay comparable.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.envs.mujoco.ant_v5 import AntEnv
from regmpc_envs import asset_path
from regmpc_envs.actions import checked_action

GEAR = 30.0


class AntGear30Env(AntEnv):
    """Ant-v5 on ``assets/ant_gear30.xml``; any other Ant-v5 keyword passes through."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("xml_file", asset_path("ant_gear30.xml"))
        super().__init__(**kwargs)

    def step(self, action: np.ndarray):  # type: ignore[override]
        """Ant-v5's step, after rejecting non-finite actions (MuJoCo would turn them into a NaN state)
        and clipping to [-1, 1] (the motors' control range)."""
        return super().step(checked_action("regmpc/AntGear30-v5", action, self.action_space))


class AntGear30ForwardEnv(AntGear30Env):
    """gear-30 Ant paying ``x velocity - 0.5 |a|^2`` a step (the paper's Ant objective); Ant-v5's own
    reward of the step goes to ``info["ant_v5_reward"]``."""

    def step(self, action: np.ndarray):  # type: ignore[override]
        obs, ant_v5_reward, terminated, truncated, info = super().step(action)
        info["ant_v5_reward"] = ant_v5_reward
        return obs, info["reward_forward"] + info["reward_ctrl"], terminated, truncated, info
