"""RegularizedMPC(dynamics="recurrent") on a partially observed task: the pendulum without its velocity."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.wrappers import TransformObservation
from stable_baselines3.common.monitor import Monitor

from regmpc import RegularizedMPC

HORIZON = 15


def angle_only_pendulum(steps: int = 100) -> gym.Env:
    """Pendulum-v1 observing (cos theta, sin theta) only: the velocity must be inferred from history."""
    env = gym.make("Pendulum-v1", max_episode_steps=steps)
    space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    return Monitor(TransformObservation(env, lambda obs: obs[:2].astype(np.float32), space))


def upright_reward(obs, action, next_obs):
    return -(torch.atan2(obs[:, 1], obs[:, 0]) ** 2) - 0.001 * (action**2).sum(-1)


def make_agent(dynamics: str, window: int = 50, **kwargs) -> RegularizedMPC:
    settings = dict(
        horizon=HORIZON, planner_kwargs=dict(population_size=64, n_elites=8), model_epochs=40, batch_size=64, seed=0
    )
    if dynamics == "recurrent":
        settings.update(dynamics_kwargs=dict(hidden_sizes=[64], window=window))
    else:
        settings.update(dynamics_kwargs=dict(hidden_sizes=[64, 64]), regularizer_kwargs=dict(hidden_sizes=[64, 64]))
    settings.update(kwargs)
    return RegularizedMPC(angle_only_pendulum(), dynamics=dynamics, reward_fn=upright_reward, **settings)


def imagined_error(agent: RegularizedMPC, history_obs, history_actions, actions, real) -> float:
    policy = agent.policy
    history = None
    if policy.state_layout.history_length:
        steps = policy.state_layout.history_length
        history = (history_obs[None, -steps - 1 : -1], history_actions[None, -steps:], torch.ones(1, steps, dtype=torch.bool))
    with torch.no_grad():
        _, info = policy.objective(history_obs[None, -1], history)(actions[None, None])
    return float(((info["observations"][0, 0, 1:] - real) ** 2).mean())


@pytest.fixture(scope="module")
def fitted_agents():
    agents = {}
    for dynamics in ("recurrent", "probabilistic"):
        agent = make_agent(dynamics, learning_starts=1200, window=30)
        agent.learn(1200)  # random actions, one fit at the end
        assert agent.n_model_fits == 1
        agents[dynamics] = agent
    return agents


def test_recurrent_model_infers_the_hidden_velocity(fitted_agents):
    env = angle_only_pendulum(200)
    errors = {name: [] for name in fitted_agents}
    rng = np.random.default_rng(1)
    for episode in range(4):
        obs, _ = env.reset(seed=100 + episode)
        observations, actions = [obs], []
        for _ in range(60):
            action = rng.uniform(-2, 2, size=1).astype(np.float32)
            obs = env.step(action)[0]
            observations.append(obs)
            actions.append(action / 2.0)  # scaled to [-1, 1], as the planner sees actions
        obs_tensor, act_tensor = torch.as_tensor(np.array(observations)), torch.as_tensor(np.array(actions))
        start = 30  # plan from step 30 with the 15 steps of history before it
        for name, agent in fitted_agents.items():
            errors[name].append(
                imagined_error(
                    agent,
                    obs_tensor[: start + 1],
                    act_tensor[:start],
                    act_tensor[start : start + HORIZON],
                    obs_tensor[start + 1 : start + 1 + HORIZON],
                )
            )
    recurrent, memoryless = np.mean(errors["recurrent"]), np.mean(errors["probabilistic"])
    assert recurrent < 0.5 * memoryless, (recurrent, memoryless)


def test_recurrent_agent_threads_its_history_through_predict(fitted_agents):
    agent = fitted_agents["recurrent"]
    steps = agent.policy.state_layout.history_length
    assert steps == 30 - HORIZON
    obs = np.array([[1.0, 0.0], [0.0, 1.0]], dtype=np.float32)
    actions, state = agent.predict(obs, deterministic=True)
    _, history_obs, history_actions, valid = state
    assert history_obs.shape == (2, steps, 2) and valid.shape == (2, steps)
    assert valid[:, -1].all() and not valid[:, :-1].any()
    np.testing.assert_allclose(history_obs[:, -1], obs)
    np.testing.assert_allclose(history_actions[:, -1], actions / 2.0, rtol=1e-6)
    _, state = agent.predict(obs, state=state, episode_start=np.array([True, False]), deterministic=True)
    assert state[3][0].sum() == 1 and state[3][1].sum() == 2  # env 0 started again


def test_recurrent_agent_learns_closed_loop_and_round_trips(tmp_path):
    agent = make_agent("recurrent", model_epochs=5, window=20)
    agent.learn(300)
    assert agent.n_model_fits == 3
    assert all(row["planned_steps"] == 100 for row in agent.episode_history[1:])
    agent.save(tmp_path / "recurrent")
    with pytest.raises(ValueError, match="pickled/reward_fn"):  # a custom reward can only be pickled
        RegularizedMPC.load(tmp_path / "recurrent")
    loaded = RegularizedMPC.load(tmp_path / "recurrent", custom_objects={"reward_fn": upright_reward})
    assert loaded.dynamics == "recurrent" and type(loaded.policy.dynamics).__name__ == "RecurrentDynamics"
    obs = np.array([[0.6, 0.8]], dtype=np.float32)
    agent.set_random_seed(4)
    expected, _ = agent.predict(obs, deterministic=True)
    loaded.set_random_seed(4)
    actual, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_allclose(actual, expected, rtol=1e-5)


def test_recurrent_dynamics_rejects_what_it_cannot_do():
    with pytest.raises(ValueError, match="dynamics='recurrent' has 'ensemble_size'"):
        make_agent("recurrent", dynamics_kwargs=dict(ensemble_size=2))
    no_reward = pytest.raises(ValueError, match="predicts the measurements only")
    with pytest.warns(UserWarning, match="registered reward function does not apply"), no_reward:
        RegularizedMPC(angle_only_pendulum(), dynamics="recurrent")
    with pytest.raises(ValueError, match="Unknown dynamics"):
        make_agent("transformer")
