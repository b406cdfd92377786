"""Open-loop trajectory optimisation: one whole control sequence optimised with Adam, as the paper
does for the reactor (300 steps ahead, 10000 iterations, learning rate 0.01)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import torch
from tqdm.auto import tqdm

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
    plan = initial.clamp(low, high).clone().requires_grad_(True)
    optimizer = torch.optim.Adam([plan], lr=learning_rate)
    best_plan = plan.detach().clone()
    best_cost = torch.full((initial.shape[0],), torch.inf)
    history = []
    bar = tqdm(range(iterations + 1), desc="open-loop Adam", disable=not progress, leave=False)
    with torch.enable_grad():
        for iteration in bar:
            cost, _ = cost_fn(plan)
            finite = torch.isfinite(cost)
            values = torch.where(finite, cost.detach(), torch.full_like(cost, torch.inf))
            history.append(values)
            improved = values < best_cost
            best_plan = torch.where(improved[:, None, None], plan.detach(), best_plan)
            best_cost = torch.where(improved, values, best_cost)
            if iteration % 100 == 0:
                bar.set_postfix(cost=f"{float(best_cost.min()):.4g}")
            if iteration == iterations:
                break
            (gradient,) = torch.autograd.grad(torch.where(finite, cost, torch.zeros_like(cost)).sum(), plan)
            plan.grad = torch.nan_to_num(gradient, nan=0.0, posinf=0.0, neginf=0.0)
            optimizer.step()
            with torch.no_grad():
                plan.clamp_(low, high)
    with torch.no_grad():
        _, info = cost_fn(best_plan)
    return best_plan, {"cost": best_cost, "history": torch.stack(history), "info": info}
