"""The paper's Fig. 3: how an optimiser exploits a learned model, iteration by iteration.

From one state of an episode, each planner optimises one plan with and without the regulariser;
after every iteration the best candidate it evaluated is executed open-loop in a copy of the
simulator, so its imagined return (the model's, without the penalty) and its real return can be
drawn against the iteration. A gap that opens as the optimisation proceeds is the model being
exploited; the penalty is meant to keep it closed.
"""

from __future__ import annotations

import copy
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from regmpc.app.plots import execute_open_loop
from regmpc.common.figures import new_figure, save_figure
from regmpc.planning import Objective
from regmpc.planning.registry import make_planner


class RecordingObjective:
    """An objective that keeps, for every call (an optimiser's iteration), each start state's best
    candidate (B, H, A) and that candidate's imagined return without the penalty (B,)."""

    def __init__(self, inner: Objective) -> None:
        self.inner = inner
        self.best_plans: list[torch.Tensor] = []
        self.imagined_returns: list[torch.Tensor] = []

    def __call__(self, actions: torch.Tensor) -> tuple[torch.Tensor, dict[str, Any]]:
        returns, info = self.inner(actions)
        with torch.no_grad():
            scores = torch.where(torch.isfinite(returns), returns, torch.full_like(returns, -torch.inf))
            best = scores.argmax(dim=1)
            rows = torch.arange(actions.shape[0], device=actions.device)
            self.best_plans.append(actions[rows, best].detach().clone())
            self.imagined_returns.append(info["rewards"][rows, best].sum(-1).detach().clone())
        return returns, info


@dataclass
class OptimisationTrace:
    """One optimisation from one state: per iteration, its best candidate (iterations, H, A) in
    scaled actions, and that candidate's imagined and real return (iterations,)."""

    planner: str
    regularised: bool
    plans: np.ndarray
    imagined: np.ndarray
    real: np.ndarray

    def as_dict(self) -> dict[str, Any]:
        return {
            "planner": self.planner,
            "regularised": self.regularised,
            "imagined": self.imagined.tolist(),
            "real": self.real.tolist(),
        }


def shipped_planners(env_id: str, iterations: int) -> dict[str, tuple[str, dict[str, Any]]]:
    """CEM and Adam with the shipped zoo configs' planner settings for ``env_id`` (``regmpc`` and
    ``regmpc_adam``; the planners' defaults where a config has no entry), run for ``iterations``."""
    from regmpc.common.configs import config_settings

    if iterations < 1:
        raise ValueError(f"--iterations must be at least 1, got {iterations}.")
    planners = {}
    for label, algo, name in (("CEM", "regmpc", "cem"), ("Adam", "regmpc_adam", "adam")):
        settings = config_settings(algo, env_id)
        kwargs = dict(settings.get("planner_kwargs") or {}) if settings.get("planner", name) == name else {}
        planners[label] = (name, {**kwargs, "iterations": iterations})
    return planners


def play_to(agent, env: gym.Env, step: int, seed: int) -> np.ndarray:
    """Play ``step`` steps of a seeded episode with ``agent`` (deterministic, its planner's draws
    seeded too, so the same call reaches the same state) and return the observation."""
    agent.policy.seed_planning(seed)
    obs, _ = env.reset(seed=seed)
    for _ in range(step):
        action, _ = agent.predict(obs, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            raise ValueError(f"The episode ended before step {step}; choose an earlier step.")
    return np.asarray(obs)


def trace_optimisation(
    agent,
    env: gym.Env,
    planners: dict[str, tuple[str, dict[str, Any]]],
    step: int = 50,
    seed: int = 0,
) -> list[OptimisationTrace]:
    """Optimise from the state reached at ``step`` with every planner, with the agent's regulariser
    and without, from a zero plan, and score each iteration's best candidate in the simulator.

    :param planners: label -> (registered planner name, planner_kwargs), e.g.
        ``{"CEM": ("cem", {"iterations": 50})}``.
    :return: one trace per planner and variant, regularised first.
    """
    policy = agent.policy
    if policy.regularizer is None:
        raise ValueError("The agent has no regulariser to compare against; train one with a DAE (regularizer='dae').")
    obs = play_to(agent, env, step, seed)
    observation = torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1)
    initial = torch.zeros(1, policy.settings.horizon, policy.act_dim)
    low, high = -torch.ones(policy.act_dim), torch.ones(policy.act_dim)
    traces = []
    for label, (name, planner_kwargs) in planners.items():
        planner = make_planner(name, planner_kwargs)
        for regularised in (True, False):
            policy.seed_planning(seed)  # each variant draws the same random numbers
            recorder = RecordingObjective(policy.objective(observation, reg_weight=None if regularised else 0.0))
            planner.plan(recorder, initial, low, high, generator=policy.generator)
            real = [
                np.nansum(execute_open_loop(copy.deepcopy(env), policy.unscale_action(plan[0].cpu().numpy())))
                for plan in recorder.best_plans
            ]
            imagined = torch.stack(recorder.imagined_returns)[:, 0].cpu().numpy()
            plans = torch.stack(recorder.best_plans)[:, 0].cpu().numpy()
            traces.append(OptimisationTrace(label, regularised, plans, imagined, np.array(real)))
    return traces


def plot_optimisation(traces: Sequence[OptimisationTrace], output: str | pathlib.Path, title: str = "") -> pathlib.Path:
    """One panel per planner: imagined and real return of each iteration's best candidate, with and
    without the regulariser."""
    labels = list(dict.fromkeys(trace.planner for trace in traces))
    figure, axes = new_figure(1, len(labels), (5.5 * len(labels), 4.0))
    for axis, label in zip(axes[0], labels):
        for trace in (trace for trace in traces if trace.planner == label):
            variant = "with DAE" if trace.regularised else "no regulariser"
            color = "tab:blue" if trace.regularised else "tab:red"
            iterations = np.arange(len(trace.imagined))
            axis.plot(iterations, trace.imagined, color=color, linestyle="--", label=f"{variant}: imagined")
            axis.plot(iterations, trace.real, color=color, label=f"{variant}: real")
        axis.set_title(f"{title}\n{label}".strip(), fontsize=10)
        axis.set_xlabel("iteration (objective evaluation)")
        axis.set_ylabel("return of the iteration's best candidate")
        axis.legend(fontsize=8)
    return save_figure(figure, output)
