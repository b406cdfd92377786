"""What ``deterministic=True`` does to a sampling planner's evaluation: one saved agent, the same
start states, three ways of drawing the planners' random numbers.

    python benchmarks/deterministic_draws.py AGENT.zip --env regmpc/Reacher7DoF-v0 --seed 0 [--episodes 3]
        [--ways replayed per_observation stream] [--without-regularizer] [--threads 1]

- ``replayed``: 0.5.0's ``deterministic=True``, the generator reseeded with the agent's seed alone
  at every call, so every step of an episode plans from the same draws;
- ``per_observation``: ``deterministic=True`` since 0.5.1, reseeded from the seed and the observation;
- ``stream``: ``deterministic=False``, one seeded stream through the episodes (as in training).

Episode k of each way starts from ``reset(seed=10_000 + seed + k)``, the start states (and goals)
that ``regmpc bench`` evaluates a run of that seed on. A bench run's final agent is its folder's
``agent.zip``. Prints each way's returns and mean.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from unittest import mock

import gymnasium as gym
import numpy as np
import torch

import regmpc.regmpc.policies
from regmpc import RegularizedMPC
from regmpc.common.evaluation import evaluate

WAYS = ("replayed", "per_observation", "stream")


def evaluate_one_way(agent: RegularizedMPC, env_id: str, way: str, seed: int, episodes: int) -> list[float]:
    """Returns of ``episodes`` episodes of ``agent`` drawing its planners' numbers the ``way`` named."""
    agent.set_random_seed(seed)
    replay = mock.patch.object(regmpc.regmpc.policies, "observation_seed", lambda planning_seed, observations: planning_seed)
    with replay if way == "replayed" else contextlib.nullcontext():
        return evaluate(agent, gym.make(env_id), episodes, seed=10_000 + seed, progress=False, deterministic=way != "stream")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("agent", help="a saved RegularizedMPC agent (.zip)")
    parser.add_argument("--env", required=True)
    parser.add_argument("--seed", type=int, default=0, help="the run's seed (its evaluation starts from 10 000 + seed)")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--ways", nargs="+", choices=WAYS, default=list(WAYS))
    parser.add_argument("--without-regularizer", action="store_true", help="plan without the saved regulariser")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    overrides = {"regularizer": "none"} if args.without_regularizer else {}
    for way in args.ways:
        agent = RegularizedMPC.load(args.agent, **overrides)
        started = time.perf_counter()
        returns = evaluate_one_way(agent, args.env, way, args.seed, args.episodes)
        print(
            f"{way:>15}: {', '.join(f'{value:.1f}' for value in returns)}  (mean {np.mean(returns):.1f}; "
            f"{time.perf_counter() - started:.0f} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
