"""Every project environment: registered by `import regmpc`, and RegularizedMPC trains on it as is."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from regmpc_envs import ENVIRONMENTS
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import regmpc
from regmpc import RegularizedMPC
from tests.helpers import tiny_networks

TINY = dict(
    horizon=5, planner_kwargs=dict(population_size=32, n_elites=4), model_epochs=2, batch_size=64, **tiny_networks([32])
)


def test_ant_gear30_is_ant_v5_with_gear_30():
    env = gym.make("regmpc/AntGear30-v5")
    assert (env.unwrapped.model.actuator_gear[:, 0] == 30.0).all() and env.unwrapped.model.nu == 8
    reference = gym.make("Ant-v5")
    assert (reference.unwrapped.model.actuator_gear[:, 0] == 150.0).all()
    assert env.observation_space.shape == (105,) and env.spec.max_episode_steps == 1000
    assert env.unwrapped.model.nbody == reference.unwrapped.model.nbody
    gym_check_env(gym.make("regmpc/AntGear30-v5").unwrapped, skip_render_check=True)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"AntGear30-v5.*non-finite"):
        env.step(np.full(8, np.nan))
    sb3_check_env(gym.make("regmpc/AntGear30-v5"), warn=False)


@pytest.mark.parametrize("env_id", sorted(ENVIRONMENTS))
def test_agent_trains_on_each_environment_without_extra_arguments(env_id, recwarn):
    assert env_id in gym.registry and regmpc.__version__
    agent = RegularizedMPC(env_id, **TINY, seed=0)
    assert agent.reward_fn is not None and not any("learn the reward" in str(w.message) for w in recwarn)
    agent.learn(agent.learning_starts + 3)
    assert agent.n_model_fits >= 1  # episodes that end early (a fallen ant) refit sooner
