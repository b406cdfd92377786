"""How fast does gear-30 Ant move in its random episodes, and would coloured action noise move it more?
(issue 47 item 2: exploration)

Before the first fit the agent acts uniformly at random. If those episodes held no motion, a model fitted on
them could not predict walking; temporally correlated (coloured, 1/f**beta) noise moves a body further per
unit of action variance on many tasks (Pinneri et al. 2020). For each action source, three 1000-step episodes
of regmpc/AntGear30-v5 (seeds 0-2; ``--episodes``): length, Ant-v5 return, and the torso's x velocity (mean, spread, 95th
percentile of its magnitude) and planar speed, in m/s.

    python benchmarks/probes/ant_random_data_speed.py
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch

import regmpc  # noqa: F401  (registers the environments)
from regmpc.planning.colored_noise import colored_noise

SOURCES = {"uniform": None, "coloured beta 1": 1.0, "coloured beta 2": 2.0, "coloured beta 3": 3.0}


def episode(env: gym.Env, seed: int, beta: float | None) -> tuple[int, float, list[float], list[float]]:
    """One episode: (steps, return, x velocities, planar speeds)."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    steps = 1000
    if beta is not None:  # (steps, action dim) noise, unit variance per joint, clipped to the action bounds
        generator = torch.Generator().manual_seed(seed)
        noise = colored_noise((len(env.action_space.sample()), steps), beta, generator=generator).T.clamp(-1, 1).numpy()
    total, x_velocities, speeds = 0.0, [], []
    for t in range(steps):
        action = env.action_space.sample() if beta is None else noise[t]
        _, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        x_velocities.append(info["x_velocity"])
        speeds.append(float(np.hypot(info["x_velocity"], info["y_velocity"])))
        if terminated or truncated:
            break
    return t + 1, total, x_velocities, speeds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=3, help="episodes per action source (seeds 0, 1, ...)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    env = gym.make("regmpc/AntGear30-v5")
    print("| actions | steps | Ant-v5 return | x velocity mean | x velocity std | abs x velocity p95 | planar speed |")
    print("|---|---|---|---|---|---|---|")
    for label, beta in SOURCES.items():
        runs = [episode(env, seed, beta) for seed in range(args.episodes)]
        x_velocity = np.concatenate([run[2] for run in runs])
        print(
            f"| {label} | {np.mean([run[0] for run in runs]):.0f} | {np.mean([run[1] for run in runs]):.0f} "
            f"| {x_velocity.mean():.3f} | {x_velocity.std():.3f} | {np.percentile(np.abs(x_velocity), 95):.3f} "
            f"| {np.mean(np.concatenate([run[3] for run in runs])):.3f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
