"""What a benchmark run records per episode beside its return: the wrappers around its environment (the
seconds spent in it; what the return does not show, how fast the robot moved, what Ant-v5 would have
paid), the agent's planning and fitting seconds, and ``episodes.csv``, which holds them."""

from __future__ import annotations

import pathlib
import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from regmpc.common.archive import atomic_destination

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

    def columns(self, earlier: dict[str, list[float]], n_episodes: int) -> dict[str, list[float]]:
        """``{column: one number per episode}`` for the columns all ``n_episodes`` had: ``earlier``'s (a resumed
        run's episodes before this wrapper's) followed by this wrapper's."""
        merged = {column: earlier.get(column, []) + self.episodes.get(column, []) for column in EPISODE_STATS}
        return {column: values for column, values in merged.items() if len(values) == n_episodes}


def write_episodes_csv(
    path: pathlib.Path, returns: Sequence[float], lengths: Sequence[int], stats: dict[str, list[float]]
) -> None:
    """``episode,return,length`` and each of :data:`regmpc.bench.episode_env.EPISODE_STATS` the run had, a row per episode."""
    header = ",".join(["episode", "return", "length", *stats])
    rows = [
        ",".join([str(i + 1), f"{r:.6g}", str(n), *(f"{values[i]:.6g}" for values in stats.values())])
        for i, (r, n) in enumerate(zip(returns, lengths))
    ]
    with atomic_destination(path) as temporary:
        temporary.write_text("\n".join([header, *rows]) + "\n")


def episode_seconds(history: list[dict[str, Any]], n_episodes: int) -> dict[str, list[float]]:
    """Per episode of a RegularizedMPC-family run (its ``episode_history``): ``planning_s``, the seconds it
    planned, and ``fit_s``, the seconds of the fit (model and regulariser) whose model planned it (0
    before the first fit), so how an episode's cost grows with the data is visible. Empty for other runs."""
    if len(history) != n_episodes or not all("planned_steps" in row for row in history):
        return {}
    planning = [row.get("plan_ms", 0.0) * row["planned_steps"] / 1000.0 for row in history]
    fit = [row.get("last_fit_model_seconds", 0.0) + row.get("last_fit_regularizer_seconds", 0.0) for row in history]
    return {"planning_s": planning, "fit_s": fit}
