"""regmpc/HalfCheetahDisplacement-v5: HalfCheetah-v5 plus the step's displacement, and its exact reward."""

import gymnasium as gym
import numpy as np
import regmpc_envs  # noqa: F401  (registers the ids)
import torch


def test_it_is_half_cheetah_with_the_rewarded_velocity_appended_and_an_exact_reward():
    env, plain = gym.make("regmpc/HalfCheetahDisplacement-v5"), gym.make("HalfCheetah-v5")
    obs, _ = env.reset(seed=3)
    plain_obs, _ = plain.reset(seed=3)
    assert obs.shape == (18,) and obs[-1] == 0.0 and np.array_equal(obs[:-1], plain_obs)
    reward_fn, termination_fn = env.unwrapped.torch_reward_functions()
    assert termination_fn is None
    env.action_space.seed(0)
    for _ in range(50):
        action = env.action_space.sample()
        next_obs, reward, _, _, info = env.step(action)
        plain_next, plain_reward, *_ = plain.step(action)
        assert np.array_equal(next_obs[:-1], plain_next) and reward == plain_reward
        assert next_obs[-1] == info["x_velocity"]
        as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float64)[None]  # noqa: E731
        predicted = float(reward_fn(as_tensor(obs), as_tensor(action), as_tensor(next_obs))[0])
        assert abs(predicted - reward) < 1e-6  # the env squares float32 actions
        obs = next_obs
