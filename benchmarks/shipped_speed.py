"""What the shipped configs cost here: seconds per fit (model + DAE) with its held-out error, and ms per
planning step, for this tree and, interleaved, another one (an older release from a git worktree).

    git worktree add /tmp/regmpc-0.5.4 c52be41        # the 0.5.4 release, once
    python benchmarks/shipped_speed.py --old-tree /tmp/regmpc-0.5.4 [--threads 1] [--rounds 3]

For the shipped HalfCheetah-v5 Adam + DAE, gear-30 Ant CEM + DAE and Cartpole swing-up Adam + DAE
configs (``RegularizedMPC.from_config``, seed 0) it fills the replay buffer with random-action episodes
(the same ones in both trees), times ``policy.fit`` for ``--epochs`` passes over them (after a one-pass warm-up fit) and then
``policy.plan`` from the last observation, in a fresh process per tree and round, the trees taking
turns so both see the same machine load; the best of the rounds is reported with the new/old ratio.
Both trees get this tree's shipped settings, less any an older tree does not have (it then computes as
it did before them: ``planning_compile``), and each its own defaults (this one: ``fit_dtype="auto"``,
bfloat16 fits on a CPU with AMX or AVX512-BF16). ``val_mse`` is the model's held-out error after the
fits (normalised space, float32).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import time

CONFIGS = {
    "halfcheetah_adam_dae": ("HalfCheetah-v5", "adam"),
    "antgear30_cem_dae": ("regmpc/AntGear30-v5", "cem"),
    "cartpole_adam_dae": ("regmpc/CartpoleSwingup-v0", "adam"),
}
HERE = pathlib.Path(__file__).resolve().parents[1]


def shipped_settings(config: str) -> dict:
    """This tree's zoo-config entry for ``config`` (an older tree may predate ``from_config``, so both get these)."""
    from regmpc.common.configs import config_settings
    from regmpc.regmpc.shipped import ShippedConfigs

    env_id, planner = CONFIGS[config]
    return config_settings(ShippedConfigs.config_name(planner), env_id)


def measure(config: str, settings: dict, transitions: int, epochs: int, plan_steps: int) -> dict[str, float]:
    """One tree's figures for one config (runs inside the worker process of that tree)."""
    import inspect

    import gymnasium as gym
    import numpy as np
    import torch

    from regmpc import RegularizedMPC

    env = gym.make(CONFIGS[config][0])
    known = inspect.signature(RegularizedMPC.__init__).parameters
    dropped = sorted(set(settings) - set(known))  # settings newer than this tree: it plans as it did without them
    if dropped:
        print(f"{config}: this tree has no {', '.join(dropped)}", file=sys.stderr)
    agent = RegularizedMPC(env, **{key: value for key, value in settings.items() if key in known}, seed=0)
    buffer = agent._make_replay_buffer()  # what learn() makes (both trees have it)
    obs, _ = env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(transitions):
        action = env.action_space.sample()
        next_obs, reward, terminated, truncated, _ = env.step(action)
        scaled = agent.policy.scale_action(action)
        timeout = truncated and not terminated
        done = np.array([terminated or truncated])
        buffer.add(obs[None], next_obs[None], scaled[None], np.array([reward]), done, [{"TimeLimit.truncated": timeout}])
        obs = env.reset()[0] if terminated or truncated else next_obs
    agent.policy.fit(buffer, epochs=1, batch_size=agent.batch_size, learning_rate=1e-3)  # warm-up: first calls pay set-up
    started = time.perf_counter()
    metrics = agent.policy.fit(buffer, epochs=epochs, batch_size=agent.batch_size, learning_rate=1e-3)
    fit_s = time.perf_counter() - started
    policy = agent.policy
    start = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
    plan = torch.zeros(1, agent.horizon, policy.act_dim)
    with torch.no_grad():
        policy.plan(start, plan)  # warm-up: the planning copies of the networks are built here
        started = time.perf_counter()
        for _ in range(plan_steps):
            plan, _ = policy.plan(start, plan)
    plan_ms = 1000 * (time.perf_counter() - started) / plan_steps
    return {"fit_s": fit_s, "val_mse": float(metrics["model_val_mse"]), "plan_ms": plan_ms}


def run_worker(tree: pathlib.Path, args: argparse.Namespace) -> dict[str, dict[str, float]]:
    command = [sys.executable, str(HERE / "benchmarks" / "shipped_speed.py"), "--worker"]
    command += ["--threads", str(args.threads), "--transitions", str(args.transitions), "--epochs", str(args.epochs)]
    command += ["--plan-steps", str(args.plan_steps), "--configs", *args.configs]
    command += ["--settings", json.dumps({config: shipped_settings(config) for config in args.configs})]
    environment = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": str(args.threads)}
    done = subprocess.run(command, cwd=tree, env=environment, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"the worker in {tree} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--old-tree", type=pathlib.Path, help="another checkout to compare with (e.g. a 0.5.4 worktree)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=3, help="alternating runs per tree; the best is reported")
    parser.add_argument("--transitions", type=int, default=5000, help="random transitions the fit is timed on")
    parser.add_argument("--epochs", type=int, default=5, help="passes of the timed fit")
    parser.add_argument("--plan-steps", type=int, default=10, help="planning steps timed")
    parser.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--settings", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        import torch

        torch.set_num_threads(args.threads)
        settings = json.loads(args.settings)
        figures = {
            config: measure(config, settings[config], args.transitions, args.epochs, args.plan_steps)
            for config in args.configs
        }
        print(json.dumps(figures))
        return
    trees = {"new": HERE} | ({"old": args.old_tree.resolve()} if args.old_tree else {})
    best: dict[str, dict[str, dict[str, float]]] = {name: {} for name in trees}
    for round_index in range(args.rounds):
        for name, tree in trees.items():
            for config, figures in run_worker(tree, args).items():
                kept = best[name].setdefault(config, dict(figures))
                kept["fit_s"] = min(kept["fit_s"], figures["fit_s"])
                kept["plan_ms"] = min(kept["plan_ms"], figures["plan_ms"])
            print(f"round {round_index + 1}/{args.rounds}: {name} done", file=sys.stderr, flush=True)
    import torch

    print(
        f"torch {torch.__version__}, {args.threads} thread(s), {platform.processor() or platform.machine()}; "
        f"fit: {args.transitions} transitions x {args.epochs} passes; best of {args.rounds} rounds"
    )
    print(f"{'config':<22} {'tree':<5} {'fit s':>8} {'val_mse':>9} {'plan ms':>9}")
    for config in args.configs:
        for name in trees:
            figures = best[name][config]
            print(f"{config:<22} {name:<5} {figures['fit_s']:8.2f} {figures['val_mse']:9.5f} {figures['plan_ms']:9.1f}")
        if "old" in trees:
            new, old = best["new"][config], best["old"][config]
            print(f"{config:<22} {'x':<5} {old['fit_s'] / new['fit_s']:8.2f} {'':>9} {old['plan_ms'] / new['plan_ms']:9.2f}")


if __name__ == "__main__":
    main()
