"""Evaluating an agent episode by episode, its ``predict`` state threaded through."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np


def evaluate(agent: Any, env: gym.Env, episodes: int, seed: int, progress: bool = True) -> list[float]:
    """Returns of ``episodes`` deterministic episodes, the agent's ``state`` threaded through."""
    from tqdm.auto import tqdm

    returns = []
    for episode in tqdm(range(episodes), desc="evaluating", disable=not progress, unit="episode"):
        obs, _ = env.reset(seed=seed + episode)
        state, start, done, total = None, True, False, 0.0
        while not done:
            action, state = agent.predict(obs, state=state, episode_start=np.array([start]), deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total, start, done = total + float(reward), False, terminated or truncated
        returns.append(total)
    return returns
