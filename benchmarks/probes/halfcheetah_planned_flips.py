"""Are HalfCheetah's flips planned? Replay a campaign run's first episodes and print, step by step
around the first flip, the real pitch beside the pitch the executed plan imagined (issue 16).

Builds the run's agent exactly as ``regmpc bench run`` does (same grid entry, seed and one torch
thread, so the episodes replay the committed run's returns), records after every step the real
observation and the plan the agent acted on (``policy.last_plan_info``: its imagined trajectory,
return and penalty), and prints the steps before and after the first ``|pitch| > pi/2``.

    python benchmarks/probes/halfcheetah_planned_flips.py --agent adam_dae_ens5_h15 --seed 0 --steps 3000

Its output on 2026-12-17 (MuJoCo 4.1.0): episodes -196.8, -171.5, -197.7, the committed run's; the
first flip at step 22 of episode 3, after plans whose imagined pitch peaked at the horizon's last
step (1-2.8 rad from step 5 on) and imagined 10-30 over 15 steps while reality paid about 1 a step.
"""

from __future__ import annotations

import argparse
import json
import pathlib
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor

from regmpc.bench.grid import load_grid
from regmpc.bench.run import TimedEnv, make_agent

PITCH, X_VELOCITY = 1, 8  # HalfCheetah-v5's observation: qpos[1:] then qvel


class PlanRecorder(BaseCallback):
    """After every step: the real pitch and x velocity, and the executed plan's imagined pitch."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[dict[str, Any]] = []

    def _on_step(self) -> bool:
        obs = self.locals["new_obs"][0]
        row: dict[str, Any] = {"t": self.num_timesteps, "pitch": float(obs[PITCH]), "vx": float(obs[X_VELOCITY])}
        row["reward"] = float(self.locals["rewards"][0])
        info = getattr(self.model.policy, "last_plan_info", None)
        if info is not None and self.num_timesteps > getattr(self.model, "learning_starts", 0):
            row["imagined_pitch"] = info["trajectory"][0, :, PITCH].tolist()
            row["imagined_return"] = float(info["imagined_return"][0])
            row["penalty"] = None if info["penalty"] is None else float(info["penalty"][0])
        self.rows.append(row)
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--grid", default="benchmarks/grids/halfcheetah_ablation.yml")
    parser.add_argument("--agent", default="adam_dae_ens5_h15")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=3000, help="environment steps to replay")
    parser.add_argument("--json", type=pathlib.Path, help="also write every step's record here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    spec = next(
        (s for s in load_grid(args.grid) if s.agent == args.agent and s.seed == args.seed and s.task == "HalfCheetah-v5"),
        None,
    )
    if spec is None:
        raise SystemExit(f"{args.grid} has no HalfCheetah-v5 run of agent {args.agent!r} with seed {args.seed}")
    env = Monitor(TimedEnv(gym.make(spec.task, **spec.env_kwargs)))
    agent = make_agent(spec, env)
    recorder = PlanRecorder()
    agent.learn(args.steps, callback=recorder)
    print("episode returns:", ", ".join(f"{r:.1f}" for r in env.get_episode_rewards()))
    if args.json:
        args.json.write_text(json.dumps(recorder.rows))
    planned = [row for row in recorder.rows if "imagined_pitch" in row]
    first = next((i for i, row in enumerate(planned) if abs(row["pitch"]) > np.pi / 2), None)
    if first is None:
        print("no flip in the planned steps")
        return
    print(f"first flip at step {planned[first]['t']}")
    print("| step | pitch | x velocity | reward | imagined return | penalty | imagined pitch: max, last step |")
    print("|---:|---:|---:|---:|---:|---:|---|")
    for row in planned[max(0, first - 25) : first + 8]:
        imagined = np.array(row["imagined_pitch"])
        penalty = "-" if row["penalty"] is None else f"{row['penalty']:.2f}"
        print(
            f"| {row['t']} | {row['pitch']:.2f} | {row['vx']:.2f} | {row['reward']:.2f} | {row['imagined_return']:.1f} "
            f"| {penalty} | {imagined.max():.2f}, {imagined[-1]:.2f} |"
        )


if __name__ == "__main__":
    main()
