"""Does planning in bfloat16 plan as well as float32? The same trained HalfCheetah-v5 model, the same start states.

    python benchmarks/planning_dtype_quality.py [--threads 2] [--start-states 32]

On the model and DAE that benchmarks/planners.py trains and caches (trained there on first use),
CEM and Adam, without and with the DAE, at their HalfCheetah-v5 zoo settings, plan once from a zero
warm start from each of ``--start-states`` simulator states, with ``planning_dtype`` float32 and
bfloat16 (forced, for every batch size) and the same random draws. Reported per dtype, as mean and
standard error over start states:

- imagined: the model's H-step return of the chosen plan (no penalty), under the plan's own dtype;
- real: the simulator's return of the same actions executed open-loop from the same state;
- rounding: |imagined in bfloat16 - imagined in float32| / |imagined in float32| of the *float32*
  plan, i.e. what bfloat16's rounding alone changes in the objective, plans held equal.
"""

from __future__ import annotations

import argparse
import pathlib

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.bench.plan_quality import ENV_ID, mean_and_error, planner_settings, real_return, start_states, train_model
from regmpc.models.frozen import FLOAT32, Precision

CACHE = pathlib.Path(__file__).resolve().parent / "cache" / "halfcheetah_model.zip"  # the one planners.py trains
PRECISIONS = {"float32": FLOAT32, "bfloat16": Precision(torch.bfloat16)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--start-states", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if not CACHE.exists():
        train_model(CACHE, 50_000, 50, args.seed)
    states = start_states(args.start_states)
    env = gym.make(ENV_ID)
    print(f"model: {CACHE}; torch {torch.__version__}, {args.threads} threads; {args.start_states} start states")
    print(f"{'planner':<8} {'regulariser':<11} {'dtype':<9} {'imagined':>16} {'real':>16} {'rounding':>9}")
    for planner in ("cem", "adam"):
        settings = planner_settings(planner)
        for regularizer in ("none", "dae"):
            overrides = {**settings, "reg_weight": settings["reg_weight"] if regularizer == "dae" else 0.0}
            agent = RegularizedMPC.load(CACHE, trusted=True, **overrides)
            policy = agent.policy
            initial = torch.zeros(1, policy.settings.horizon, policy.act_dim)
            results: dict[str, dict[str, list[float]]] = {name: {"imagined": [], "real": []} for name in PRECISIONS}
            rounding = []
            for index, (qpos, qvel, obs) in enumerate(states):
                obs_tensor = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
                plans = {}
                for name, precision in PRECISIONS.items():
                    policy.planning_dtype = precision
                    policy.seed_planning(args.seed + index)
                    with torch.no_grad():
                        plan, info = policy.plan(obs_tensor, initial)
                    plans[name] = plan
                    results[name]["imagined"].append(float(info["imagined_return"][0]))
                    results[name]["real"].append(real_return(env, qpos, qvel, policy.env_action(plan[0]).numpy()))
                imagined = {}
                for name, precision in PRECISIONS.items():
                    policy.planning_dtype = precision
                    with torch.no_grad():
                        _, evaluation = policy.objective(obs_tensor)(plans["float32"].unsqueeze(1))
                    imagined[name] = float(evaluation["rewards"].sum())
                rounding.append(abs(imagined["bfloat16"] - imagined["float32"]) / max(abs(imagined["float32"]), 1e-6))
            for name in PRECISIONS:
                column = f"{np.mean(rounding):9.4f}" if name == "bfloat16" else f"{'-':>9}"
                print(
                    f"{planner:<8} {regularizer:<11} {name:<9} {mean_and_error(results[name]['imagined'])} "
                    f"{mean_and_error(results[name]['real'])} {column}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
