"""The paper's Fig. 3: CEM and Adam optimising one plan on a model trained for 5 episodes, with and
without the DAE; imagined against real return of each iteration's best candidate.

    python benchmarks/figure3.py [--threads 2] [--iterations 50] [--envs regmpc/CartpoleSwingup-v0 HalfCheetah-v5]

For each task, an agent with the shipped Adam + DAE settings (zoo_configs/regmpc_adam.yml) learns for
5 episodes (cached in benchmarks/cache/, so a second call only plans); from time step 50 of a
seeded episode, `regmpc plot optimisation` then runs CEM and Adam (each at its shipped settings,
``--iterations`` iterations, from a zero plan) with the agent's DAE penalty and without. Writes
benchmarks/results/figure3/<task>.png and .json and prints, per optimiser and variant, the imagined
and real return of the first and last iteration's best candidate.
"""

from __future__ import annotations

import argparse
import json
import pathlib

import torch

from regmpc import RegularizedMPC
from regmpc.app.commands import make_env
from regmpc.app.optimisation_plot import plot_optimisation, shipped_planners, trace_optimisation
from regmpc.common.archive import atomic_destination
from regmpc.common.configs import config_settings

ROOT = pathlib.Path(__file__).parent
EPISODES = 5


def trained_agent(env_id: str, seed: int) -> RegularizedMPC:
    """The 5-episode Adam + DAE agent of ``env_id``, trained on first use and cached."""
    cache = ROOT / "cache" / f"figure3_{env_id.replace('/', '-')}_seed{seed}.zip"
    env = make_env(env_id)
    if cache.exists():
        return RegularizedMPC.load(cache, env=env)
    episode_steps = env.spec.max_episode_steps if env.spec is not None else None
    if episode_steps is None:
        raise ValueError(f"{env_id} has no episode length to count {EPISODES} episodes in.")
    agent = RegularizedMPC(env, seed=seed, **config_settings("regmpc_adam", env_id))
    agent.learn(EPISODES * episode_steps, progress_bar=True)
    cache.parent.mkdir(exist_ok=True)
    agent.save(cache)
    return agent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--step", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", nargs="+", default=["regmpc/CartpoleSwingup-v0", "HalfCheetah-v5"])
    parser.add_argument("--out", default=str(ROOT / "results" / "figure3"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"torch {torch.__version__}, {args.threads} threads; {args.iterations} iterations from step {args.step}")
    columns = f"{'imagined first':>14} {'real first':>10} {'imagined last':>13} {'real last':>9}"
    print(f"{'task':<28} {'optimiser':<9} {'variant':<15} {columns}")
    for env_id in args.envs:
        agent = trained_agent(env_id, args.seed)
        traces = trace_optimisation(agent, make_env(env_id), shipped_planners(env_id, args.iterations), args.step, args.seed)
        stem = out / env_id.replace("/", "-")
        plot_optimisation(traces, stem.with_suffix(".png"), f"{env_id}: model of {EPISODES} episodes, step {args.step}")
        with atomic_destination(stem.with_suffix(".json")) as temporary:
            temporary.write_text(json.dumps([trace.as_dict() for trace in traces], indent=1))
        for trace in traces:
            variant = "with DAE" if trace.regularised else "no regulariser"
            print(
                f"{env_id:<28} {trace.planner:<9} {variant:<15} {trace.imagined[0]:14.2f} {trace.real[0]:10.2f} "
                f"{trace.imagined[-1]:13.2f} {trace.real[-1]:9.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
