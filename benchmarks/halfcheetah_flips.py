"""Which HalfCheetah episodes flipped the cheetah, and what the flips cost (issue 16).

Reads the per-episode diagnostics (``episode_history.json``) of the campaign's HalfCheetah-v5 runs
that logged the observations' ranges (``observed_max_per_obs``, since 0.4.1) and prints, per run,
each planned episode's return beside the largest and smallest pitch it reached (observation 1 is
the root's rotation about y, qpos[2], in radians: 0 upright; past about +-pi/2 the back faces the
ground), and the mean return of the episodes whose pitch left ``--limit`` against those that did not.

    python benchmarks/halfcheetah_flips.py benchmarks/results/halfcheetah_ablation benchmarks/results/halfcheetah
"""

from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

PITCH = 1  # HalfCheetah-v5's observation: qpos[1:] (rootz, rooty, ...) then qvel


def episode_rows(history_file: pathlib.Path) -> list[tuple[int, float, float, float]]:
    """(episode, return, min pitch, max pitch) of each episode that logged the ranges."""
    rows = []
    for row in json.loads(history_file.read_text()):
        if "observed_max_per_obs" in row:
            pitch_range = (row["observed_min_per_obs"][PITCH], row["observed_max_per_obs"][PITCH])
            rows.append((int(row["episode"]), float(row["ep_return"]), *pitch_range))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", nargs="+", type=pathlib.Path, help="campaign folders (searched for HalfCheetah-v5 runs)")
    parser.add_argument("--limit", type=float, default=2.5, help="|pitch| in rad past which an episode counts as a flip")
    args = parser.parse_args()
    print("| run | episode: return (min, max pitch) | flips | mean return, flipped | not flipped |")
    print("|---|---|---:|---:|---:|")
    for folder in args.results:
        for history_file in sorted(folder.glob("HalfCheetah-v5/*/seed*/episode_history.json")):
            rows = episode_rows(history_file)
            if not rows:
                continue
            flipped = [max(abs(low), abs(high)) > args.limit for _, _, low, high in rows]
            returns = np.array([ep_return for _, ep_return, _, _ in rows])
            cells = ", ".join(f"{episode}: {ep_return:.0f} ({low:.1f}, {high:.1f})" for episode, ep_return, low, high in rows)
            means = [f"{returns[mask].mean():.0f}" if mask.any() else "" for mask in (np.array(flipped), ~np.array(flipped))]
            run = f"{history_file.parent.parent.name} {history_file.parent.name}"
            print(f"| {run} | {cells} | {sum(flipped)}/{len(rows)} | {means[0]} | {means[1]} |")


if __name__ == "__main__":
    main()
