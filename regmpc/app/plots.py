"""Figures: learning curves from RL Zoo log folders, and the paper's "imagination vs reality"."""

from __future__ import annotations

import copy
import pathlib
from collections.abc import Sequence

import gymnasium as gym
import numpy as np
import torch

from regmpc.common.figures import new_figure, save_figure


def zoo_runs(log_folder: str | pathlib.Path, algo: str, env_id: str) -> list[pathlib.Path]:
    """Run folders ``<log_folder>/<algo>/<env>_<N>`` of one algorithm on one environment, as rl_zoo3 writes them.

    rl_zoo3 names the folder after the id with "/" replaced by "-" (``regmpc-AntGear30-v5_1``)."""
    base = pathlib.Path(log_folder) / algo
    stems = {env_id, env_id.replace("/", "-"), env_id.split("/")[-1]}
    return sorted(p for p in base.glob("*_*") if p.is_dir() and p.name.rsplit("_", 1)[0] in stems)


def run_curve(run: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """(timesteps, returns) of one run: the EvalCallback's ``evaluations.npz`` when present, else the
    training episodes of ``0.monitor.csv``.

    :raises FileNotFoundError: the folder holds neither.
    """
    evaluations = run / "evaluations.npz"
    if evaluations.exists():
        data = np.load(evaluations)
        return data["timesteps"].astype(float), data["results"].mean(axis=1)
    if not any(run.glob("*.monitor.csv")):
        raise FileNotFoundError(f"{run} has no evaluations.npz or *.monitor.csv to plot.")
    from regmpc.common.extras import require_extra

    require_extra("pandas", "zoo", "reading monitor.csv")
    from stable_baselines3.common.monitor import load_results

    table = load_results(str(run))  # every monitor file of the run, in time order
    if len(table) == 0:
        raise FileNotFoundError(f"{run}'s monitor files hold no finished episode yet.")
    return np.cumsum(table["l"].to_numpy(dtype=float)), table["r"].to_numpy(dtype=float)


def plot_learning_curves(
    curves: dict[str, list[tuple[np.ndarray, np.ndarray]]],
    output: str | pathlib.Path,
    title: str = "",
    references: dict[str, float] | None = None,
) -> pathlib.Path:
    """Mean and spread (min-max) over runs of the current and the best-so-far return per algorithm,
    against environment steps. ``curves`` maps a label to its runs' (timesteps, returns);
    ``references`` draws labelled horizontal lines (a random policy's return, say)."""
    figure, axes = new_figure(1, 2, (11.0, 4.0))
    for label, runs in curves.items():
        end = min(steps[-1] for steps, _ in runs)
        grid = np.linspace(min(steps[0] for steps, _ in runs), end, 100)
        for axis, transform in zip(axes[0], (lambda r: r, np.maximum.accumulate)):
            values = np.array([np.interp(grid, steps, transform(returns)) for steps, returns in runs])
            runs_label = f"{len(runs)} seeds, min-max band" if len(runs) > 1 else "1 seed: no spread band"
            marker = "o" if end <= grid[0] else None  # one evaluation each: a point, not a line of no length
            axis.plot(grid, values.mean(0), marker=marker, label=f"{label} ({runs_label})")
            axis.fill_between(grid, values.min(0), values.max(0), alpha=0.2)
    for axis, name in zip(axes[0], ("return", "best return so far")):
        for label, value in (references or {}).items():
            axis.axhline(value, linestyle="--", color="grey", linewidth=1.0, label=label)
        axis.set_xlabel("environment steps")
        axis.set_ylabel(name)
        axis.legend(fontsize=8)
        axis.set_title(title)
    return save_figure(figure, output)


def zoo_learning_curves(
    log_folder: str | pathlib.Path, env_id: str, algos: Sequence[str], output: str | pathlib.Path
) -> pathlib.Path:
    """Learning curves of ``algos`` on ``env_id`` from an rl_zoo3 log folder.

    :raises FileNotFoundError: an algorithm has no run of ``env_id`` there.
    """
    curves = {}
    for algo in algos:
        runs = zoo_runs(log_folder, algo, env_id)
        if not runs:
            raise FileNotFoundError(f"No {algo} run of {env_id} under {log_folder}/{algo}/ (expected <env>_<N> folders).")
        curves[algo] = [run_curve(run) for run in runs]
    return plot_learning_curves(curves, output, env_id)


def execute_open_loop(env: gym.Env, actions: np.ndarray) -> np.ndarray:
    """Real per-step rewards of an action sequence (H, A) from ``env``'s current state; stops at termination."""
    rewards = []
    for action in actions:
        _, reward, terminated, truncated, _ = env.step(action)
        rewards.append(float(reward))
        if terminated or truncated:
            break
    return np.array(rewards + [np.nan] * (len(actions) - len(rewards)))


def imagination_vs_reality(agent, env: gym.Env, step: int, seed: int = 0) -> dict[str, dict[str, np.ndarray]]:
    """The paper's diagnostic: at time ``step`` of an episode played by ``agent``, plan from the same
    state with the agent's regulariser and without it, then execute each plan open-loop in copies
    of the simulator. Returns per-step ``imagined`` and ``real`` rewards for "with penalty" and
    "without penalty"."""
    obs, _ = env.reset(seed=seed)
    state = None
    for _ in range(step):
        action, state = agent.predict(obs, state=state, deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            raise ValueError(f"The episode ended before step {step}; choose an earlier step.")
    policy = agent.policy
    observation = torch.as_tensor(np.asarray(obs), dtype=torch.float32).reshape(1, -1)
    horizon = policy.settings.horizon
    initial = torch.as_tensor(state[0], dtype=torch.float32) if state is not None else torch.zeros(1, horizon, policy.act_dim)
    results = {}
    for label, reg_weight in (("with penalty", None), ("without penalty", 0.0)):
        with torch.no_grad():
            plan, info = policy.plan(observation, initial, reg_weight=reg_weight)
        env_actions = policy.unscale_action(plan[0].cpu().numpy())
        results[label] = {
            "imagined": info["imagined_rewards"][0].cpu().numpy(),
            "real": execute_open_loop(copy.deepcopy(env), env_actions),
        }
    return results


def plot_imagination(
    results: dict[str, dict[str, np.ndarray]], output: str | pathlib.Path, title: str = "", note: str = ""
) -> pathlib.Path:
    """Imagined vs real per-step rewards of the plans, one panel per planning variant; ``note`` is
    printed under the panels."""
    figure, axes = new_figure(1, len(results), (5.5 * len(results), 4.2 if note else 3.8))
    for axis, (label, curves) in zip(axes[0], results.items()):
        steps = np.arange(1, len(curves["imagined"]) + 1)
        axis.plot(steps, curves["imagined"], label="imagined (model)")
        axis.plot(steps, curves["real"], label="real (simulator)")
        gap = np.nanmean(np.abs(curves["imagined"] - curves["real"]))
        axis.set_title(f"{title}\n{label}: mean |gap| {gap:.3g}".strip(), fontsize=10)
        axis.set_xlabel("step of the plan")
        axis.set_ylabel("reward")
        axis.legend(fontsize=8)
    if note:
        figure.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=8, wrap=True)
        figure.tight_layout(rect=(0, 0.08, 1, 1))
    return save_figure(figure, output)
