"""``regmpc/HalfCheetahDisplacement-v5``: HalfCheetah-v5 whose observation also holds what its reward pays.

HalfCheetah-v5 pays ``(x_after - x_before) / dt - 0.1 |a|^2`` for a step, and its observation drops
x, so no function of (observation, action, next observation) gives that reward exactly: the
registered reward function of HalfCheetah-v5 uses the mean of the root's x velocity before and after
the step in its place. Here the last observation entry is that step's displacement over ``dt`` (0
after a reset), as PETS's own cheetah did, so ``torch_reward_functions()`` is the exact reward.
Dynamics, reward, episodes and every keyword are HalfCheetah-v5's.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.envs.mujoco.half_cheetah_v5 import HalfCheetahEnv
from regmpc_envs.actions import checked_action


class HalfCheetahDisplacementEnv(HalfCheetahEnv):
    """HalfCheetah-v5 with observation ``[HalfCheetah-v5's 17, (x_after - x_before) / dt]`` (18)."""

    def __init__(self, **kwargs: Any) -> None:
        self._step_velocity = 0.0
        super().__init__(**kwargs)
        size = self.observation_space.shape[0] + 1  # type: ignore[index]
        self.observation_space = spaces.Box(-np.inf, np.inf, (size,), np.float64)

    def step(self, action: np.ndarray):  # type: ignore[override]
        """HalfCheetah-v5's step, after rejecting non-finite actions and clipping to [-1, 1]."""
        return super().step(
            checked_action("regmpc/HalfCheetahDisplacement-v5", action, self.action_space, keep_float_dtype=True)
        )

    def do_simulation(self, ctrl: Any, n_frames: int) -> None:
        before = float(self.data.qpos[0])
        super().do_simulation(ctrl, n_frames)
        self._step_velocity = (float(self.data.qpos[0]) - before) / self.dt

    def reset_model(self) -> np.ndarray:
        self._step_velocity = 0.0
        return super().reset_model()

    def _get_obs(self) -> np.ndarray:
        return np.append(super()._get_obs(), self._step_velocity)

    def torch_reward_functions(self):
        """(reward_fn, termination_fn) in torch: exactly the reward ``step`` pays; no termination."""
        forward, control = self._forward_reward_weight, self._ctrl_cost_weight

        def reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
            return forward * next_obs[..., -1] - control * (action**2).sum(-1)

        return reward, None
