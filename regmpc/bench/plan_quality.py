"""A fixed trained HalfCheetah-v5 model and the states to plan from on it, for the scripts that ask
how well a planner plans (benchmarks/planners.py, benchmarks/planning_dtype_quality.py): the same
model, the same start states, and the simulator's return of a plan executed open-loop."""

from __future__ import annotations

import pathlib
from typing import Any

import gymnasium as gym
import numpy as np

from regmpc.common.buffers import EpisodeReplayBuffer
from regmpc.common.configs import ZOO_ONLY_KEYS, config_settings
from regmpc.regmpc import RegularizedMPC

ENV_ID = "HalfCheetah-v5"


def planner_settings(planner: str) -> dict[str, Any]:
    """The planning settings of the planner's HalfCheetah-v5 zoo entry (its defaults without one)."""
    from regmpc.common.configs import has_own_entry

    algo = "regmpc" if planner == "cem" else f"regmpc_{planner}"
    # properties of the trained model (one network here), not of planning
    model_keys = {"model_epochs", "regularizer_kwargs", "dynamics_kwargs", "regularizer_epochs", "n_particles", "propagation"}
    dropped = {*ZOO_ONLY_KEYS, *model_keys}
    entry = config_settings(algo, ENV_ID) if has_own_entry(algo, ENV_ID) else {}
    settings = {key: value for key, value in entry.items() if key not in dropped}
    return {"planner": planner, "reg_weight": 1.0, **settings}


def train_model(path: pathlib.Path, data_steps: int, epochs: int, seed: int, settings: dict[str, Any] | None = None) -> None:
    """Random-action data, then one fit of the dynamics model and the DAE, saved to ``path``.

    :param settings: the agent's settings (default: one network and a DAE of noise 0.1).
    """
    env = gym.make(ENV_ID)
    settings = dict(regularizer="dae", regularizer_kwargs=dict(noise_std=0.1)) if settings is None else settings
    agent = RegularizedMPC(env, **settings, seed=seed)
    buffer = EpisodeReplayBuffer(data_steps, env.observation_space, env.action_space, device="cpu")
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    for _ in range(data_steps):
        action = env.action_space.sample()  # HalfCheetah's actions span [-1, 1]: already scaled
        next_obs, reward, terminated, truncated, _ = env.step(action)
        buffer.add(obs[None], next_obs[None], action[None], np.array([reward]), np.array([terminated or truncated]), [{}])
        obs = env.reset()[0] if terminated or truncated else next_obs
    print(f"training the model and the DAE on {data_steps} random transitions, {epochs} epochs")
    metrics = agent.policy.fit(buffer, epochs=epochs, batch_size=256, learning_rate=1e-3, progress=True)
    print("  " + ", ".join(f"{key} {value:.4g}" for key, value in metrics.items()))
    path.parent.mkdir(parents=True, exist_ok=True)
    agent.save(path)


def start_states(count: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(qpos, qvel, observation) after i * 25 random steps from reset(seed=i)."""
    env = gym.make(ENV_ID)
    states = []
    for i in range(count):
        obs, _ = env.reset(seed=i)
        env.action_space.seed(i)
        for _ in range(25 * i):
            obs = env.step(env.action_space.sample())[0]
        data = env.unwrapped.data  # type: ignore[attr-defined]
        states.append((data.qpos.copy(), data.qvel.copy(), obs))
    return states


def real_return(env: gym.Env, qpos: np.ndarray, qvel: np.ndarray, actions: np.ndarray) -> float:
    env.reset(seed=0)
    env.unwrapped.set_state(qpos, qvel)  # type: ignore[attr-defined]
    total = 0.0
    for action in actions:
        _, reward, terminated, _, _ = env.step(action)
        total += float(reward)
        if terminated:
            break
    return total


def closed_loop_return(agent: RegularizedMPC, env: gym.Env, qpos: np.ndarray, qvel: np.ndarray, steps: int) -> float:
    """The simulator's return of ``steps`` steps of MPC (``agent.predict``, warm starts threaded through its
    state) from the state (qpos, qvel), stopping at termination."""
    env.reset(seed=0)
    env.unwrapped.set_state(qpos, qvel)  # type: ignore[attr-defined]
    obs = env.unwrapped._get_obs()  # type: ignore[attr-defined]
    state, start, total = None, np.array([True]), 0.0
    for _ in range(steps):
        action, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        obs, reward, terminated, _, _ = env.step(action)
        total, start = total + float(reward), np.array([False])
        if terminated:
            break
    return total


def mean_and_error(values: list[float]) -> str:
    """``mean ± standard error`` of ``values``, as the plan-quality tables print it."""
    array = np.asarray(values)
    return f"{array.mean():8.2f} ± {array.std(ddof=1) / np.sqrt(len(array)):5.2f}"
