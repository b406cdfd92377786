"""Planning speed on the HalfCheetah-v5 sized model, in float32 and bfloat16, against this machine's matmul throughput.

    python benchmarks/planning_speed.py [--threads 2] [--repeats 5] [--rounds 5]

For CEM (population 500, 50 elites, horizon 30, 5 iterations) and Adam (10 iterations, horizon
30, 5 restarts), with and without the DAE, it reports ms per planning step (one call of
``MPCPolicy.plan`` for one observation) with ``planning_dtype`` float32, bfloat16 and auto (bfloat16
where the batch is large enough to gain, float32 for small ones), on the same weights. In the same
run it times the bare matrix products the planner's model evaluations consist of (the same
shapes, the same count, nothing else) in each dtype and prints the fraction of that throughput the
planner reaches: 1.0 would mean planning costs no more than its matrix products (not printed for
auto, which mixes the two). All five are timed alternately and the best of several rounds is kept, because a
shared 2-core machine's load varies by a factor of two from second to second.
"""

from __future__ import annotations

import argparse
import functools
import platform
import time

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.models.frozen import Precision, resolve_planning_dtype

SETTINGS = {
    "cem": dict(planner="cem", planner_kwargs=dict(population_size=500, n_elites=50, iterations=5), horizon=30),
    "adam": dict(planner="adam", planner_kwargs=dict(iterations=10, n_restarts=5), horizon=30),
}


def time_call(function, repeats: int) -> float:
    function()  # warm-up
    started = time.perf_counter()
    for _ in range(repeats):
        function()
    return (time.perf_counter() - started) / repeats


def interleaved_minimum(functions: list, repeats: int, rounds: int) -> list[float]:
    """Best per-call seconds of functions timed in turn, so all see the same machine load."""
    best = [float("inf")] * len(functions)
    for _ in range(rounds):
        best = [min(seconds, time_call(function, repeats)) for seconds, function in zip(best, functions)]
    return best


def matmul_chain(weights: list[torch.Tensor], rows: int, steps: int, backward: bool, dtype: torch.dtype):
    """A function running ``steps`` passes of (1, rows, in) through the given weight shapes, matmuls only."""
    weights = [w.to(dtype) for w in weights]
    inputs = [torch.randn(1, rows, w.shape[1], dtype=dtype) for w in weights]
    outputs = [torch.empty(1, rows, w.shape[2], dtype=dtype) for w in weights]
    grads = [torch.randn(1, rows, w.shape[2], dtype=dtype) for w in weights]
    grad_inputs = [torch.empty(1, rows, w.shape[1], dtype=dtype) for w in weights]

    def run() -> None:
        for _ in range(steps):
            for x, w, out in zip(inputs, weights, outputs):
                torch.bmm(x, w, out=out)
            if backward:  # gradient w.r.t. the inputs only, as planning back-propagates to actions
                for g, w, out in zip(grads, weights, grad_inputs):
                    torch.bmm(g, w.transpose(1, 2), out=out)

    return run


def random_transitions(env: gym.Env, steps: int) -> dict[str, torch.Tensor]:
    """Random-action HalfCheetah data, so the timed model has realistic weights and normalisers."""
    rows: dict[str, list] = {"observations": [], "actions": [], "next_observations": []}
    obs, _ = env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(steps):
        action = env.action_space.sample()
        next_obs, _, terminated, truncated, _ = env.step(action)
        for key, value in zip(rows, (obs, action, next_obs)):
            rows[key].append(value)
        obs = env.reset()[0] if terminated or truncated else next_obs
    return {key: torch.as_tensor(np.array(values), dtype=torch.float32) for key, values in rows.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=5, help="calls per timing")
    parser.add_argument("--rounds", type=int, default=5, help="alternating timings; the best of each is reported")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    env = gym.make("HalfCheetah-v5")
    obs = torch.as_tensor(env.reset(seed=0)[0], dtype=torch.float32).unsqueeze(0)
    data = random_transitions(env, 2000)
    print(f"torch {torch.__version__}, {args.threads} threads, {platform.processor() or platform.machine()}")
    print(f"{'planner':<8} {'regulariser':<11} {'dtype':<9} {'ms/step':>9} {'matmul ms':>10} {'fraction':>9} {'GFLOP/s':>8}")
    for name, settings in SETTINGS.items():
        for regularizer in ("none", "dae"):
            agent = RegularizedMPC(env, regularizer=regularizer, reg_weight=1.0, seed=0, **settings)
            policy = agent.policy
            # HalfCheetah actions already span [-1, 1], so the env's actions are the scaled ones.
            policy.dynamics.fit(data["observations"], data["actions"], data["next_observations"], epochs=5)
            if policy.regularizer is not None:
                pairs = torch.cat([data["observations"], data["actions"]], dim=-1).unsqueeze(1)
                policy.regularizer.fit(pairs, epochs=5)
            horizon, planner = settings["horizon"], policy.planner
            if name == "cem":
                rows, passes, backward = planner.population_size, planner.iterations, False  # type: ignore[attr-defined]
            else:
                rows, passes, backward = planner.n_restarts, planner.iterations + 1, True  # type: ignore[attr-defined]
            initial = torch.zeros(1, horizon, policy.act_dim)
            weights = [w.detach() for w in policy.dynamics.net.weights]
            flops = policy.dynamics.flops_per_prediction()
            if policy.regularizer is not None:
                weights += [w.detach() for w in policy.regularizer.net.weights]  # type: ignore[union-attr]
                flops += policy.regularizer.flops_per_window()  # type: ignore[union-attr]
            steps = horizon * passes
            total_flops = flops * rows * steps * (2 if backward else 1)
            precisions = {name: resolve_planning_dtype(name, "cpu") for name in ("float32", "bfloat16", "auto")}

            def plan_in(precision: Precision, policy=policy, initial=initial) -> None:
                policy.planning_dtype = precision
                with torch.no_grad():  # as predict() plans; a gradient-based planner enables autograd itself
                    policy.plan(obs, initial)

            timed = interleaved_minimum(
                [functools.partial(plan_in, precision) for precision in precisions.values()]
                + [matmul_chain(weights, rows, steps, backward, dtype) for dtype in (torch.float32, torch.bfloat16)],
                args.repeats,
                args.rounds,
            )
            for dtype, planner_seconds in zip(precisions, timed[:3]):
                matmul = {
                    "float32": f"{1000 * timed[3]:10.1f} {timed[3] / planner_seconds:9.2f}",
                    "auto": f"{'-':>10} {'-':>9}",
                }
                matmul["bfloat16"] = f"{1000 * timed[4]:10.1f} {timed[4] / planner_seconds:9.2f}"
                print(
                    f"{name:<8} {regularizer:<11} {dtype:<9} {1000 * planner_seconds:9.1f} {matmul[dtype]} "
                    f"{total_flops / planner_seconds / 1e9:8.1f}"
                )
            print(
                f"{name:<8} {regularizer:<11} speed-up over float32: bfloat16 {timed[0] / timed[1]:.2f}x, "
                f"auto {timed[0] / timed[2]:.2f}x",
                flush=True,
            )


if __name__ == "__main__":
    main()
