"""Is Ant's standing the planner's or the model's? Plan from real states with several planners on one
learned model, and play each plan open loop on the true simulator from the same state (issue 16).

On regmpc/AntGear30-v5 the Adam planner's objective *falls* over its iterations (``planning_gain``
-0.7 to -9.5 from episode 4 on, +1 to +6 on HalfCheetah), so the executed plans are mostly the warm
start. This loads an agent saved by ``regmpc bench run``'s checkpoint (model and DAE fitted on the
episodes so far) and, from states of its last episode (27-dimensional observations without the
contact forces: qpos[2:] and qvel, which with any x, y give MuJoCo's exact state), compares:

- the agent's own planner (from a zero start here, not the agent's warm start);
- the same with common random numbers ("crn": every objective call of one plan reuses one seed,
  so the sampled model transitions are the same at every iteration and Adam ascends one function);
- other learning rates and iteration counts, and CEM (PETS's 500/50 x 5);
- the zero plan (no optimisation), and Adam and CEM without the DAE's penalty;
- with ``--plans``, from states of a walking run of benchmarks/probes/ant_oracle_mpc.py, the plan CEM found
  there on the true simulator: what the learned model and the DAE make of a walking plan.

For each: the regularised objective the plan reaches (evaluated again on 8 fixed noise seeds), its imagined
reward over the horizon, and the reward the true simulator pays for the same actions from the same
state over the same horizon (stopping at the first unhealthy step, as Ant-v5 does).

    python benchmarks/probes/ant_planner_probe.py CHECKPOINT --states 10 --json \
        benchmarks/results/ant_planner_probe/seed1_episode3.json
    python benchmarks/probes/ant_planner_probe.py CHECKPOINT --states 10 --control-weight 0.05 --json \
        benchmarks/results/ant_planner_probe/seed1_episode3_control0.05.json
    python benchmarks/probes/ant_planner_probe.py CHECKPOINT \
        --plans benchmarks/results/ant_oracle_mpc/cem_500x5_h35_plans40.json \
        --every 4 --json benchmarks/results/ant_planner_probe/seed1_episode5_walking_states.json

CHECKPOINT: a run's ``checkpoint/`` folder, here seed 1 of antgear30_no_contacts.yml's
``adam_dae_ens5_epochs300_restarts0.2`` after episode 3 (the first two) and 5 (the third); checkpoints
are removed when a run completes, so rerunning these needs a run stopped at that point.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import pathlib
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch

import regmpc  # noqa: F401  (registers the environments)
from regmpc import RegularizedMPC
from regmpc.bench.run import write_json
from regmpc.common.rewards import ANT_CONTROL_COST, ant_reward
from regmpc.planning import AdamPlanner, CEMPlanner, Planner

EVALUATION_SEEDS = range(1000, 1008)


class CommonRandomNumbers:
    """An objective whose every call draws the same model noise: the generator is reseeded first."""

    def __init__(self, objective: Any, generator: torch.Generator, seed: int) -> None:
        self.objective, self.generator, self.seed = objective, generator, seed

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        self.generator.manual_seed(self.seed)
        return self.objective(actions)


def planners() -> dict[str, tuple[Planner, bool, bool]]:
    """name -> (planner, common random numbers, with the DAE's penalty)."""
    return {
        "adam lr 0.075 x10 (the agent's)": (AdamPlanner(0.075, 10, restart_scale=0.2), False, True),
        "adam lr 0.075 x10, crn": (AdamPlanner(0.075, 10, restart_scale=0.2), True, True),
        "adam lr 0.02 x10, crn": (AdamPlanner(0.02, 10, restart_scale=0.2), True, True),
        "adam lr 0.02 x30, crn": (AdamPlanner(0.02, 30, restart_scale=0.2), True, True),
        "adam lr 0.075 x30, crn": (AdamPlanner(0.075, 30, restart_scale=0.2), True, True),
        "adam lr 0.075 x30, crn, no DAE": (AdamPlanner(0.075, 30, restart_scale=0.2), True, False),
        "cem 500/50 x5": (CEMPlanner(population_size=500, n_elites=50, iterations=5), False, True),
        "cem 500/50 x5, no DAE": (CEMPlanner(population_size=500, n_elites=50, iterations=5), False, False),
    }


def with_control_weight(obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor, weight: float) -> torch.Tensor:
    """The agent's Ant-v5 reward with ``weight`` in place of Ant-v5's control-cost weight."""
    return ant_reward(obs, action, next_obs) + (ANT_CONTROL_COST - weight) * (action**2).sum(-1)


def real_return(env: gym.Env, obs: np.ndarray, actions: np.ndarray) -> tuple[float, float]:
    """Ant-v5's reward for ``actions`` (H, 8) played open loop from the state ``obs`` shows; and the
    mean x velocity. Stops at the first unhealthy step."""
    unwrapped: Any = env.unwrapped
    qpos = np.concatenate([[0.0, 0.0], obs[:13]])
    unwrapped.set_state(qpos, obs[13:27])
    total, velocities = 0.0, []
    for action in actions:
        _, reward, terminated, _, info = env.step(action)
        total += float(reward)
        velocities.append(float(info["x_velocity"]))
        if terminated:
            break
    return total, float(np.mean(velocities))


def start_states(args: argparse.Namespace) -> tuple[np.ndarray, torch.Tensor | None]:
    """(S, 27) states to plan from, and (S, H, 8) plans recorded there by ant_oracle_mpc.py, or None:
    ``--states`` states spread over the checkpoint's last episode, or every ``--every``-th step of
    ``--plans``'s run."""
    if args.plans is None:
        observations = np.load(args.checkpoint / "replay_buffer.npz")["observations"][-1000:, 0]
        return observations[np.linspace(50, 950, args.states).astype(int)], None
    rows = json.loads(args.plans.read_text())["rows"][args.every - 1 :: args.every]
    if not rows or "plan" not in rows[0]:
        raise SystemExit(f"{args.plans} holds no recorded plans (run ant_oracle_mpc.py with --record-plans)")
    return np.array([row["obs"] for row in rows]), torch.tensor([row["plan"] for row in rows], dtype=torch.float32)


def probe(args: argparse.Namespace) -> dict[str, Any]:
    agent = RegularizedMPC.load(args.checkpoint / "agent.zip", device="cpu")
    policy = agent.policy
    if args.control_weight is not None:
        reward_fn = functools.partial(with_control_weight, weight=args.control_weight)
        policy.settings = dataclasses.replace(policy.settings, reward_fn=reward_fn)
    policy.seed_planning(args.seed)
    generator = policy.generator
    assert generator is not None
    states, recorded_plans = start_states(args)
    horizon, act_dim = policy.settings.horizon, policy.act_dim
    low, high = -torch.ones(act_dim), torch.ones(act_dim)
    env = gym.make("regmpc/AntGear30-v5", include_cfrc_ext_in_observation=False)
    env.reset(seed=args.seed)
    zero = torch.zeros(1, horizon, act_dim)
    rows: list[dict[str, Any]] = []
    for index, state in enumerate(states):
        obs = torch.as_tensor(state, dtype=torch.float32)[None]
        objective, unregularised = policy.objective(obs), policy.objective(obs, regularizer=None)
        candidates: dict[str, tuple[torch.Tensor, float, float]] = {"zero plan": (zero, 0.0, 0.0)}
        if recorded_plans is not None:
            candidates["CEM on the true simulator (recorded)"] = (recorded_plans[index][None], 0.0, 0.0)
        for name, (planner, crn, regularised) in planners().items():
            started = time.perf_counter()
            planned = objective if regularised else unregularised
            planned = CommonRandomNumbers(planned, generator, args.seed + index) if crn else planned
            plan, info = planner.plan(planned, zero, low, high, generator=generator)
            best = info["iteration_best"]
            candidates[name] = (plan, float(best[-1, 0] - best[0, 0]), time.perf_counter() - started)
        plans = torch.stack([plan[0] for plan, _, _ in candidates.values()])[None]  # (1, C, H, A)
        scores, rewards, penalties = [], [], []
        with torch.no_grad():
            for seed in EVALUATION_SEEDS:  # all candidates in one call per noise draw
                generator.manual_seed(seed)
                score, info = objective(plans)
                scores.append(score[0])
                rewards.append(info["rewards"][0].sum(-1))
                penalty = info["penalty"]  # None for an agent without a regulariser
                penalties.append(torch.full_like(score[0], float("nan")) if penalty is None else penalty[0])
        score, reward, penalty = (torch.stack(values).mean(0) for values in (scores, rewards, penalties))
        for column, (name, (plan, gain, seconds)) in enumerate(candidates.items()):
            real, velocity = real_return(env, state, plan[0].numpy())
            rows.append(
                {
                    "state": index,
                    "planner": name,
                    "objective": float(score[column]),
                    "imagined_reward": float(reward[column]),
                    "penalty": float(penalty[column]),
                    "real_reward": real,
                    "real_x_velocity": velocity,
                    "gain": gain,
                    "seconds": seconds,
                    "mean_abs_action": float(plan.abs().mean()),
                }
            )
        print(f"state {index + 1}/{len(states)} done", flush=True)
    paths = {key: str(value) for key, value in vars(args).items() if isinstance(value, pathlib.Path)}
    return {"settings": {**vars(args), **paths}, "rows": rows}


def table(result: dict[str, Any]) -> str:
    lines = [
        "| planner | objective | imagined reward | penalty | real reward | real x velocity | gain | mean abs action | s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    names = list(dict.fromkeys(row["planner"] for row in result["rows"]))
    for name in names:
        rows = [row for row in result["rows"] if row["planner"] == name]

        def mean(key: str, rows: list[dict[str, Any]] = rows) -> float:
            return float(np.mean([row[key] for row in rows]))

        lines.append(
            f"| {name} | {mean('objective'):.1f} | {mean('imagined_reward'):.1f} | {mean('penalty'):.2f} | "
            f"{mean('real_reward'):.1f} | {mean('real_x_velocity'):.2f} | {mean('gain'):.2f} | "
            f"{mean('mean_abs_action'):.2f} | {mean('seconds'):.2f} |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoint", type=pathlib.Path, help="a bench run's checkpoint folder (agent.zip, replay_buffer.npz)")
    parser.add_argument("--states", type=int, default=10, help="start states, spread over the last episode")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--control-weight", type=float, help="plan on Ant-v5's reward with this control-cost weight (default: the agent's own)"
    )
    parser.add_argument("--plans", type=pathlib.Path, help="plan from the states of ant_oracle_mpc.py --record-plans's JSON")
    parser.add_argument("--every", type=int, default=4, help="with --plans: every this many steps")
    parser.add_argument("--json", type=pathlib.Path, help="also write every row here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    result = probe(args)
    print(table(result))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.json, result)


if __name__ == "__main__":
    main()
