"""Does AntGear30's model learn its joints and velocities better without the 78 contact-force
observations? (issue 16)

The same random-action episodes of regmpc/AntGear30-v5 are observed with Ant-v5's contact forces
(105 dimensions) and without them (``include_cfrc_ext_in_observation=False``, 27); a dynamics model
at the shipped architecture is fitted on each in rounds of ``--epochs`` passes, and after each round
its one-step error on held-out episodes is printed, per part of the state shared by both (qpos[2:]:
observations 0-12, qvel: 13-26, the root's x velocity: 13), as mean squared error over the variance
of that observation's one-step change (1.0: no better than predicting the mean change).

    python benchmarks/probes/ant_contact_forces.py --json benchmarks/results/ant_contact_forces.json
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import gymnasium as gym
import numpy as np
import torch

import regmpc  # noqa: F401  (registers the environments)
from regmpc.bench.run import write_json
from regmpc.models import ProbabilisticDynamics

SHARED = 27  # qpos[2:] (13) + qvel (14): the observations both variants have
PARTS = {"qpos": slice(0, 13), "qvel": slice(13, 27), "x_velocity": slice(13, 14)}


def random_episodes(contacts: bool, episodes: int, seed: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(obs, actions, next_obs) of ``episodes`` uniformly random episodes, seeded per episode."""
    env = gym.make("regmpc/AntGear30-v5", include_cfrc_ext_in_observation=contacts)
    rng = np.random.default_rng(seed)
    rows: tuple[list, list, list] = ([], [], [])
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed + episode)
        done = False
        while not done:
            action = rng.uniform(-1.0, 1.0, env.action_space.shape)
            next_obs, _, terminated, truncated, _ = env.step(action)
            for column, value in zip(rows, (obs, action, next_obs)):
                column.append(value)
            obs, done = next_obs, terminated or truncated
    return tuple(torch.tensor(np.array(column), dtype=torch.float32) for column in rows)  # type: ignore[return-value]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=5, help="random training episodes")
    parser.add_argument("--epochs", type=int, default=100, help="passes over the data per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=pathlib.Path, help="also write the rows here")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    rows = []
    for contacts in (True, False):
        torch.manual_seed(0)
        obs, actions, next_obs = random_episodes(contacts, args.episodes, seed=0)
        test_obs, test_actions, test_next = random_episodes(contacts, 2, seed=100)
        change_variance = (test_next - test_obs)[:, :SHARED].var(0)
        model = ProbabilisticDynamics(obs.shape[1], actions.shape[1])
        started = time.perf_counter()
        for round_index in range(1, args.rounds + 1):
            fit = model.fit(obs, actions, next_obs, epochs=args.epochs, batch_size=256, learning_rate=1e-3)
            with torch.no_grad():
                predicted, _ = model(test_obs, test_actions)
            error = ((predicted - test_next)[:, :SHARED] ** 2).mean(0) / change_variance
            row = {
                "obs_dim": obs.shape[1],
                "epochs": round_index * args.epochs,
                "fit_nll": round(fit["nll"], 3),
                **{f"error_{part}": round(float(error[index].mean()), 3) for part, index in PARTS.items()},
                "seconds": round(time.perf_counter() - started, 1),
            }
            print(json.dumps(row), flush=True)
            rows.append(row)
    if args.json:
        write_json(args.json, {"settings": vars(args) | {"json": str(args.json)}, "rows": rows})


if __name__ == "__main__":
    main()
