"""The spreads of the model's inputs (observation and action) over a bench run's random first episode.

    python benchmarks/random_episode_spreads.py [--seeds 0 1 2] [--tasks HalfCheetah-v5 ...]

Episode ``reset(seed=s)`` with ``action_space.seed(s)`` and uniform random actions is the random
episode a bench run of seed ``s`` starts with (Pusher's returns agree with the campaign's to 1e-4).
Prints, per task over the seeds, the largest spread below ``MIN_STD`` (1e-6: what the model counts
as constant under either threshold), the smallest one above it, and by seed the inputs (index:
spread) between ``MIN_STD`` and ``MIN_INPUT_STD`` (1e-4), which 0.5.1 standardised and 0.5.2 leaves
unscaled.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import regmpc  # noqa: F401  (registers the environments)
from regmpc.models.normalizer import MIN_INPUT_STD, MIN_STD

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
        constant = max(float(s[s < MIN_STD].max(initial=0.0)) for s in spreads.values())
        other = min(float(s[s >= MIN_STD].min(initial=np.inf)) for s in spreads.values())
        band = {
            seed: {int(i): float(f"{s[i]:.2g}") for i in np.flatnonzero((s >= MIN_STD) & (s < MIN_INPUT_STD))}
            for seed, s in spreads.items()
        }
        print(f"{task}: largest constant spread {constant:.1e}, smallest other {other:.1e}, between thresholds {band}")


if __name__ == "__main__":
    main()
