"""The PETS benchmark tasks (Chua et al. 2018) the paper uses: Cartpole swing-up, 7-DoF Reacher and
7-DoF Pusher, with PETS's physics and episode lengths (shared/reference/benchmark_envs.md).

Each environment's reward is one torch function of ``(obs, action, next_obs)``: the environment
computes its reward with it, and planners use the same function, so the two cannot drift apart.
Non-finite actions are an error; actions outside the control range are clipped to it.
Pusher7DoF-v0 keeps PETS's XML, whose object MuJoCo 3 and later cannot push; Pusher7DoF-v1 is the task
with a pushable object (use v1; v0 stays for the results measured on it).
"""

from __future__ import annotations

import functools
from typing import Any, ClassVar

import mujoco
import numpy as np
import torch
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from regmpc_envs import asset_path
from regmpc_envs.actions import checked_action
from regmpc_envs.kinematics import site_position_fn

POLE_LENGTH = 0.6
PUSHER_GOAL = (0.45, -0.05, -0.323)  # the goal body's centre of mass; the goal never moves
REACHER_GOAL_MEAN = (0.0, 0.25, 0.0)


class PETSTaskEnv(MujocoEnv):
    """Shared step/reset plumbing; subclasses give the model, observation, reward and reset noise."""

    env_id: ClassVar[str]
    asset: ClassVar[str]
    skip: ClassVar[int]
    obs_dim: ClassVar[int]
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 25}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        observation_space = spaces.Box(-np.inf, np.inf, (self.obs_dim,), np.float64)
        MujocoEnv.__init__(self, asset_path(self.asset), self.skip, observation_space, render_mode=render_mode, **kwargs)

    @staticmethod
    def torch_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def torch_reward_functions(self):
        """(reward_fn, termination_fn) in torch for planners: the reward ``step`` pays, no termination."""
        return self.torch_reward, None

    def _get_obs(self) -> np.ndarray:
        raise NotImplementedError

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:  # type: ignore[override]
        command = checked_action(self.env_id, action, self.action_space)
        obs = self._get_obs()
        self.do_simulation(command, self.frame_skip)
        next_obs = self._get_obs()
        as_tensor = functools.partial(torch.as_tensor, dtype=torch.float64)
        reward = float(self.torch_reward(as_tensor(obs), as_tensor(command), as_tensor(next_obs)))
        if self.render_mode == "human":
            self.render()
        return next_obs, reward, False, False, {}


class CartpoleSwingupEnv(PETSTaskEnv):
    """``regmpc/CartpoleSwingup-v0``: swing the pole up and balance it; 200 steps, no termination.

    Observation [sin th, cos th, x, x_dot, th_dot] (th = 0 hangs down); action: force in [-3, 3]
    (gear 100). Reward ``exp(-|tip - (0, 0.6)|^2 / 0.6^2) - 0.01 |a|^2`` with the pole tip at
    ``(x - 0.6 sin th, -0.6 cos th)``. Reset: N(0, 0.1) noise on positions and velocities.
    """

    env_id, asset, skip, obs_dim = "regmpc/CartpoleSwingup-v0", "cartpole_swingup.xml", 2, 5
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 25}

    @staticmethod
    def torch_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        sin, cos, x = next_obs[..., 0], next_obs[..., 1], next_obs[..., 2]
        distance = (x - POLE_LENGTH * sin) ** 2 + (-POLE_LENGTH * cos - POLE_LENGTH) ** 2
        return torch.exp(-distance / POLE_LENGTH**2) - 0.01 * (action**2).sum(-1)

    def _get_obs(self) -> np.ndarray:
        x, theta = self.data.qpos
        return np.array([np.sin(theta), np.cos(theta), x, self.data.qvel[0], self.data.qvel[1]])

    def reset_model(self) -> np.ndarray:
        qpos = self.init_qpos + self.np_random.normal(0.0, 0.1, self.model.nq)
        qvel = self.init_qvel + self.np_random.normal(0.0, 0.1, self.model.nv)
        self.set_state(qpos, qvel)
        return self._get_obs()


@functools.cache
def _reacher_end_effector():
    return site_position_fn(mujoco.MjModel.from_xml_path(asset_path(Reacher7DoFEnv.asset)), "end_effector")


class Reacher7DoFEnv(PETSTaskEnv):
    """``regmpc/Reacher7DoF-v0``: move a 7-DoF arm's end effector to a goal in 3-D; 150 steps.

    Observation (17): qpos (7 arm joints, then the goal's x, y, z) and the 7 joint velocities.
    Action: 7 torques in [-20, 20]. Reward ``-|ee - goal|^2 - 0.01 |a|^2`` after the step, ee by
    forward kinematics of the observed joint angles. Reset: arm at rest at zero, goal
    (0, 0.25, 0) + N(0, 0.1) per coordinate.
    """

    env_id, asset, skip, obs_dim = "regmpc/Reacher7DoF-v0", "reacher7dof.xml", 2, 17
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 50}

    @staticmethod
    def torch_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        end_effector = _reacher_end_effector()(next_obs[..., :10])
        return -((end_effector - next_obs[..., 7:10]) ** 2).sum(-1) - 0.01 * (action**2).sum(-1)

    def _get_obs(self) -> np.ndarray:
        return np.concatenate([self.data.qpos, self.data.qvel[:7]])

    def reset_model(self) -> np.ndarray:
        qpos = self.init_qpos.copy()
        qpos[7:] = np.array(REACHER_GOAL_MEAN) + self.np_random.normal(0.0, 0.1, 3)
        self.set_state(qpos, np.zeros(self.model.nv))
        return self._get_obs()


class Pusher7DoFEnv(PETSTaskEnv):
    """``regmpc/Pusher7DoF-v0``: push a cylinder to a fixed goal with a 7-DoF arm; 150 steps.

    Observation (20): 7 joint angles, 7 joint velocities, fingertip position, object position.
    Action: 7 torques in [-2, 2]. Reward after the step (PETS computed it on the state before the
    step, one step out of line with its planner):
    ``-1.25 |object - goal|_1 - 0.1 |a|^2 - 0.5 |object - tip|_1``. Reset: object at
    (-0.25, 0.15) + N(0, 0.025) on its slides, velocities U(-0.005, 0.005) on the arm.
    """

    env_id, asset, skip, obs_dim = "regmpc/Pusher7DoF-v0", "pusher7dof.xml", 4, 20
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 25}

    @staticmethod
    def torch_reward(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor) -> torch.Tensor:
        tip, obj = next_obs[..., 14:17], next_obs[..., 17:20]
        goal = torch.as_tensor(PUSHER_GOAL, dtype=next_obs.dtype, device=next_obs.device)
        return -1.25 * (obj - goal).abs().sum(-1) - 0.1 * (action**2).sum(-1) - 0.5 * (obj - tip).abs().sum(-1)

    def _get_obs(self) -> np.ndarray:
        return np.concatenate(
            [self.data.qpos[:7], self.data.qvel[:7], self.get_body_com("tips_arm"), self.get_body_com("object")]
        )

    def reset_model(self) -> np.ndarray:
        qpos = self.init_qpos.copy()
        qpos[-4:-2] = np.array([-0.25, 0.15]) + self.np_random.normal(0.0, 0.025, 2)
        qpos[-2:] = 0.0
        qvel = self.init_qvel + self.np_random.uniform(-0.005, 0.005, self.model.nv)
        qvel[-4:] = 0.0
        self.set_state(qpos, qvel)
        return self._get_obs()


class Pusher7DoFV1Env(Pusher7DoFEnv):
    """``regmpc/Pusher7DoF-v1``: Pusher7DoF-v0 with an object the arm can push.

    v0's cylinder (PETS's density 1e-5, 1.3e-8 kg with its sphere) takes almost no force from the arm
    on MuJoCo 3 and later: MuJoCo scales a contact's softness with the inverse of the bodies' masses,
    so no agent, nor MPC on the true simulator, moved it by more than micrometres. v1's XML makes the
    change Gymnasium's Pusher-v5 made: cylinder density 0.01 (7.9e-6 kg), the object's sphere geom
    removed. Observation, action, reward, reset and episode length are v0's.
    """

    env_id, asset = "regmpc/Pusher7DoF-v1", "pusher7dof_v1.xml"
