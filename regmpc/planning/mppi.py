"""Model-predictive path integral control (Williams et al. 2017) over action sequences."""

from __future__ import annotations

from typing import Any

import torch

from regmpc.planning.base import Planner, fall_back_where_failed, finite_or_minus_inf
from regmpc.planning.objective import Objective
from regmpc.planning.registry import register_planner


def mppi_weights(returns: torch.Tensor, temperature: float) -> torch.Tensor:
    """Softmax of ``returns / temperature`` over candidates (last dim); non-finite returns get weight 0.

    The best return is subtracted first, so huge finite returns cannot overflow to ``inf / inf``;
    a row without a finite return gets NaN weights (the caller treats it as failed).
    """
    returns = finite_or_minus_inf(returns)
    best = returns.max(dim=-1, keepdim=True).values
    shifted = returns - torch.where(torch.isfinite(best), best, torch.zeros_like(best))
    return torch.softmax(shifted / temperature, dim=-1)


@register_planner("mppi")
class MPPIPlanner(Planner):
    """Gaussian perturbations of the mean plan, averaged with weights ``softmax(return / temperature)``.

    :param population_size: perturbed sequences per problem and iteration.
    :param iterations: refinements of the mean plan per step.
    :param temperature: lambda; smaller follows the best candidates more greedily.
    :param noise_std: perturbation std on the scaled actions.
    """

    def __init__(
        self, population_size: int = 500, iterations: int = 5, temperature: float = 1.0, noise_std: float = 0.5
    ) -> None:
        if population_size < 1 or iterations < 1 or temperature <= 0 or noise_std <= 0:
            raise ValueError(
                "MPPI needs population_size >= 1, iterations >= 1, temperature > 0 and noise_std > 0, "
                f"got {population_size}, {iterations}, {temperature} and {noise_std}."
            )
        self.population_size, self.iterations = population_size, iterations
        self.temperature, self.noise_std = temperature, noise_std

    @staticmethod
    def sample_settings(trial: Any) -> dict[str, Any]:
        return {"temperature": trial.suggest_float("mppi_temperature", 0.01, 10.0, log=True)}

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        mean = initial_plan.clone()
        noise = torch.empty((mean.shape[0], self.population_size, *mean.shape[1:]), dtype=mean.dtype, device=mean.device)
        succeeded = torch.zeros(mean.shape[0], dtype=torch.bool, device=mean.device)
        iteration_best = []
        for _ in range(self.iterations):
            candidates = (mean.unsqueeze(1) + noise.normal_(0.0, self.noise_std, generator=generator)).clamp_(low, high)
            returns, _ = objective(candidates)
            weights = mppi_weights(returns, self.temperature)
            iteration_best.append(finite_or_minus_inf(returns).max(dim=1).values)
            update = (weights[:, :, None, None] * candidates).sum(1)
            finite = torch.isfinite(returns).any(dim=1) & torch.isfinite(update).flatten(1).all(dim=1)
            mean = torch.where(finite[:, None, None], update, mean)
            succeeded |= finite
        plan, failed = fall_back_where_failed(mean, initial_plan, ~succeeded)
        return plan, {"failed": failed, "iteration_best": torch.stack(iteration_best)}
