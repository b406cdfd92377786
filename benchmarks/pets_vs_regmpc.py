"""Planning cost of PETS (5 members x 20 particles) against RegularizedMPC (one network) on HalfCheetah-v5.

    python benchmarks/pets_vs_regmpc.py [--threads 2] [--repeats 3]

Equal planning budgets: CEM with population 500, 50 elites, horizon 30, 5 iterations for both;
the same 3 x 200 swish network per member. Prints ms per action (one planning step for one
observation) and the ratio of matrix-product FLOPs per action. RegularizedMPC is timed without a
regulariser and with its DAE; PETS without one, as PETS runs.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch

from regmpc import PETS, RegularizedMPC
from regmpc.models.frozen import PLANNING_DTYPES

CEM = dict(population_size=500, n_elites=50, iterations=5)
PLANNING = dict(planner="cem", planner_kwargs=CEM, horizon=30)


def ms_per_action(agent, obs: torch.Tensor, repeats: int) -> float:
    initial = torch.zeros(1, agent.horizon, agent.policy.act_dim)
    best = float("inf")
    with torch.no_grad():  # as predict() plans
        agent.policy.plan(obs, initial)  # warm-up
        for _ in range(repeats):
            started = time.perf_counter()
            agent.policy.plan(obs, initial)
            best = min(best, time.perf_counter() - started)
    return 1000 * best


def flops_per_action(agent) -> float:
    """Matrix-product FLOPs of the model (and DAE) evaluations in one planning step."""
    policy = agent.policy
    rows = CEM["population_size"] * max(policy.settings.n_particles, 1)
    per_row = policy.dynamics.flops_per_prediction()
    if policy.regularizer is not None:
        per_row += policy.regularizer.flops_per_window()  # type: ignore[union-attr]
    return float(per_row * rows * PLANNING["horizon"] * CEM["iterations"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--planning-dtype", choices=PLANNING_DTYPES, default="float32")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    env = gym.make("HalfCheetah-v5")
    obs = torch.as_tensor(env.reset(seed=0)[0], dtype=torch.float32).unsqueeze(0)
    planning = {**PLANNING, "planning_dtype": args.planning_dtype}
    agents = {
        "RegularizedMPC, no regulariser": RegularizedMPC(env, regularizer="none", seed=0, **planning),
        "RegularizedMPC + DAE": RegularizedMPC(env, regularizer="dae", reg_weight=1.0, seed=0, **planning),
        "PETS 5 x 20, TS-inf": PETS(env, seed=0, **planning),
    }
    baseline_flops = flops_per_action(agents["RegularizedMPC, no regulariser"])
    print(f"torch {torch.__version__}, {args.threads} threads; CEM 500/50, horizon 30, 5 iterations; {args.planning_dtype}")
    print(f"{'agent':<32} {'ms/action':>10} {'GFLOP/action':>13} {'FLOP ratio':>11} {'time ratio':>11}")
    baseline_ms = None
    for name, agent in agents.items():
        flops, ms = flops_per_action(agent), ms_per_action(agent, obs, args.repeats)
        baseline_ms = baseline_ms or ms
        print(f"{name:<32} {ms:10.1f} {flops / 1e9:13.2f} {flops / baseline_flops:11.1f} {ms / baseline_ms:11.1f}", flush=True)


if __name__ == "__main__":
    main()
