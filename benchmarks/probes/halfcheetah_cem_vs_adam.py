"""Why does CEM + DAE learn HalfCheetah-v5 so much worse than Adam + DAE (issue 47 item 3)? Ask it on one
model: load an agent a run saved (its ensemble and DAE fitted on its own episodes) and, from states of its
last training episode, plan with Adam (the agent's own planner) and with CEM variants on that same model,
objective and penalty weight.

For each planner, from each start state: the plan's imagined reward over the horizon (the planning reward,
which for the shipped config is the shaped one) and the reward HalfCheetah-v5 pays for the same actions from
the same state (open loop), and, from the first ``--closed-loop`` states, the return of ``--closed-loop-steps``
steps of MPC (replanning every step, as training does). HalfCheetah's observation is its state but for the x
position, which the reward does not see, so a state is rebuilt from an observation exactly.

    python benchmarks/probes/halfcheetah_cem_vs_adam.py \\
        benchmarks/results/speed_halfcheetah/0.6.1/HalfCheetah-v5/adam_dae/seed0 --states 8

RUN: a run folder of ``regmpc bench run`` with ``agent.zip`` and ``replay_buffer.npz`` (the buffer is kept
beside a complete run's agent, gitignored: rerun the run on this machine to have it).
"""

from __future__ import annotations

import argparse
import pathlib
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.bench.plan_quality import closed_loop_return, mean_and_error, real_return

ENV_ID = "HalfCheetah-v5"


def variants() -> dict[str, dict[str, Any]]:
    """Load overrides of each planner; CEM's population is 200 so that with the agent's particles a CEM step
    sends as many rows through the model as the shipped CEM's 500 x 30 x 5 on one network."""
    population = {"population_size": 200, "n_elites": 20}
    cem = {**population, "iterations": 5}
    return {
        "adam (the agent's)": {},
        "adam, no DAE": {"reg_weight": 0.0},
        "adam x 5 iterations": {"planner_kwargs": {"iterations": 5, "learning_rate": 0.1}},
        "cem 200/20 x 5": {"planner": "cem", "planner_kwargs": cem},
        "cem, best sample": {"planner": "cem", "planner_kwargs": {**cem, "execute": "best"}},
        "cem, std 0.25": {"planner": "cem", "planner_kwargs": {**cem, "initial_std": 0.25}},
        "cem, no DAE": {"planner": "cem", "planner_kwargs": cem, "reg_weight": 0.0},
        "cem 100/10 x 10": {"planner": "cem", "planner_kwargs": {"population_size": 100, "n_elites": 10, "iterations": 10}},
        "cem 200/20 x 10": {"planner": "cem", "planner_kwargs": {**cem, "iterations": 10}},
        "cem 400/40 x 5": {"planner": "cem", "planner_kwargs": {**cem, "population_size": 400, "n_elites": 40}},
        "icem 200/20 x 5": {"planner": "icem", "planner_kwargs": cem},
        "icem, white noise": {"planner": "icem", "planner_kwargs": {**cem, "beta": 0.0}},
        "adam from 2 cem": {"planner_kwargs": {"cem_init_iterations": 2, "cem_kwargs": population}},
    }


def state_of(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """HalfCheetah's (qpos, qvel) from its 17 observations (x position 0: the reward does not see it)."""
    return np.concatenate([[0.0], obs[:8]]), obs[8:17].copy()


def open_loop(agent: RegularizedMPC, env: gym.Env, observations: np.ndarray) -> tuple[list[float], list[float], float]:
    policy, imagined, real, seconds = agent.policy, [], [], []
    low, high = -torch.ones(policy.act_dim), torch.ones(policy.act_dim)
    for obs in observations:
        start = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
        objective = policy.objective(start)
        started = time.perf_counter()
        with torch.no_grad():
            plan, _ = policy.planner.plan(objective, torch.zeros(1, policy.settings.horizon, policy.act_dim), low, high)
            seconds.append(time.perf_counter() - started)
            _, info = objective(plan.unsqueeze(1))
        imagined.append(float(info["rewards"].sum()))
        real.append(real_return(env, *state_of(obs), policy.env_action(plan[0]).numpy()))
    return imagined, real, 1000 * float(np.mean(seconds))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=pathlib.Path, help="a run folder with agent.zip and replay_buffer.npz")
    parser.add_argument("--states", type=int, default=8, help="start states, evenly spaced over the last episode")
    parser.add_argument("--closed-loop", type=int, default=2, help="start states (the first ones) to run MPC from")
    parser.add_argument("--closed-loop-steps", type=int, default=100)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variants", nargs="+", choices=list(variants()), help="the planners to run (default: all)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    probe = RegularizedMPC.load(args.run / "agent.zip")
    probe.load_replay_buffer(args.run / "replay_buffer.npz")
    assert probe.replay_buffer is not None
    size = probe.replay_buffer.size()
    last_episode = probe.replay_buffer.observations[max(0, size - 1000) : size, 0]
    observations = last_episode[np.linspace(0, len(last_episode) - 1, args.states).astype(int)]
    env = gym.make(ENV_ID)
    print(f"{args.run}: {size} transitions, {probe.n_model_fits} fits; {args.states} states of the last episode")
    print(f"horizon {probe.horizon}, reward {probe.reward_origin.get('reward_fn')}, reg_weight {probe.reg_weight}")
    print(f"{'planner':<20} {'ms/plan':>8} {'imagined':>16} {'real (open loop)':>17} {'closed loop':>12}")
    for name, overrides in variants().items():
        if args.variants and name not in args.variants:
            continue
        agent = RegularizedMPC.load(args.run / "agent.zip", seed=args.seed, **overrides)
        open_loop(agent, env, observations[:1])  # untimed: a compiled planner compiles here
        imagined, real, ms = open_loop(agent, env, observations)
        closed = [
            closed_loop_return(agent, env, *state_of(obs), args.closed_loop_steps) for obs in observations[: args.closed_loop]
        ]
        print(
            f"{name:<20} {ms:8.0f} {mean_and_error(imagined):>16} {mean_and_error(real):>17} "
            f"{' '.join(f'{value:.0f}' for value in closed):>12}",
            flush=True,
        )


if __name__ == "__main__":
    main()
