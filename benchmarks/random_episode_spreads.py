"""The spreads of the model's inputs (observation and action) over a bench run's random first episode.

    python benchmarks/random_episode_spreads.py [--seeds 0 1 2] [--tasks HalfCheetah-v5 ...]

Episode ``reset(seed=s)`` with ``action_space.seed(s)`` and uniform random actions is the random
episode a bench run of seed ``s`` starts with (Pusher's returns agree with the campaign's to 1e-4).
Prints, per task over the seeds, the largest spread below 1e-6 (what the model counts as constant
under every threshold), the smallest one above it, and the inputs with a spread in [1e-6, 1e-4),
which 0.5.1 standardised and 0.5.2 leaves unscaled (``MIN_INPUT_STD``).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import regmpc  # noqa: F401  (registers the environments)

TASKS = ["HalfCheetah-v5", "regmpc/AntGear30-v5", "regmpc/CartpoleSwingup-v0", "regmpc/Reacher7DoF-v0", "regmpc/Pusher7DoF-v0"]


def random_episode_inputs(env: gym.Env, seed: int) -> np.ndarray:
    """(T, O + A) float32 observation-action pairs of one random episode, as the replay buffer stores them."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    rows, done = [], False
    while not done:
        action = env.action_space.sample()
        rows.append(np.concatenate([obs, action]))
        obs, _, terminated, truncated, _ = env.step(action)
        done = terminated or truncated
    return np.asarray(rows, dtype=np.float32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--tasks", nargs="+", default=TASKS)
    args = parser.parse_args()
    for task in args.tasks:
        env = gym.make(task)
        spreads = {seed: random_episode_inputs(env, seed).std(0) for seed in args.seeds}
        constant = max(float(s[s < 1e-6].max(initial=0.0)) for s in spreads.values())
        other = min(float(s[s >= 1e-6].min(initial=np.inf)) for s in spreads.values())
        band = {seed: np.flatnonzero((s >= 1e-6) & (s < 1e-4)).tolist() for seed, s in spreads.items()}
        print(f"{task}: largest constant spread {constant:.1e}, smallest other {other:.1e}, in [1e-6, 1e-4) by seed {band}")


if __name__ == "__main__":
    main()
