"""Do the faster planning paths plan as well as 0.5.4's? The shipped HalfCheetah-v5 Adam + DAE config on one
trained model, the same start states and random draws.

    python benchmarks/compiled_plan_quality.py [--threads 1] [--start-states 32]

On a model and DAE with the shipped HalfCheetah-v5 Adam settings (PETS's ensemble of 5, TS-infinity with 5
particles, the DAE of noise 0.2) fitted once on random-action data (trained and cached on first use, in
``cache/halfcheetah_shipped_adam.zip``), the shipped planner plans once from a zero warm start from each of
``--start-states`` simulator states, the same draws for every variant:

- ``float32``: eager, every product in float32, which is what 0.5.4's ``"auto"`` computed these batches in;
- ``auto``: eager, this version's ``"auto"`` (on a CPU with AVX512-BF16 and no AMX the DAE's windows in bfloat16);
- ``compiled``: ``planning_compile=True`` with ``"auto"`` (without AMX every product autograd records in bfloat16).

Reported as mean ± standard error over start states: imagined, the model's return of the plan on the planning
reward (no penalty); real, the simulator's return (the environment's reward) of the same actions executed
open-loop from the same state; and ms per planning step.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.bench.plan_quality import ENV_ID, mean_and_error, real_return, start_states, train_model
from regmpc.common.configs import config_settings

CACHE = pathlib.Path(__file__).resolve().parent / "cache" / "halfcheetah_shipped_adam.zip"
VARIANTS = {
    "float32": dict(planning_dtype="float32", planning_compile=False),
    "auto": dict(planning_dtype="auto", planning_compile=False),
    "compiled": dict(planning_dtype="auto", planning_compile=True),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--start-states", type=int, default=32)
    parser.add_argument("--data-steps", type=int, default=20_000, help="random transitions the cached model is fitted on")
    parser.add_argument("--epochs", type=int, default=20, help="passes of that fit")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    settings = config_settings("regmpc_adam", ENV_ID)
    if not CACHE.exists():
        train_model(CACHE, args.data_steps, args.epochs, args.seed, settings)
    states = start_states(args.start_states)
    env = gym.make(ENV_ID)
    print(f"model: {CACHE}; torch {torch.__version__}, {args.threads} thread(s); {args.start_states} start states")
    print(f"{'variant':<9} {'imagined':>16} {'real':>16} {'ms/step':>8}")
    for name, variant in VARIANTS.items():
        policy = RegularizedMPC.load(CACHE, **variant).policy
        initial = torch.zeros(1, policy.settings.horizon, policy.act_dim)
        imagined, real, seconds = [], [], []
        for index, (qpos, qvel, obs) in enumerate(states):
            policy.seed_planning(args.seed + index)
            started = time.perf_counter()
            with torch.no_grad():
                plan, info = policy.plan(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0), initial)
            if index > 0:  # the first call of the compiled variant compiles
                seconds.append(time.perf_counter() - started)
            imagined.append(float(info["imagined_return"][0]))
            real.append(real_return(env, qpos, qvel, policy.env_action(plan[0]).numpy()))
        print(f"{name:<9} {mean_and_error(imagined)} {mean_and_error(real)} {1000 * np.median(seconds):8.1f}", flush=True)


if __name__ == "__main__":
    main()
