"""PETS beside RegularizedMPC: same interface, an ensemble underneath."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from regmpc import PETS

SMALL = dict(
    horizon=15,
    planner_kwargs=dict(population_size=100, n_elites=10),
    dynamics_kwargs=dict(ensemble_size=3, hidden_sizes=[64, 64]),
    regularizer_kwargs=dict(hidden_sizes=[64, 64]),
    n_particles=6,
    model_epochs=20,
    batch_size=32,
)


def test_pets_defaults_and_bad_settings():
    agent = PETS("Pendulum-v1", dynamics_kwargs=dict(hidden_sizes=[16]))
    assert (agent.dynamics_kwargs["ensemble_size"], agent.n_particles, agent.propagation, agent.model_epochs) == (
        5,
        20,
        "ts_inf",
        5,
    )
    assert agent.policy.regularizer is None and agent.policy.dynamics.ensemble_size == 5
    with pytest.raises(ValueError, match="multiple of ensemble_size"):
        PETS("Pendulum-v1", n_particles=7)


def test_learning_improves_and_members_differ():
    agent = PETS("Pendulum-v1", **SMALL, seed=0)
    agent.learn(600)
    weights = agent.policy.dynamics.net.weights[0]
    assert (weights[0] - weights[1]).abs().max() > 1e-3  # bootstrapped members are not copies
    env = Monitor(gym.make("Pendulum-v1"))
    env.reset(seed=5)
    mean, _ = evaluate_policy(agent, env, n_eval_episodes=1)
    assert mean > -700  # random actions score about -1200 here


def test_save_load_round_trips_the_ensemble(tmp_path):
    agent = PETS(gym.make("Pendulum-v1", max_episode_steps=50), regularizer="dae", **SMALL, seed=0)
    agent.learn(100)
    agent.save(tmp_path / "pets")
    loaded = PETS.load(tmp_path / "pets")
    for key, value in agent.policy.state_dict().items():
        torch.testing.assert_close(loaded.policy.state_dict()[key], value)
    obs = np.zeros((2, 3), dtype=np.float32)
    agent.set_random_seed(1)
    expected, _ = agent.predict(obs, deterministic=True)
    loaded.set_random_seed(1)
    actual, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_allclose(actual, expected, rtol=1e-5)
    with pytest.raises(ValueError, match="not saved by PETS"):
        from regmpc import RegularizedMPC

        RegularizedMPC("Pendulum-v1", horizon=3, planner_kwargs=dict(population_size=8, n_elites=2)).save(tmp_path / "regmpc")
        PETS.load(tmp_path / "regmpc")


def test_evaluate_command_reads_a_pets_file(tmp_path, capsys):
    from regmpc.app.cli import main

    settings = {**SMALL, "horizon": 5, "planner_kwargs": dict(population_size=20, n_elites=4)}
    PETS(gym.make("Pendulum-v1", max_episode_steps=20), **settings, seed=0).save(tmp_path / "pets.zip")
    assert (
        main(
            [
                "evaluate",
                str(tmp_path / "pets.zip"),
                "--env",
                "Pendulum-v1",
                "--algo",
                "pets",
                "--episodes",
                "1",
                "--no-progress",
            ]
        )
        == 0
    )
    assert "mean return" in capsys.readouterr().out
    assert main(["evaluate", str(tmp_path / "pets.zip"), "--env", "Pendulum-v1", "--algo", "regmpc"]) == 2
