"""The registered reward functions against the environments' own rewards on real transitions."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

import regmpc  # noqa: F401  (registers the project's environments)
from regmpc.common.rewards import known_reward, registered_reward_ids

# Proxies (velocity from observations, see regmpc.rewards): the mean absolute error allowed, as a
# fraction of the reward's standard deviation on random actions (measured: 0.23, 0.06, 0.003, 0.013).
PROXY_TOLERANCE = {
    "HalfCheetah-v5": 0.3,
    "Ant-v5": 0.1,
    "Hopper-v5": 0.02,
    "Walker2d-v5": 0.03,
    "regmpc/AntGear30-v5": 0.1,
    "regmpc/AntGear30Forward-v5": 0.1,
}
GYMNASIUM_TASKS = ["HalfCheetah-v5", "Ant-v5", "Hopper-v5", "Walker2d-v5", "Pusher-v5", "InvertedPendulum-v5", "Pendulum-v1"]
# The project's own: gear-30 Ant by id (it is Gymnasium's Ant), the others through torch_reward_functions().
PROJECT_TASKS = [
    "regmpc/AntGear30-v5",
    "regmpc/AntGear30Forward-v5",
    "regmpc/TwoPhaseReactor-v0",
    "regmpc/CartpoleSwingup-v0",
    "regmpc/Reacher7DoF-v0",
    "regmpc/Pusher7DoF-v1",
]


def rollout(env_id: str, steps: int, seed: int = 0):
    env = gym.make(env_id)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    rows = []
    for _ in range(steps):
        action = env.action_space.sample()
        next_obs, reward, terminated, truncated, _ = env.step(action)
        rows.append((obs, action, next_obs, reward, terminated))
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    as_tensor = lambda i, dtype=torch.float64: torch.as_tensor(np.array([row[i] for row in rows]), dtype=dtype)  # noqa: E731
    return as_tensor(0), as_tensor(1), as_tensor(2), as_tensor(3), as_tensor(4, torch.bool)


def test_every_listed_task_has_a_reward():
    assert set(GYMNASIUM_TASKS) | {"regmpc/AntGear30-v5"} <= set(registered_reward_ids())
    for env_id in PROJECT_TASKS:
        assert known_reward(DummyVecEnv([lambda env_id=env_id: gym.make(env_id)])) is not None, env_id


@pytest.mark.parametrize("env_id", GYMNASIUM_TASKS + PROJECT_TASKS)
def test_reward_matches_environment(env_id):
    spec = known_reward(DummyVecEnv([lambda: gym.make(env_id)]))
    assert spec is not None
    obs, action, next_obs, reward, terminated = rollout(env_id, 300)
    predicted = spec.reward_fn(obs, action, next_obs)
    if spec.exact:
        torch.testing.assert_close(predicted, reward, atol=1e-5, rtol=1e-5)
    else:
        assert spec.note, "a proxy reward must say what it approximates"
        error = (predicted - reward).abs().mean() / reward.std()
        assert error < PROXY_TOLERANCE[env_id], f"{env_id}: error {error:.3f} of the reward's std"
        assert torch.corrcoef(torch.stack([predicted, reward]))[0, 1] > 0.95
    if spec.termination_fn is not None:
        assert torch.equal(spec.termination_fn(obs, action, next_obs), terminated)
    else:
        assert not terminated.any()


def test_the_upright_cheetah_reward_is_the_reward_until_the_pitch_passes_half_pi():
    from regmpc.common.rewards import half_cheetah_reward, half_cheetah_upright_reward

    obs, action, next_obs, _, _ = rollout("HalfCheetah-v5", 200)
    upright = next_obs[:, 1].abs() < torch.pi / 2
    plain, guarded = half_cheetah_reward(obs, action, next_obs), half_cheetah_upright_reward(obs, action, next_obs)
    assert upright.any() and torch.equal(plain[upright], guarded[upright])
    flipped = next_obs.clone()
    flipped[:, 1] = torch.pi / 2 + 0.5
    cost = half_cheetah_reward(obs, action, flipped) - half_cheetah_upright_reward(obs, action, flipped)
    torch.testing.assert_close(cost, torch.full_like(cost, 5.0))  # 10 per radian, 0.5 rad past


def test_the_shaped_upright_cheetah_reward_charges_only_the_tilt_a_step_adds():
    from regmpc.common.rewards import half_cheetah_reward, half_cheetah_shaped_upright_reward

    obs, action, next_obs, _, _ = rollout("HalfCheetah-v5", 200)
    level = (obs[:, 1].abs() < 1.0) & (next_obs[:, 1].abs() < 1.0)
    plain, shaped = half_cheetah_reward(obs, action, next_obs), half_cheetah_shaped_upright_reward(obs, action, next_obs)
    assert level.any() and torch.equal(plain[level], shaped[level])
    rearing, on_its_back = obs.clone(), next_obs.clone()
    rearing[:, 1], on_its_back[:, 1] = 1.5, 3.0
    cost = half_cheetah_reward(rearing, action, on_its_back) - half_cheetah_shaped_upright_reward(rearing, action, on_its_back)
    torch.testing.assert_close(cost, torch.full_like(cost, 30.0))  # 20 per radian, from 0.5 to 2.0 rad past 1
    # Staying on its back costs nothing more; rolling back towards level earns it back.
    shaped_on_back = half_cheetah_shaped_upright_reward(on_its_back, action, on_its_back)
    assert torch.equal(half_cheetah_reward(on_its_back, action, on_its_back), shaped_on_back)
    shaped_righting = half_cheetah_shaped_upright_reward(on_its_back, action, rearing)
    righting = shaped_righting - half_cheetah_reward(on_its_back, action, rearing)
    torch.testing.assert_close(righting, torch.full_like(righting, 30.0))


def test_the_tilt_shaped_cheetah_reward_takes_its_weight_and_level():
    from regmpc.common.rewards import half_cheetah_reward, half_cheetah_tilt_shaped_reward

    obs, action, next_obs, _, _ = rollout("HalfCheetah-v5", 20)
    rearing, on_its_back = obs.clone(), next_obs.clone()
    rearing[:, 1], on_its_back[:, 1] = 1.5, 3.0
    cost = half_cheetah_reward(rearing, action, on_its_back) - half_cheetah_tilt_shaped_reward(
        rearing, action, on_its_back, potential=60.0, level=0.5
    )
    torch.testing.assert_close(cost, torch.full_like(cost, 90.0))  # 60 per radian, from 1.0 to 2.5 rad past 0.5
