"""Late flips of a trained HalfCheetah agent: planned, or the model's error? (issue 48)

Loads a saved HalfCheetah-v5 RegularizedMPC agent (for example the 50 000-step run's final agent),
plays evaluation episodes (``deterministic=True``, as ``regmpc evaluate``), and for every episode prints
its return, its largest pitch and whether it flipped (|pitch| > pi/2). For a flip it prints the steps
before it: the real pitch beside what the executed plan imagined (its next pitch, its largest pitch over
the horizon), so a flip the plans foresaw (imagined pitch past 1 rad) tells apart from one they did
not (the model's error). ``--tilt-potential`` and ``--level-pitch`` plan on the shaped upright reward
with other constants than the shipped 20 per rad beyond 1 rad (the environment pays its own reward).

    python benchmarks/probes/halfcheetah_late_flips.py \\
        benchmarks/results/halfcheetah_50k_regmpc/HalfCheetah-v5/adam_dae/seed0/agent.zip --episodes 8
"""

from __future__ import annotations

import argparse
import functools
import json
import pathlib
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from regmpc import RegularizedMPC
from regmpc.common.rewards import half_cheetah_tilt_shaped_reward

PITCH = 1  # HalfCheetah-v5's observation: qpos[1:] then qvel; obs[1] is the root's rotation about y


def play(agent: RegularizedMPC, env: gym.Env, seed: int) -> dict[str, Any]:
    """One evaluation episode: its return and, per step, the real pitch and the executed plan's imagined pitch."""
    obs, _ = env.reset(seed=seed)
    state, start, total, rows = None, np.ones((1,), dtype=bool), 0.0, []
    done = False
    while not done:
        action, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros((1,), dtype=bool)
        imagined = agent.policy.last_plan_info["trajectory"][0, :, PITCH].cpu().numpy()
        obs, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        done = terminated or truncated
        rows.append(
            {"pitch": float(obs[PITCH]), "imagined_next": float(imagined[1]), "imagined_max": float(np.abs(imagined).max())}
        )
    return {"return": total, "steps": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("agent", type=pathlib.Path, help="a saved HalfCheetah-v5 RegularizedMPC agent (.zip)")
    parser.add_argument("--episodes", type=int, default=8)
    parser.add_argument("--seed", type=int, default=100, help="episode i resets with seed + i")
    parser.add_argument("--tilt-potential", type=float, help="plan on the shaped upright reward with this weight per rad")
    parser.add_argument("--level-pitch", type=float, default=1.0, help="rad the tilt counts from")
    parser.add_argument("--steps", type=int, default=1000, help="steps an episode (HalfCheetah-v5's own: 1000)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=pathlib.Path, help="also write every episode's steps here")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    overrides: dict[str, Any] = {}
    if args.tilt_potential is not None:
        overrides["reward_fn"] = functools.partial(
            half_cheetah_tilt_shaped_reward, potential=args.tilt_potential, level=args.level_pitch
        )
    agent = RegularizedMPC.load(args.agent, **overrides)
    env = gym.make("HalfCheetah-v5", max_episode_steps=args.steps)
    episodes = []
    print("| episode | return | max pitch | flip at | before the flip: real pitch / imagined next / imagined max |")
    print("|---:|---:|---:|---:|---|")
    for i in range(args.episodes):
        started = time.perf_counter()
        episode = play(agent, env, args.seed + i)
        episodes.append(episode)
        pitch = np.array([row["pitch"] for row in episode["steps"]])
        flips = np.flatnonzero(np.abs(pitch) > np.pi / 2)
        before = ""
        if len(flips):
            window = episode["steps"][max(0, flips[0] - 12) : flips[0] + 1 : 3]
            before = ", ".join(f"{r['pitch']:.2f}/{r['imagined_next']:.2f}/{r['imagined_max']:.2f}" for r in window)
        flip_at = str(flips[0]) if len(flips) else "-"
        print(
            f"| {args.seed + i} | {episode['return']:.0f} | {np.abs(pitch).max():.2f} | {flip_at} | {before} |"
            f"  ({time.perf_counter() - started:.0f} s)",
            flush=True,
        )
    returns = np.array([e["return"] for e in episodes])
    flipped = np.array([max(abs(r["pitch"]) for r in e["steps"]) > np.pi / 2 for e in episodes])
    print(
        f"flips {flipped.sum()}/{len(episodes)}; mean return {returns.mean():.0f} "
        f"(flipped {returns[flipped].mean() if flipped.any() else float('nan'):.0f}, "
        f"not {returns[~flipped].mean() if (~flipped).any() else float('nan'):.0f})"
    )
    if args.json:
        args.json.write_text(json.dumps(episodes))


if __name__ == "__main__":
    main()
