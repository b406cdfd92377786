"""``regmpc demo``: the main job on its embedded default, in a few minutes on 2 CPU cores.

Trains RegularizedMPC (CEM + DAE) on Pendulum-v1 with a progress bar and a per-episode table,
saves it, loads the saved file and evaluates it against random actions, and writes the learning
curve and the paper's imagination-vs-reality figure.
"""

from __future__ import annotations

import json
import pathlib
import time

import gymnasium as gym
import numpy as np
import torch

from regmpc.common.archive import atomic_destination

ENV_ID = "Pendulum-v1"
TIMESTEPS = 1600  # one random episode, then seven episodes of MPC
SETTINGS = dict(
    planner="cem",
    planner_kwargs=dict(population_size=300, n_elites=30),
    horizon=20,
    model_epochs=50,
    batch_size=32,
    dynamics_kwargs=dict(hidden_sizes=[128, 128, 128]),
    regularizer="dae",
    regularizer_kwargs=dict(hidden_sizes=[128, 128, 128]),
    reg_weight=0.1,
    seed=0,
)


class RandomActions:
    """The baseline: uniform random actions, behind the same ``predict`` as an agent."""

    def __init__(self, env: gym.Env, seed: int) -> None:
        self.space = env.action_space
        self.space.seed(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.array([self.space.sample() for _ in range(len(observation))]), state


def run_demo(output: pathlib.Path, progress: bool = True, timesteps: int = TIMESTEPS) -> dict:
    from regmpc.app import plots
    from regmpc.common.evaluation import evaluate
    from regmpc.common.reporting import EpisodeTable
    from regmpc.regmpc import RegularizedMPC

    torch.set_num_threads(2)
    output.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    print(f"regmpc demo: RegularizedMPC (CEM + DAE penalty) on {ENV_ID}, {timesteps} steps, outputs in {output}/")
    agent = RegularizedMPC(ENV_ID, **SETTINGS)  # type: ignore[arg-type]
    agent.learn(timesteps, callback=EpisodeTable(), progress_bar=progress)
    path = output / "pendulum_regmpc.zip"
    agent.save(path)

    loaded = RegularizedMPC.load(path)
    evaluation = evaluate(loaded, gym.make(ENV_ID), episodes=3, seed=1000, progress=progress)
    random_env = gym.make(ENV_ID)
    baseline = evaluate(RandomActions(random_env, seed=1000), random_env, episodes=10, seed=1000, progress=False)
    print(f"\nsaved agent {path}, evaluated from the file: mean return {np.mean(evaluation):.1f} +- {np.std(evaluation):.1f}")
    print(f"random actions: mean return {np.mean(baseline):.1f} +- {np.std(baseline):.1f}")

    history = agent.episode_history
    steps = np.array([row["timesteps"] for row in history])
    returns = np.array([row["ep_return"] for row in history])
    curve = plots.plot_learning_curves(
        {"RegularizedMPC (training episodes)": [(steps, returns)]},
        output / "learning_curve.png",
        ENV_ID,
        references={"random actions": float(np.mean(baseline))},
    )
    # From the bottom, where the swing-up plan must leave the states the model knows best.
    comparison = plots.imagination_vs_reality(loaded, gym.make(ENV_ID), step=0, seed=7)
    note = (
        "On Pendulum the model is accurate where the plan goes, so the two gaps are close; the penalty's effect shows "
        "where planning exploits the model (HalfCheetah: benchmarks/LOG.md, 'Planners on one trained model')."
    )
    figure = plots.plot_imagination(comparison, output / "imagination_vs_reality.png", ENV_ID, note=note)
    summary = {
        "env": ENV_ID,
        "timesteps": timesteps,
        "training_returns": returns.tolist(),
        "evaluation_returns": evaluation,
        "random_returns": baseline,
        "seconds": time.perf_counter() - started,
        "files": [str(path), str(curve), str(figure)],
    }
    with atomic_destination(output / "summary.json") as temporary:
        temporary.write_text(json.dumps(summary, indent=2))
    print(f"wrote {curve}, {figure} and {output / 'summary.json'} in {summary['seconds']:.0f} s")
    return summary
