"""Does RegularizedMPC's AntGear30 run slow down because matrix products meet subnormal floats?

A campaign run of Adam+DAE on regmpc/AntGear30-v5 took 2434 s for episode 8 against 104-415 s for
the earlier ones, inside MKL's float32 sgemm; on this CPU a float32 product with subnormal inputs
is about 134x slower. This script plays the grid's run (benchmarks/grids/antgear30.yml, adam_dae)
and, per episode, prints the seconds spent fitting and planning and the share of subnormal values
among the inputs of sampled matrix products (forward and backward, planning and fitting; by
argument position), so the cause is measured rather than assumed. Since 0.4.1 the agent flushes
subnormals to zero while it fits and plans (regmpc.common.denormals); ``--no-flush`` switches that
off to see what it prevents (with flushing on, the counts are zero by construction).

    python benchmarks/probes/ant_subnormals.py --episodes 9 [--no-flush] [--json out.json]
    python benchmarks/probes/ant_subnormals.py --plot out.png run.json [run.json ...]   # seconds and shares per episode
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time
from collections import Counter
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from torch.utils._python_dispatch import TorchDispatchMode

from regmpc.bench.grid import load_grid
from regmpc.bench.run import make_agent, write_json
from regmpc.common import denormals

ATEN = torch.ops.aten
PRODUCTS = {ATEN.mm.default, ATEN.addmm.default, ATEN.bmm.default, ATEN.baddbmm.default}
TINY = torch.finfo(torch.float32).tiny


def subnormals(tensor: torch.Tensor) -> int:
    magnitude = tensor.detach().abs()
    return int(((magnitude < TINY) & (magnitude > 0)).sum())


def model_state(policy: Any) -> dict[str, Any]:
    """Subnormal parameters of the dynamics model and the regulariser, and the input normaliser's
    smallest real standard deviations (1.0 stands for a constant column)."""
    networks = {"dynamics": policy.dynamics, "regularizer": policy.regularizer}
    state: dict[str, Any] = {
        f"{name}_subnormal_parameters": sum(subnormals(p) for p in net.parameters()) for name, net in networks.items()
    }
    std = policy.dynamics.input_normalizer.std
    state["input_std_smallest"] = sorted(float(v) for v in std[std != 1.0])[:3]
    return state


class SubnormalCounter(TorchDispatchMode):
    """Counts, in every ``sample_every``-th float32 matrix product, the inputs' subnormal entries
    (into ``counts`` under ``prefix``: "plan" or "fit")."""

    def __init__(self, counts: Counter, prefix: str, sample_every: int = 10) -> None:
        super().__init__()
        self.counts, self.prefix, self.sample_every, self.calls = counts, prefix, sample_every, 0

    def __torch_dispatch__(self, func: Any, types: Any, args: Any = (), kwargs: Any = None) -> Any:
        if func in PRODUCTS:
            self.calls += 1
            if self.calls % self.sample_every == 0:
                for position, tensor in enumerate(args):
                    if isinstance(tensor, torch.Tensor) and tensor.dtype == torch.float32:
                        found = subnormals(tensor)
                        self.counts[f"{self.prefix}_subnormal"] += found
                        self.counts[f"{self.prefix}_subnormal_arg{position}"] += found
                        self.counts[f"{self.prefix}_values"] += tensor.numel()
                self.counts[f"{self.prefix}_products"] += 1
        return func(*args, **(kwargs or {}))


class EpisodeReport(BaseCallback):
    """Counts in one planning step of every ``plan_every`` and prints a row per episode."""

    def __init__(self, counts: Counter, plan_every: int = 20, json_path: str | None = None, flush: bool = False) -> None:
        super().__init__()
        self.json_path, self.flush = json_path, flush
        self.counts, self.plan_every, self.rows, self.started = counts, plan_every, [], time.perf_counter()  # type: ignore[var-annotated]
        self.last_spent: dict[str, float] = {}
        self.planning_counter: SubnormalCounter | None = None

    def _on_step(self) -> bool:
        if self.planning_counter is not None:
            self.planning_counter.__exit__(None, None, None)
            self.planning_counter = None
        if self.model.n_model_fits > 0 and self.num_timesteps % self.plan_every == 0:  # counts the next step's planning
            self.planning_counter = SubnormalCounter(self.counts, "plan")
            self.planning_counter.__enter__()
        for info in self.locals.get("infos", []):
            if "episode" in info:
                spent = dict(self.model.seconds_spent)
                delta = {key: value - self.last_spent.get(key, 0.0) for key, value in spent.items()}
                self.last_spent = spent
                counts = dict(self.counts)
                self.counts.clear()
                shares = {
                    f"{part}_subnormal_share": counts.get(f"{part}_subnormal", 0) / max(counts.get(f"{part}_values", 0), 1)
                    for part in ("plan", "fit")
                }
                row = {
                    "episode": len(self.rows) + 1,
                    "return": float(info["episode"]["r"]),
                    "elapsed_s": time.perf_counter() - self.started,
                    **{f"{key}_s": value for key, value in delta.items()},
                    **shares,
                    **model_state(self.model.policy),
                    **counts,
                }
                self.rows.append(row)
                print(json.dumps(row), flush=True)
                if self.json_path:  # after every episode, so a stopped run keeps what it measured
                    write_json(pathlib.Path(self.json_path), {"flush_denormal": self.flush, "episodes": self.rows})
        return True


def plot(out: str, paths: list[str]) -> None:
    """Seconds per episode and the subnormal share of sampled products, one line per run file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (seconds_axis, share_axis) = plt.subplots(1, 2, figsize=(11, 4))
    for path in paths:
        with open(path) as file:
            run = json.load(file)
        rows = run["episodes"][1:]  # the first is random actions: nothing fitted or planned
        label = "flush to zero" if run["flush_denormal"] else "no flush"
        episodes = [row["episode"] for row in rows]
        fitting = [row["model_fit_s"] + row["regularizer_fit_s"] for row in rows]
        seconds_axis.plot(episodes, fitting, "o-", label=f"{label}: fitting")
        seconds_axis.plot(episodes, [row["planning_s"] for row in rows], "s--", label=f"{label}: planning")
        if not run["flush_denormal"]:
            for part, marker in (("plan", "s--"), ("fit", "o-")):
                share_axis.semilogy(episodes, [max(row[f"{part}_subnormal_share"], 1e-12) for row in rows], marker, label=part)
    seconds_axis.set(xlabel="episode", ylabel="seconds in the episode", title="AntGear30 Adam + DAE, seed 0, 1 thread")
    share_axis.set(xlabel="episode", ylabel="subnormal share of product inputs", title="without flushing (1e-12: none seen)")
    seconds_axis.legend(fontsize=8)
    share_axis.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(out, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=9)
    parser.add_argument("--no-flush", action="store_true", help="without the agent's flush-to-zero (regmpc < 0.4.1)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json")
    parser.add_argument("--plot", nargs="+", metavar=("PNG", "JSON"), help="draw runs' JSON files into PNG instead")
    args = parser.parse_args()
    if args.plot:
        plot(args.plot[0], args.plot[1:])
        return
    torch.set_num_threads(args.threads)
    if args.no_flush:
        denormals._run_on_torch_threads = lambda function: None  # the flags stay as they are: off
    spec = next(run for run in load_grid("benchmarks/grids/antgear30.yml") if run.agent == "adam_dae" and run.seed == 0)
    agent = make_agent(spec, Monitor(gym.make(spec.task)))
    counts: Counter = Counter()
    fit = agent.policy.fit

    def counted_fit(*fit_args: Any, **fit_kwargs: Any) -> Any:
        with SubnormalCounter(counts, "fit", sample_every=50):
            return fit(*fit_args, **fit_kwargs)

    agent.policy.fit = counted_fit
    agent.learn(args.episodes * 1000, callback=EpisodeReport(counts, json_path=args.json, flush=not args.no_flush))


if __name__ == "__main__":
    main()
