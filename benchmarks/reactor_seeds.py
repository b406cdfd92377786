"""The reactor experiment (the paper's Figure 1) at its defaults for several seeds, and the table over seeds.

    python benchmarks/reactor_seeds.py [--seeds 0 1 2] [--out benchmarks/results/reactor_seeds]

Each seed is `regmpc reactor --seed N --output OUT/seedN` (new PI data, models and plans); a seed
whose folder already holds reactor_results.json is not rerun, so a stopped run resumes. The table
gives, per seed and strategy, the hours until F4 stays within 1 kmol/h of 130, the peak pressure
and whether it crossed the 3000 kPa shutdown limit; it is written to OUT/seeds_table.md.
"""

from __future__ import annotations

import argparse
import json
import pathlib

from regmpc.app.cli import main as regmpc
from regmpc.common.archive import atomic_destination


def table(out: pathlib.Path, seeds: list[int]) -> str:
    lines = ["| seed | strategy | h to F4 within 1 of 130 | peak P (kPa) | crossed 3000 kPa |", "|---|---|---:|---:|---|"]
    for seed in seeds:
        path = out / f"seed{seed}" / "reactor_results.json"
        if not path.is_file():
            lines.append(f"| {seed} | (not run) | | | |")
            continue
        for strategy, row in json.loads(path.read_text())["table"].items():
            hours = row["hours_to_F4_within_1"]
            lines.append(
                f"| {seed} | {strategy} | {hours:.1f} | {row['peak_pressure_kPa']:.0f} | "
                f"{'yes' if row['crossed_3000_kPa'] else 'no'} |"
            )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("benchmarks/results/reactor_seeds"))
    args = parser.parse_args()
    for seed in args.seeds:
        folder = args.out / f"seed{seed}"
        if (folder / "reactor_results.json").is_file():
            print(f"seed {seed}: done before, in {folder}")
            continue
        if regmpc(["reactor", "--seed", str(seed), "--output", str(folder), "--no-progress"]) != 0:
            raise SystemExit(f"seed {seed} failed")
    text = table(args.out, args.seeds)
    with atomic_destination(args.out / "seeds_table.md") as temporary:
        temporary.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
