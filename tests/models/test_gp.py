"""dynamics="gp" (GP-E): fits a known function, plans with every planner with and without the DAE, saves and loads."""

import pathlib

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.monitor import Monitor

from regmpc import RegularizedMPC
from regmpc.models.gp import GaussianProcessDynamics
from regmpc.planning import planner_names
from tests.helpers import small_planner


def known_function(obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
    return torch.stack([torch.sin(obs[:, 0]) + 0.5 * action[:, 0], 0.3 * obs[:, 0] * obs[:, 1]], -1)


def data(n: int, seed: int):
    generator = torch.Generator().manual_seed(seed)
    obs = torch.rand(n, 2, generator=generator) * 4 - 2
    action = torch.rand(n, 1, generator=generator) * 2 - 1
    return obs, action, obs + known_function(obs, action) + 0.01 * torch.randn(n, 2, generator=generator)


def test_the_gp_learns_a_known_function_from_a_bounded_set_of_points():
    torch.manual_seed(0)
    model = GaussianProcessDynamics(2, 1, max_points=200)
    metrics = model.fit(*data(500, 0), epochs=60)
    assert metrics["points"] == 200 and metrics["val_mse"] < 0.01
    obs, action, _ = data(300, 1)
    error = ((model.mean_change(obs, action) - known_function(obs, action)) ** 2).mean() / known_function(obs, action).var()
    assert error < 0.01
    step = model.planning_step(None, 1, "expectation").begin(4)
    actions = torch.zeros(4, 1, requires_grad=True)
    next_obs, reward = step(obs[:4], actions)
    next_obs.sum().backward()  # gradient-based planners differentiate through the mean
    assert reward is None and actions.grad is not None and actions.grad.abs().sum() > 0


@pytest.mark.parametrize("seed", [2, 3])
def test_near_noiseless_changes_fit_without_a_failed_cholesky_or_a_wild_solve(seed):
    """Cartpole swing-up's first 400 transitions (a random and a planned episode of the GP-E run at seed 2):
    its nearly noiseless state changes drive the likelihood's noise to its floor, past what float32 holds.
    In float32 the points kept at seed 3 failed GPyTorch's Cholesky (NotPSDError); at seed 2 the fit's
    held-out error was 1e6."""
    saved = np.load(pathlib.Path(__file__).parent.parent / "data" / "cartpole_swingup_gp_transitions.npz")
    obs, action, next_obs = (torch.as_tensor(saved[name]).float() for name in ("obs", "act", "next_obs"))
    torch.manual_seed(seed)
    metrics = GaussianProcessDynamics(obs.shape[1], action.shape[1], max_points=300).fit(obs, action, next_obs, epochs=100)
    assert metrics["val_mse"] < 0.5, metrics


def test_gp_e_plans_on_the_expectation_only_and_bounds_its_points():
    model = GaussianProcessDynamics(2, 1)
    with pytest.raises(ValueError, match="expectation"):
        model.planning_step(None, 2, "ts1")
    with pytest.raises(ValueError, match=r"max_points must be an integer in \[1, 20000\]"):
        GaussianProcessDynamics(2, 1, max_points=10**6)


@pytest.mark.parametrize("regularizer", ["dae", "none"])
@pytest.mark.parametrize("planner", planner_names())
def test_every_planner_plans_on_the_gp(planner, regularizer):
    env = Monitor(gym.make("Pendulum-v1", max_episode_steps=6))
    agent = RegularizedMPC(
        env,
        planner=planner,
        planner_kwargs=small_planner(planner),
        dynamics="gp",
        dynamics_kwargs=dict(max_points=50),
        regularizer=regularizer,
        regularizer_kwargs=dict(hidden_sizes=[16]) if regularizer == "dae" else None,
        horizon=4,
        model_epochs=5,
        learning_starts=6,
        seed=0,
    )
    agent.learn(18)
    planned = agent.episode_history[1:]
    assert agent.n_model_fits >= 2 and all(row["planned_steps"] == row["ep_length"] for row in planned)
    assert all(np.isfinite(row["ep_return"]) for row in planned)


def test_a_saved_gp_agent_loads_and_plans_the_same(tmp_path):
    agent = RegularizedMPC(
        Monitor(gym.make("Pendulum-v1", max_episode_steps=20)),
        dynamics="gp",
        dynamics_kwargs=dict(max_points=30),
        planner_kwargs=small_planner("cem"),
        horizon=4,
        model_epochs=5,
        seed=0,
    )
    agent.learn(40)
    obs = np.array([[0.3, -0.9, 0.5]], dtype=np.float32)
    before = agent.predict(obs, deterministic=True)[0]
    agent.save(tmp_path / "gp")
    loaded = RegularizedMPC.load(tmp_path / "gp.zip")
    assert int(loaded.policy.dynamics.n_points) == 30
    np.testing.assert_allclose(loaded.predict(obs, deterministic=True)[0], before, rtol=1e-5, atol=1e-6)
