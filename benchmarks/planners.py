"""Every planner, with and without the DAE, on one fixed trained HalfCheetah-v5 model.

    python benchmarks/planners.py [--threads 2] [--start-states 8] [--retrain]

The model and the DAE are trained once on random-action HalfCheetah-v5 data (``--data-steps``
transitions, ``--epochs`` passes) and saved to ``benchmarks/cache/halfcheetah_model.zip``; later
runs reuse that file (``--retrain`` rebuilds it). The paper's question, "does planning exploit the
model?", is then asked of each planner: from each of ``--start-states`` simulator states it plans
once from a zero warm start with the settings of the planner's HalfCheetah-v5 entry in
zoo_configs/ (``reg_weight`` 0 for "none"), executes the whole plan open-loop in the simulator from
that same state, and reports:

- ms per action: the planner's wall time for one plan (best of ``--rounds`` timings per state,
  averaged over states);
- sequences per action: action sequences the planner sent through the model (Adam: restarts x
  (iterations + 1), each also back-propagated);
- imagined: the model's H-step return of the chosen plan (the reward alone, no penalty);
- real: the simulator's return of the same actions from the same state;
- gap: imagined - real, the amount by which the plan exploits the model's errors;
- (with the DAE, ``reg_weight`` is the config's unless ``--reg-weight`` sets one for all);
- closed loop: the simulator's return of ``--closed-loop-steps`` steps of MPC (replanning every
  step, warm starts threaded through ``predict``'s state) from the first start state.

Start states are reached by random actions from ``reset(seed=i)`` (i * 25 steps), so they lie
where the training data lies.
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
from regmpc.bench.plan_quality import ENV_ID, closed_loop_return, planner_settings, real_return, start_states, train_model
from regmpc.planning import planner_names

ROOT = pathlib.Path(__file__).resolve().parent.parent
CACHE = ROOT / "benchmarks" / "cache" / "halfcheetah_model.zip"


class CountingObjective:
    """Passes calls through to an objective, counting the candidate sequences per planning problem."""

    def __init__(self, objective: Any) -> None:
        self.objective, self.sequences = objective, 0

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        self.sequences += actions.shape[1]
        return self.objective(actions)


def measure(agent: RegularizedMPC, states: list, env: gym.Env, rounds: int) -> dict[str, float]:
    policy = agent.policy
    low, high = -torch.ones(policy.act_dim), torch.ones(policy.act_dim)
    rows = []
    for qpos, qvel, obs in states:
        obs_tensor = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
        initial = torch.zeros(1, policy.settings.horizon, policy.act_dim)
        best = float("inf")
        for _ in range(rounds):
            objective = CountingObjective(policy.objective(obs_tensor))
            started = time.perf_counter()
            with torch.no_grad():
                plan, _ = policy.planner.plan(objective, initial, low, high)
            best = min(best, time.perf_counter() - started)
        with torch.no_grad():
            _, evaluation = objective.objective(plan.unsqueeze(1))
        imagined = float(evaluation["rewards"].sum())
        actions = policy.env_action(plan[0]).numpy()
        real = real_return(env, qpos, qvel, actions)
        rows.append((1000 * best, objective.sequences, imagined, real))
    ms, sequences, imagined, real = (float(np.mean(column)) for column in zip(*rows))
    return {"ms": ms, "sequences": sequences, "imagined": imagined, "real": real, "gap": imagined - real}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--start-states", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=2, help="timings per state; the best is kept")
    parser.add_argument("--data-steps", type=int, default=50_000)
    parser.add_argument("--epochs", type=int, default=50)
    parser.add_argument("--closed-loop-steps", type=int, default=100)
    parser.add_argument("--reg-weight", type=float, default=None, help="one penalty weight for all (default: each config's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--retrain", action="store_true")
    parser.add_argument("--model", type=pathlib.Path, default=CACHE)
    parser.add_argument("--trusted", action="store_true", help="allow a --model file that holds pickled objects")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if args.retrain or not args.model.exists():
        train_model(args.model, args.data_steps, args.epochs, args.seed)
    print(f"model: {args.model}; torch {torch.__version__}, {args.threads} threads; {args.start_states} start states")
    weights = "each config's" if args.reg_weight is None else str(args.reg_weight)
    print(f"DAE penalty weight: {weights}; closed loop: {args.closed_loop_steps} steps from start state 0")
    states = start_states(args.start_states)
    env = gym.make(ENV_ID)
    header = f"{'planner':<8} {'regulariser':<11} {'ms/action':>10} {'sequences':>10} {'imagined':>9} {'real':>9} {'gap':>9}"
    header += f" {'closed loop':>12}"
    print(header)
    for planner in planner_names():
        settings = planner_settings(planner)
        for regularizer in ("none", "dae"):
            weight = settings["reg_weight"] if args.reg_weight is None else args.reg_weight
            overrides = {**settings, "reg_weight": weight if regularizer == "dae" else 0.0}
            torch.manual_seed(args.seed)
            # Its own cache (maybe saved by regmpc 0.1, whose format pickles) is trusted; another file only on request.
            agent = RegularizedMPC.load(args.model, trusted=args.trusted or args.model == CACHE, **overrides)
            result = measure(agent, states, env, args.rounds)
            closed = closed_loop_return(agent, env, states[0][0], states[0][1], args.closed_loop_steps)
            print(
                f"{planner:<8} {regularizer:<11} {result['ms']:10.1f} {result['sequences']:10.0f} "
                f"{result['imagined']:9.2f} {result['real']:9.2f} {result['gap']:9.2f} {closed:12.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
