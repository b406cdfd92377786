"""Quickstart: train RegularizedMPC on Pendulum-v1, save it, load it back and evaluate the saved file.

Run with ``make demo`` (about two minutes on 2 CPU cores). The full command line (``regmpc demo``)
supersedes this script once it exists.
"""

from __future__ import annotations

import pathlib
import time

import numpy as np
import torch
from stable_baselines3.common.evaluation import evaluate_policy

from regmpc import RegularizedMPC

ENV_ID = "Pendulum-v1"
OUTPUT = pathlib.Path("demo_output")


def random_return(episodes: int = 5) -> float:
    import gymnasium as gym

    env = gym.make(ENV_ID)
    returns = []
    for episode in range(episodes):
        env.reset(seed=1000 + episode)
        env.action_space.seed(episode)
        done, total = False, 0.0
        while not done:
            _, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def main() -> None:
    torch.set_num_threads(2)
    OUTPUT.mkdir(exist_ok=True)
    agent = RegularizedMPC(
        ENV_ID,
        planner="cem",
        horizon=20,
        population_size=300,
        n_elites=30,
        model_epochs=50,
        batch_size=32,
        regularizer="dae",
        reg_weight=0.1,
        policy_kwargs=dict(net_arch=[128, 128, 128]),
        verbose=1,
        seed=0,
    )
    started = time.perf_counter()
    agent.learn(total_timesteps=1600, progress_bar=True)
    print(f"trained for 1600 steps in {time.perf_counter() - started:.0f} s")
    path = OUTPUT / "pendulum_regmpc.zip"
    agent.save(path)
    loaded = RegularizedMPC.load(path)
    mean, std = evaluate_policy(loaded, agent.get_env(), n_eval_episodes=5, deterministic=True)
    baseline = random_return()
    print(f"\nsaved agent {path}: mean return {mean:.1f} +- {std:.1f} over 5 episodes (random actions: {baseline:.1f})")


if __name__ == "__main__":
    main()
