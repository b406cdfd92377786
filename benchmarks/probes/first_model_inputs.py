"""The first planned episode of a bench run, on the model fitted to the random episode, with the
threshold below which a model input counts as constant (``MIN_INPUT_STD``) as shipped or as another.

    python benchmarks/probes/first_model_inputs.py [--grid benchmarks/grids/pets_tasks.yml]
        [--task regmpc/Pusher7DoF-v0] [--seed 1] [--agents cem cem_dae adam adam_dae]
        [--min-input-std 1e-6] [--threads 1]

Each agent is built as ``regmpc bench run`` builds it (the grid's settings, the run's seed) and
trained for two episodes, so the first is the same random episode as the bench run's and the second
is planned on the model (and regulariser) fitted to it. ``--min-input-std 1e-6`` is 0.5.1's
threshold: Pusher's seed 1 grazes the object in its random episode (spread 3e-6 m), which 0.5.1
standardised by that spread (``benchmarks/random_episode_spreads.py`` lists such inputs). Prints, per
agent, the second episode's return, the model's one-step error on it, and the imagined return and
planning gain of its executed plans (``episode_history``'s fields).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch

import regmpc.models.dynamics
import regmpc.models.regularizer
from regmpc.bench.grid import load_grid
from regmpc.bench.run import make_agent, select_runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", default="benchmarks/grids/pets_tasks.yml")
    parser.add_argument("--task", default="regmpc/Pusher7DoF-v0")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--agents", nargs="+", default=["cem", "cem_dae", "adam", "adam_dae"])
    parser.add_argument("--min-input-std", type=float, default=None, help="default: the package's MIN_INPUT_STD")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if args.min_input_std is not None:
        # Read when a model is built, so setting the modules' name is enough for the models built below.
        regmpc.models.dynamics.MIN_INPUT_STD = args.min_input_std
        regmpc.models.regularizer.MIN_INPUT_STD = args.min_input_std
    threshold = regmpc.models.dynamics.MIN_INPUT_STD
    for spec in select_runs(load_grid(args.grid), agents=args.agents, seeds=[args.seed], tasks=[args.task]):
        started = time.perf_counter()
        env = gym.make(spec.task, **spec.env_kwargs)
        agent = make_agent(spec, env)
        assert env.spec is not None and env.spec.max_episode_steps is not None
        agent.learn(2 * env.spec.max_episode_steps)
        first, second = agent.episode_history[:2]
        print(
            f"{spec.agent} seed {spec.seed} (MIN_INPUT_STD {threshold:g}): random episode {first['ep_return']:.1f}, "
            f"episode 2 return {second['ep_return']:.1f}, "
            f"model_error_1 {second['model_error_1']:.3g}, imagined {second['imagined_return']:.1f}, "
            f"planning_gain {second['planning_gain']:.1f} ({time.perf_counter() - started:.0f} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
