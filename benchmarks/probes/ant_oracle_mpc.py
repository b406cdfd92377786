"""What can MPC earn on regmpc/AntGear30-v5 with a perfect model? (issue 16)

Issue 16 asks for 2500 over an Ant episode, where standing still earns about 1000. The learned
agents stand (916) but never walk. This asks whether the planning problem itself, at the paper's
35-step horizon and on Ant-v5's reward, has a walking answer: regmpc's own CEM planner optimises
action sequences scored on the true simulator (``mujoco.rollout`` from the environment's exact
state, each action held for the environment's frame skip), and the first action of each plan is
executed in the environment, as RegularizedMPC does on its learned model.

The simulator objective computes Ant-v5's reward from the rolled-out states: the torso's x
displacement over the step / dt + 1 while healthy (torso z in [0.2, 1.0]) - 0.5 |a|^2, nothing
after the first unhealthy step. Ant-v5's contact cost (5e-4 |clipped cfrc_ext|^2, at most about 0.04 a
step on these runs' environments) is left out of the plan's score; the environment's return,
which is what is printed, includes it.

    python benchmarks/probes/ant_oracle_mpc.py --steps 100 --json benchmarks/results/ant_oracle_mpc/cem_500x5_h35.json
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import torch
from mujoco import rollout

import regmpc  # noqa: F401  (registers the environments)
from regmpc.bench.oracle import STATE_SPEC, oracle_parser, play, run_and_write
from regmpc.common.rewards import ANT_CONTROL_COST, ANT_HEALTHY_Z

X, Z = 1, 3  # positions of qpos[0] and qpos[2] in that state vector (time comes first)


class SimulatorObjective:
    """Ant-v5's return of candidate action sequences, rolled out on the true MuJoCo model.

    :param env: an AntGear30-v5 environment (its unwrapped model and data are read, never stepped).
    :param threads: MuJoCo rollout threads.
    """

    def __init__(self, env: gym.Env, threads: int = 1) -> None:
        self.model = env.unwrapped.model  # type: ignore[attr-defined]
        self.data = env.unwrapped.data  # type: ignore[attr-defined]
        self.frame_skip = int(env.unwrapped.frame_skip)  # type: ignore[attr-defined]
        self.dt = float(env.unwrapped.dt)  # type: ignore[attr-defined]
        self.thread_data = [mujoco.MjData(self.model) for _ in range(threads)]
        self.state = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        """:param actions: (1, N, H, 8) in [-1, 1] (Ant's control range). :return: returns (1, N)."""
        mujoco.mj_getState(self.model, self.data, self.state, STATE_SPEC)
        sequences = actions[0].double().numpy()
        controls = np.repeat(sequences, self.frame_skip, axis=1)
        states, _ = rollout.rollout(self.model, self.thread_data, self.state[None], controls)
        after = states[:, self.frame_skip - 1 :: self.frame_skip]  # (N, H, nstate): the state after each env step
        x = np.concatenate([np.full((len(after), 1), self.state[X]), after[:, :, X]], axis=1)
        healthy = (after[:, :, Z] >= ANT_HEALTHY_Z[0]) & (after[:, :, Z] <= ANT_HEALTHY_Z[1])
        reward = (x[:, 1:] - x[:, :-1]) / self.dt + healthy - ANT_CONTROL_COST * (sequences**2).sum(-1)
        alive_before = np.concatenate([np.ones((len(after), 1)), np.cumprod(healthy, axis=1)[:, :-1]], axis=1)
        returns = (reward * alive_before).sum(1)
        return torch.as_tensor(returns, dtype=torch.float32)[None], {}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Play ``args.steps`` steps with MPC on the simulator objective; the result (and, every 10 steps,
    the result so far) is written to ``args.json``."""
    env = gym.make("regmpc/AntGear30-v5", include_cfrc_ext_in_observation=False)
    obs, _ = env.reset(seed=args.seed)

    def record(planned_from: np.ndarray, obs: np.ndarray, info: dict[str, Any], plan: torch.Tensor) -> dict[str, Any]:
        row: dict[str, Any] = {"x_velocity": float(info["x_velocity"]), "torso_z": float(env.unwrapped.data.qpos[2])}  # type: ignore[attr-defined]
        if args.record_plans:  # what benchmarks/probes/ant_planner_probe.py --plans asks a learned model about
            row |= {"obs": planned_from.tolist(), "plan": plan[0].tolist()}
        return row

    def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
        return {
            "return_per_step": float(sum(row["reward"] for row in rows)) / len(rows),
            "mean_x_velocity": float(np.mean([row["x_velocity"] for row in rows])),
            "final_torso_z": rows[-1]["torso_z"],
        }

    def progress(so_far: dict[str, Any]) -> str:
        recent_velocity = np.mean([row["x_velocity"] for row in so_far["rows"][-10:]])
        return (
            f" ({so_far['return_per_step']:.2f} a step), "
            f"last 10 steps x velocity {recent_velocity:.2f} m/s, torso z {so_far['final_torso_z']:.2f} m"
        )

    objective = SimulatorObjective(env, threads=args.threads)
    return play(args, env, obs, objective, torch.ones(8), record, summarise, progress)


def main() -> None:
    parser = oracle_parser(
        __doc__.split("\n\n")[0],
        steps=200,
        steps_help="environment steps to play (Ant's episode: 1000)",
        horizon=35,
        horizon_help="planning horizon (the paper's Ant: 35)",
    )
    parser.add_argument("--record-plans", action="store_true", help="also write each step's observation and plan")
    run_and_write(parser.parse_args(), run)


if __name__ == "__main__":
    main()
