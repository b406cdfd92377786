"""The wrappers a benchmark run puts around its environment: the seconds spent in it, and what an
episode's return does not show (how fast the robot moved, what Ant-v5 would have paid)."""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np

# episodes.csv column -> (the step's info key, how an episode's steps make one number)
EPISODE_STATS: dict[str, tuple[str, str]] = {
    "forward_velocity": ("x_velocity", "mean"),  # m/s, MuJoCo locomotion tasks
    "ant_v5_return": ("ant_v5_reward", "sum"),  # regmpc/AntGear30Forward-v5 pays another reward
}


class TimedEnv(gym.Wrapper):
    """Adds up the seconds spent in the wrapped environment's ``step`` and ``reset``."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seconds = 0.0

    def step(self, action: Any) -> Any:
        started = time.perf_counter()
        try:
            return self.env.step(action)
        finally:
            self.seconds += time.perf_counter() - started

    def reset(self, **kwargs: Any) -> Any:
        started = time.perf_counter()
        try:
            return self.env.reset(**kwargs)
        finally:
            self.seconds += time.perf_counter() - started


class EpisodeStats(gym.Wrapper):
    """Per finished episode, each of :data:`EPISODE_STATS` whose info key its steps had."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.finished = 0
        self.episodes: dict[str, list[float]] = {}
        self._steps: dict[str, list[float]] = {}

    def reset(self, **kwargs: Any) -> Any:
        self._steps = {}
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> Any:
        obs, reward, terminated, truncated, info = self.env.step(action)
        for column, (key, _) in EPISODE_STATS.items():
            if key in info:
                self._steps.setdefault(column, []).append(float(info[key]))
        if terminated or truncated:
            self.finished += 1
            for column, values in self._steps.items():
                summary = np.mean(values) if EPISODE_STATS[column][1] == "mean" else np.sum(values)
                self.episodes.setdefault(column, []).append(float(summary))
            self._steps = {}
        return obs, reward, terminated, truncated, info

    def columns(self) -> dict[str, list[float]]:
        """``{column: one number per finished episode}``, for the columns every episode had."""
        return {column: values for column, values in self.episodes.items() if len(values) == self.finished}
