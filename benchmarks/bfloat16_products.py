"""Whether this CPU multiplies bfloat16 faster than float32 at the planners' and fits' shapes.

    python benchmarks/bfloat16_products.py [--threads 1] [--rounds 3]

For 5, 64, 100, 500 and 2500 rows per ensemble member it times the ensemble's product (``torch.baddbmm`` of
(5, rows, 200) by (5, 200, 200), 5 members) and one network's (``F.linear`` of (5 x rows, 200) by 200 x 200) in
float32 and in bfloat16, best of ``--rounds``, and prints bfloat16's speed as a multiple of float32's. 5 rows is
the shipped HalfCheetah Adam planner's restarts x particles per member, 500 a CEM population's. What
``planning_dtype="auto"`` and ``fit_dtype="auto"`` choose on this CPU is printed too. Stop other work first:
the figures are only as quiet as the machine.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import torch

ROWS = (5, 64, 100, 500, 2500)
WIDTH, MEMBERS = 200, 5


def best_microseconds(call: Callable[[], torch.Tensor], repeats: int, rounds: int) -> float:
    for _ in range(max(3, repeats // 10)):  # warm-up: oneDNN builds its kernels on the first calls
        call()
    best = float("inf")
    for _ in range(rounds):
        started = time.perf_counter()
        for _ in range(repeats):
            call()
        best = min(best, (time.perf_counter() - started) / repeats * 1e6)
    return best


def product_microseconds(rows: int, dtype: torch.dtype, rounds: int) -> tuple[float, float]:
    """The ensemble's and one network's product at ``rows`` rows per member in ``dtype``, in microseconds."""
    repeats = max(20, 20_000 // rows)
    weights = torch.randn(MEMBERS, WIDTH, WIDTH, dtype=dtype)
    bias = torch.randn(MEMBERS, 1, WIDTH, dtype=dtype)
    inputs = torch.randn(MEMBERS, rows, WIDTH, dtype=dtype)
    flat, single = inputs.reshape(-1, WIDTH), weights[0]
    ensemble = best_microseconds(lambda: torch.baddbmm(bias, inputs, weights), repeats, rounds)
    network = best_microseconds(lambda: torch.nn.functional.linear(flat, single), repeats, rounds)
    return ensemble, network


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--rounds", type=int, default=3, help="timed rounds per product; the best is kept")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    from regmpc.models.frozen import resolve_planning_dtype
    from regmpc.models.training import resolve_fit_dtype

    planning, fit = resolve_planning_dtype("auto", "cpu"), resolve_fit_dtype("auto", "cpu")
    print(f"torch {torch.__version__}, {args.threads} thread(s); 'auto' here: planning {planning}, fit {fit}")
    print("| rows per member | baddbmm float32 / bfloat16 (us) | bfloat16's speed | linear float32 / bfloat16 (us) | speed |")
    print("|---|---|---:|---|---:|")
    for rows in ROWS:
        bmm32, linear32 = product_microseconds(rows, torch.float32, args.rounds)
        bmm16, linear16 = product_microseconds(rows, torch.bfloat16, args.rounds)
        print(
            f"| {rows} | {bmm32:.1f} / {bmm16:.1f} | {bmm32 / bmm16:.2f}x | {linear32:.1f} / {linear16:.1f} | "
            f"{linear32 / linear16:.2f}x |"
        )


if __name__ == "__main__":
    main()
