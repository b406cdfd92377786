"""Did a Pusher run push the object? Per episode of its replay buffer: how far the object moved and
how much nearer the goal it ended (issue 11).

A bench run's returns do not say whether the arm pushed: resting the fingertip on the object pays
about as well as a short push (benchmarks/LOG.md, "No Pusher agent pushes the object"). The replay
buffer holds every observation, so this reads the object's position (observation 17-19) at each
episode's first and last step. The buffer is a complete run's ``replay_buffer.npz`` (kept since
regmpc 0.5.4; gitignored) or, while a run goes on, its ``checkpoint/replay_buffer.npz`` (the runner
removes the checkpoint when the run completes, so for earlier runs only a copy taken then remains).

    python benchmarks/pusher_object_motion.py RUN/replay_buffer.npz [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import pathlib
from typing import Any

import numpy as np
from regmpc_envs import ENVIRONMENTS
from regmpc_envs.pets_tasks import PUSHER_GOAL

from regmpc.bench.run import write_json

EPISODE_STEPS = ENVIRONMENTS["regmpc/Pusher7DoF-v1"][1]  # v0's too
OBJECT, TIP = slice(17, 20), slice(14, 17)


def object_motion(observations: np.ndarray, rewards: np.ndarray) -> list[dict[str, Any]]:
    """One row per whole episode.

    :param observations: (steps, 20) Pusher observations, episodes of 150 steps back to back.
    :param rewards: (steps,) the rewards paid for them.
    """
    goal = np.asarray(PUSHER_GOAL)
    rows = []
    for start in range(0, len(observations) - EPISODE_STEPS + 1, EPISODE_STEPS):
        episode = observations[start : start + EPISODE_STEPS]
        first, last = episode[0, OBJECT], episode[-1, OBJECT]
        rows.append(
            {
                "episode": start // EPISODE_STEPS + 1,
                "return": float(rewards[start : start + EPISODE_STEPS].sum()),
                "object_moved_m": float(np.linalg.norm(last[:2] - first[:2])),
                "object_goal_l1_start_m": float(np.abs(first - goal).sum()),
                "object_goal_l1_end_m": float(np.abs(last - goal).sum()),
                "closest_tip_object_l1_m": float(np.abs(episode[:, TIP] - episode[:, OBJECT]).sum(-1).min()),
            }
        )
    return rows


def summary(rows: list[dict[str, Any]], first: int = 11) -> dict[str, Any]:
    """Episodes that moved the object over 1 cm; from episode ``first`` on (after the grid's random and
    early episodes, as benchmarks/LOG.md's tables split them), the mean distance moved and the mean L1
    distance by which the object ended nearer the goal than it started."""
    later = [row for row in rows if row["episode"] >= first]
    totals = {"episodes": len(rows), "moved_over_1cm": sum(row["object_moved_m"] > 0.01 for row in rows)}
    if later:
        totals[f"mean_moved_m_from_episode_{first}"] = float(np.mean([row["object_moved_m"] for row in later]))
        nearer = [row["object_goal_l1_start_m"] - row["object_goal_l1_end_m"] for row in later]
        totals[f"mean_nearer_goal_l1_m_from_episode_{first}"] = float(np.mean(nearer))
    return totals


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("buffer", type=pathlib.Path, help="a run's replay_buffer.npz (or checkpoint/replay_buffer.npz)")
    parser.add_argument("--json", type=pathlib.Path, help="also write the rows here")
    args = parser.parse_args()
    with np.load(args.buffer, allow_pickle=False) as data:
        observations = data["observations"].reshape(-1, data["observations"].shape[-1])
        rewards = data["rewards"].reshape(-1)
    if observations.shape[1] != 20:
        parser.error(f"{args.buffer} holds {observations.shape[1]}-dimensional observations; Pusher's have 20")
    rows = object_motion(observations, rewards)
    for row in rows:
        print(
            f"episode {row['episode']:3d}: return {row['return']:7.1f}, object moved {row['object_moved_m'] * 100:5.1f} cm, "
            f"object-goal {row['object_goal_l1_start_m']:.3f} -> {row['object_goal_l1_end_m']:.3f} m, "
            f"tip within {row['closest_tip_object_l1_m']:.3f} m"
        )
    totals = summary(rows)
    print(json.dumps(totals, indent=1))
    if args.json is not None:
        write_json(args.json, {"buffer": str(args.buffer), "summary": totals, "episodes": rows})


if __name__ == "__main__":
    main()
