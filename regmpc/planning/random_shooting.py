"""Random shooting (the MB-MPC baseline of Nagabandi et al. 2018): the best of uniform random sequences."""

from __future__ import annotations

from typing import Any

import torch

from regmpc.planning.base import Planner, fall_back_where_failed, finite_or_minus_inf
from regmpc.planning.objective import Objective
from regmpc.planning.registry import register_planner


@register_planner("random")
class RandomShootingPlanner(Planner):
    """Evaluates ``population_size`` sequences drawn uniformly within the bounds (plus the warm start)
    in one objective call and returns the best.

    :param population_size: random sequences per problem.
    """

    def __init__(self, population_size: int = 500) -> None:
        if population_size < 1:
            raise ValueError(f"Random shooting needs population_size >= 1, got {population_size}.")
        self.population_size = population_size

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        shape = (initial_plan.shape[0], self.population_size, *initial_plan.shape[1:])
        candidates = low + (high - low) * torch.rand(
            shape, dtype=initial_plan.dtype, device=initial_plan.device, generator=generator
        )
        candidates = torch.cat([initial_plan.unsqueeze(1), candidates], dim=1)
        returns, _ = objective(candidates)
        best_return, best = finite_or_minus_inf(returns).max(dim=1)
        plan = candidates[torch.arange(shape[0], device=candidates.device), best]
        failed = ~torch.isfinite(best_return)
        plan, failed = fall_back_where_failed(plan, initial_plan, failed)
        return plan, {"failed": failed, "iteration_best": best_return[None]}
