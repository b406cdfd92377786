"""Open-loop trajectory optimisation: one whole control sequence optimised with Adam, as the paper
does for the reactor (300 steps ahead, 10000 iterations, learning rate 0.01)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch

from regmpc.planning.gradient import projected_adam

CostFn = Callable[[torch.Tensor], tuple[torch.Tensor, dict[str, Any]]]
"""(B, H, A) control sequences -> (cost (B,), info); lower is better."""


def optimize_open_loop(
    cost_fn: CostFn,
    initial: torch.Tensor,
    low: torch.Tensor,
    high: torch.Tensor,
    iterations: int = 10_000,
    learning_rate: float = 0.01,
    progress: bool = False,
) -> tuple[torch.Tensor, dict[str, Any]]:
    """Projected Adam descent on ``cost_fn`` from ``initial`` (B, H, A), kept within [low, high].

    Every row is optimised independently in the same batched computation (compare variants, such
    as with and without a penalty, in one run). The best sequence seen per row is returned, with
    ``cost`` (B,), the cost curve ``history`` (iterations + 1, B) and ``info`` of the best.
    Non-finite costs are treated as infinitely bad and their gradients dropped.
    """
    if iterations < 0 or learning_rate <= 0:
        raise ValueError(f"optimize_open_loop needs iterations >= 0 and learning_rate > 0, got {iterations}, {learning_rate}.")
    best_plan, best_score, history = projected_adam(
        lambda plan: -cost_fn(plan)[0],
        initial.clamp(low, high),
        low,
        high,
        iterations,
        learning_rate,
        progress="open-loop Adam" if progress else None,
    )
    with torch.no_grad():
        _, info = cost_fn(best_plan)
    return best_plan, {"cost": -best_score, "history": -history, "info": info}
