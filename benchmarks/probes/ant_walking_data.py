"""Would gear-30 Ant's planner walk if its model had seen walking? (issue 47, the Ant line)

Every RegularizedMPC agent on regmpc/AntGear30-v5 stands, and the planner probe found its ensemble, fitted
on standing data, imagines walking plans going backwards. This asks the question the other way round: fit
the shipped 50 000-step Ant agent's model and DAE (``antgear30_50k.yml``'s ``cem_dae_forward``, or ``--planner``) on the bench
run's random first episode plus ``--walking-episodes`` episodes of a SAC agent that walks, then plan closed
loop on the true environment from a fresh reset, with the DAE's penalty and without it (the same fitted model
and DAE, ``reg_weight`` 0). If the planner walks on that model, what the agent lacks is data with motion
(exploration); if it does not, the model or the planner is the limit.

The SAC agent is the grid's ``sac`` at seed 0 (the zoo's settings, 50 000 steps), trained here first and saved
to ``--sac`` when that file does not exist (18 minutes on one core beside two runs here). The printed table and ``--json``
give, per variant, Ant-v5's return over the planned steps, the torso's mean forward velocity, the return of the
objective the agent plans on (the paper's: forward velocity less the control cost), and the mean imagined H-step
return of the executed plans against the real one in that objective; the SAC agent's own episodes are the first rows.

    python benchmarks/probes/ant_walking_data.py --sac /tmp/ant_sac_seed0.zip --walking-episodes 3 \\
        --plan-steps 300 --json benchmarks/results/ant_walking_data/sac3_plan300.json
    python benchmarks/probes/ant_walking_data.py --sac /tmp/ant_sac_seed0.zip --walking-episodes 10 \\
        --plan-steps 300 --json benchmarks/results/ant_walking_data/sac10_plan300.json
    python benchmarks/probes/ant_walking_data.py --sac /tmp/ant_sac_seed0.zip --walking-episodes 10 \\
        --planner antgear30_cheetah_recipe.yml:cem_dae_ens5_h15_forward \\
        --plan-steps 300 --json benchmarks/results/ant_walking_data/sac10_recipe_plan300.json
"""

from __future__ import annotations

import argparse
import pathlib
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch

import regmpc  # noqa: F401  (registers the environments)
from regmpc.bench.grid import load_grid
from regmpc.bench.run import make_agent, select_runs, write_json

GRIDS = pathlib.Path(__file__).parents[1] / "grids"
TASK = "regmpc/AntGear30-v5"
PLAN_SEED = 100  # the planned episode's reset, far from the data's seeds


def grid_agent(grid_and_agent: str) -> tuple[Any, gym.Env]:
    """``GRID:AGENT``'s agent (a file of benchmarks/grids/) at seed 0 on its task's environment, built as
    ``regmpc bench run`` builds it; and that environment."""
    grid, name = grid_and_agent.split(":")
    (spec,) = select_runs(load_grid(GRIDS / grid), agents=[name], seeds=[0])
    env = gym.make(spec.task, **spec.env_kwargs)
    return make_agent(spec, env), env


def walking_agent(path: pathlib.Path) -> Any:
    """The grid's SAC at seed 0 after 50 000 steps: loaded from ``path``, or trained and saved there first."""
    from stable_baselines3 import SAC

    if path.is_file():
        return SAC.load(path)
    agent, _ = grid_agent("antgear30_50k.yml:sac")
    started = time.perf_counter()
    agent.learn(50_000)
    print(f"SAC trained for 50 000 steps in {time.perf_counter() - started:.0f} s; saved to {path}", flush=True)
    agent.save(path)
    return agent


def play_episode(env: gym.Env, seed: int, act: Any, steps: int = 1000) -> dict[str, Any]:
    """One episode from ``reset(seed=seed)`` with ``act(obs) -> action``: its transitions, return and velocities."""
    obs, _ = env.reset(seed=seed)
    keys = ("obs", "next_obs", "action", "reward", "done", "x_velocity", "forward_reward")
    rows: dict[str, list[Any]] = {key: [] for key in keys}
    for _ in range(steps):
        action = np.asarray(act(obs), dtype=np.float32)
        next_obs, reward, terminated, truncated, info = env.step(action)
        forward_reward = info["reward_forward"] + info["reward_ctrl"]  # the paper's objective, which the agent plans on
        for key, value in zip(
            keys, (obs, next_obs, action, reward, terminated, info["x_velocity"], forward_reward), strict=True
        ):
            rows[key].append(value)
        obs = next_obs
        if terminated or truncated:
            break
    return rows


def summary(rows: dict[str, list[Any]]) -> dict[str, float]:
    return {
        "steps": len(rows["reward"]),
        "return": float(np.sum(rows["reward"])),
        "return_per_step": float(np.mean(rows["reward"])),
        "mean_x_velocity": float(np.mean(rows["x_velocity"])),
        "forward_return": float(np.sum(rows["forward_reward"])),
    }


def fill_buffer(agent: Any, episodes: list[dict[str, list[Any]]], size: int) -> None:
    """Put ``episodes`` into the agent's replay buffer as its own steps would be stored (one env; actions are
    already in [-1, 1], Ant's action space), observations cut to their first ``size`` entries: Ant's contact
    forces come last, so that is the observation of an environment made without them."""
    if agent.replay_buffer is None:
        agent.replay_buffer = agent._make_replay_buffer()
    agent._setup_learn(1, None)  # SB3's logger, which the fit writes to
    for rows in episodes:
        columns = (rows["obs"], rows["next_obs"], rows["action"], rows["reward"], rows["done"])
        for obs, next_obs, action, reward, done in zip(*columns, strict=True):
            observed, following = obs[None, :size], next_obs[None, :size]
            agent.replay_buffer.add(observed, following, action[None], np.array([reward]), np.array([done]), [{}])


def planned_episode(agent: Any, env: gym.Env, steps: int) -> dict[str, Any]:
    """Plan every step closed loop on the real environment (deterministic plans, as an evaluation)."""
    state: Any = None
    imagined = []

    def act(obs: np.ndarray) -> np.ndarray:
        nonlocal state
        action, state = agent.policy.predict(
            obs[None], state=state, episode_start=np.array([state is None]), deterministic=True
        )
        imagined.append(float(agent.policy.last_plan_info["imagined_return"][0]))
        return action[0]

    rows = play_episode(env, PLAN_SEED, act, steps)
    rewards, horizon = np.asarray(rows["forward_reward"]), agent.policy.settings.horizon
    real = [float(rewards[t : t + horizon].sum()) for t in range(len(rewards) - horizon)]
    return {**summary(rows), "imagined_return": float(np.mean(imagined)), "real_return_over_horizon": float(np.mean(real))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--sac", type=pathlib.Path, required=True, help="the walking SAC agent's zip (trained here if missing)"
    )
    parser.add_argument("--walking-episodes", type=int, default=3, help="SAC episodes added to the random one")
    parser.add_argument("--plan-steps", type=int, default=300, help="steps of each planned episode")
    parser.add_argument(
        "--planner", default="antgear30_50k.yml:cem_dae_forward", help="GRID:AGENT, the agent whose model plans"
    )
    parser.add_argument("--json", type=pathlib.Path, help="also write the rows here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    env = gym.make(TASK)
    sac = walking_agent(args.sac)
    env.action_space.seed(0)
    random_episode = play_episode(env, 0, lambda obs: env.action_space.sample())  # the bench run's first episode
    walking = [
        play_episode(env, 1 + k, lambda obs: sac.predict(obs, deterministic=True)[0]) for k in range(args.walking_episodes)
    ]
    rows: list[dict[str, Any]] = [{"variant": "SAC's episodes (the data)", **summary(episode)} for episode in walking]
    rows.append({"variant": "random episode (the data)", **summary(random_episode)})
    agent, plan_env = grid_agent(args.planner)
    size = int(np.prod(plan_env.observation_space.shape))  # type: ignore[arg-type]
    fill_buffer(agent, [random_episode, *walking], size)
    started = time.perf_counter()
    agent.train(1, agent.batch_size)
    print(f"fitted on {agent.replay_buffer.size()} transitions in {time.perf_counter() - started:.0f} s", flush=True)
    for name, weight in (("CEM + DAE (the shipped weight)", agent.reg_weight), ("CEM, no penalty (same model)", 0.0)):
        agent.policy.change_settings(reg_weight=weight)
        started = time.perf_counter()
        row = {"variant": name, **planned_episode(agent, plan_env, args.plan_steps), "seconds": time.perf_counter() - started}
        rows.append(row)
        print(row, flush=True)
    header = ("variant", "steps", "Ant-v5 return", "a step", "torso x velocity (m/s)", "objective's return")
    print("| " + " | ".join([*header, "imagined H-step", "real H-step"]) + " |")
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        cells = [f"{row[key]:.2f}" for key in ("return_per_step", "mean_x_velocity")] + [f"{row['forward_return']:.0f}"]
        horizon = [f"{row[key]:.1f}" if key in row else "" for key in ("imagined_return", "real_return_over_horizon")]
        print(f"| {row['variant']} | {row['steps']} | {row['return']:.0f} | {' | '.join(cells)} | {' | '.join(horizon)} |")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.json, {"settings": vars(args) | {"sac": str(args.sac), "json": str(args.json)}, "rows": rows})


if __name__ == "__main__":
    main()
