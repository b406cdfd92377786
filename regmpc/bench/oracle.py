"""What the oracle-MPC scripts share: MPC with regmpc's CEM on an objective rolled out on the true
simulator (ant_oracle_mpc.py, pusher_oracle_mpc.py). Each script gives the environment, the
objective and what to record per step; the arguments, the MPC loop and the writing are here."""

from __future__ import annotations

import argparse
import json
import pathlib
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
import torch

from regmpc.bench.run import write_json
from regmpc.planning import CEMPlanner
from regmpc.planning.objective import Objective

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def oracle_parser(description: str, steps: int, steps_help: str, horizon: int, horizon_help: str) -> argparse.ArgumentParser:
    """The arguments every oracle script takes: CEM's sizes (PETS's 500 / 50 x 5 by default), the
    episode length, the horizon, the seed, MuJoCo's rollout threads and the JSON to write."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--steps", type=int, default=steps, help=steps_help)
    parser.add_argument("--horizon", type=int, default=horizon, help=horizon_help)
    parser.add_argument("--population", type=int, default=500)
    parser.add_argument("--elites", type=int, default=50)
    parser.add_argument("--iterations", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="MuJoCo rollout threads")
    parser.add_argument("--json", type=pathlib.Path, help="also write the result here")
    return parser


def shifted(plan: torch.Tensor) -> torch.Tensor:
    """The next step's warm start, as RegularizedMPC makes it: the plan moved one step on, zeros last.

    :param plan: (1, H, action_dim).
    """
    return torch.cat([plan[:, 1:], torch.zeros_like(plan[:, :1])], dim=1)


def play(
    args: argparse.Namespace,
    env: gym.Env,
    obs: np.ndarray,
    objective: Objective,
    bound: torch.Tensor,
    record: Callable[[np.ndarray, np.ndarray, dict[str, Any], torch.Tensor], dict[str, Any]],
    summarise: Callable[[list[dict[str, Any]]], dict[str, Any]],
    progress: Callable[[dict[str, Any]], str],
) -> dict[str, Any]:
    """Play up to ``args.steps`` steps from ``obs`` (the observation ``env`` was just reset to): plan
    with CEM on ``objective``, execute the plan's first action, warm-start the next plan with the rest.
    Every 10 steps (and at the episode's end) print a line and write the result so far to ``args.json``.

    :param bound: (action_dim,) the actions' bound; plans lie in [-bound, bound].
    :param record: the script's entries of a step's row, from (the observation planned from, the one
        stepped to, the step's info, the (1, H, action_dim) plan); the row also has its step, reward
        and imagined return (the plan's return on ``objective``).
    :param summarise: the script's entries of the result, from the rows so far.
    :param progress: the middle of the printed line, from the result so far.
    :return: the settings, steps, return, seconds, MuJoCo version and rows, with ``summarise``'s entries.
    """
    planner = CEMPlanner(population_size=args.population, n_elites=args.elites, iterations=args.iterations)
    generator = torch.Generator().manual_seed(args.seed)
    plan = torch.zeros(1, args.horizon, len(bound))
    rows: list[dict[str, Any]] = []
    start = time.perf_counter()

    def result() -> dict[str, Any]:
        common = {
            "settings": vars(args) | {"json": str(args.json) if args.json else None},
            "steps": len(rows),
            "return": float(sum(row["reward"] for row in rows)),
            "seconds": time.perf_counter() - start,
            "mujoco": mujoco.__version__,
        }
        return common | summarise(rows) | {"rows": rows}

    for step in range(args.steps):
        plan, info = planner.plan(objective, plan, -bound, bound, generator=generator)
        imagined = float(info["iteration_best"][-1, 0])
        planned_from = obs
        obs, reward, terminated, truncated, step_info = env.step(plan[0, 0].numpy())
        row = {"step": step + 1, "reward": float(reward), "imagined_return": imagined}
        rows.append(row | record(planned_from, obs, step_info, plan))
        if (step + 1) % 10 == 0 or terminated or truncated:
            so_far = result()
            print(
                f"step {step + 1}: return so far {so_far['return']:.1f}{progress(so_far)}, "
                f"planned {imagined:.1f} over {args.horizon} steps ({so_far['seconds']:.0f} s)",
                flush=True,
            )
            if args.json is not None:
                write_json(args.json, so_far)
        if terminated or truncated:
            break
        plan = shifted(plan)
    return result()


def run_and_write(args: argparse.Namespace, run: Callable[[argparse.Namespace], dict[str, Any]]) -> None:
    """Run ``run(args)``, print its result without the per-step rows and write it to ``args.json``."""
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
    result = run(args)
    print(json.dumps({key: value for key, value in result.items() if key != "rows"}, indent=1))
    if args.json is not None:
        write_json(args.json, result)
