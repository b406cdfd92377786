"""Cross-entropy method over action sequences, batched over planning problems and population."""

from __future__ import annotations

import math
from typing import Any

import torch

from regmpc.planning.base import Planner, fall_back_where_failed, finite_or_minus_inf, stack_or_empty
from regmpc.planning.objective import Objective
from regmpc.planning.registry import register_planner

_TWO_SIGMA = math.erf(2.0 / math.sqrt(2.0))  # P(|z| < 2) = 2 * Phi(2) - 1


def truncated_normal_(noise: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
    """Fill ``noise`` in place with standard normal draws truncated to [-2, 2], by inverting the
    normal CDF on uniform draws: one random pass and no host synchronisation, where
    ``torch.nn.init.trunc_normal_`` redraws rejected values in rounds and asks the device whether any
    are left after each."""
    noise.uniform_(-_TWO_SIGMA, _TWO_SIGMA, generator=generator).erfinv_().mul_(math.sqrt(2.0))
    return noise.clamp_(-2.0, 2.0)  # erfinv's rounding at the ends


@register_planner("cem")
class CEMPlanner(Planner):
    """PETS-style CEM: truncated-normal samples around a mean plan, refit to the elites.

    Each iteration evaluates all B x ``population_size`` candidates in one objective call. The
    sampling variance is capped so +-2 std stays inside the bounds (PETS's constrained variance);
    the plan is the final mean (PETS) or, with ``execute="best"``, the best candidate any iteration scored.

    :param population_size: candidates per planning problem and iteration.
    :param n_elites: best candidates the distribution is refitted to.
    :param iterations: CEM iterations.
    :param momentum: weight of the old distribution in each update (PETS's alpha = 0.1).
    :param min_variance: stop early once every coordinate's variance is below this (on the CPU; on
        an accelerator every iteration runs, since the check would wait for the device each time).
    :param initial_std: initial sampling std; default a quarter of the bounds' width.
    :param execute: "mean" (the final mean of the elites, PETS's plan) or "best" (the highest-scoring
        candidate sampled: a plan the objective scored, where the mean of several elites may fall
        between modes of the objective).
    """

    def __init__(
        self,
        population_size: int = 500,
        n_elites: int = 50,
        iterations: int = 5,
        momentum: float = 0.1,
        min_variance: float = 1e-3,
        initial_std: float | None = None,
        execute: str = "mean",
    ) -> None:
        if population_size < 2 or not 1 <= n_elites < population_size:
            raise ValueError(
                f"CEM needs population_size >= 2 and 1 <= n_elites < population_size (elites as many as the "
                f"population would select nothing), got {population_size} and {n_elites}."
            )
        if iterations < 1:
            raise ValueError(f"CEM needs at least one iteration, got iterations={iterations}.")
        if not 0.0 <= momentum < 1.0:
            raise ValueError(f"CEM momentum must be in [0, 1), got {momentum}.")
        if execute not in ("mean", "best"):
            raise ValueError(f'CEM executes "mean" or "best", got execute={execute!r}.')
        self.execute = execute
        self.population_size = population_size
        self.n_elites = n_elites
        self.iterations = iterations
        self.momentum = momentum
        self.min_variance = min_variance
        self.initial_std = initial_std

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        n_problems = initial_plan.shape[0]
        mean = initial_plan.clone()
        initial_var = ((high - low) / 4) ** 2 if self.initial_std is None else torch.full_like(low, self.initial_std**2)
        var = initial_var.expand_as(mean).clone()
        noise = torch.empty((n_problems, self.population_size, *mean.shape[1:]), dtype=mean.dtype, device=mean.device)
        ever_succeeded = torch.zeros(n_problems, dtype=torch.bool, device=mean.device)
        iteration_best = []
        best_return = torch.full((n_problems,), -torch.inf, dtype=mean.dtype, device=mean.device)
        best = mean.clone()
        stop_early = mean.device.type == "cpu"
        for _ in range(self.iterations):
            if stop_early and float(var.max()) < self.min_variance:
                break
            constrained_var = torch.minimum(torch.minimum((mean - low) ** 2, (high - mean) ** 2) / 4, var)
            truncated_normal_(noise, generator)
            candidates = (mean.unsqueeze(1) + constrained_var.sqrt().unsqueeze(1) * noise).clamp_(low, high)
            returns, _ = objective(candidates)
            elite_returns, elite_index = finite_or_minus_inf(returns).topk(self.n_elites, dim=1)
            elites = torch.gather(candidates, 1, elite_index[:, :, None, None].expand(-1, -1, *mean.shape[1:]))
            iteration_best.append(elite_returns[:, 0])
            if self.execute == "best":
                better = elite_returns[:, 0] > best_return
                best = torch.where(better[:, None, None], elites[:, 0], best)
                best_return = torch.where(better, elite_returns[:, 0], best_return)
            weights = torch.isfinite(elite_returns).to(mean.dtype)[:, :, None, None]
            counts = weights.sum(1)
            succeeded = counts[:, 0, 0] > 0
            elite_mean = (elites * weights).sum(1) / counts.clamp_min(1)
            elite_var = (((elites - elite_mean.unsqueeze(1)) ** 2) * weights).sum(1) / counts.clamp_min(1)
            keep = self.momentum + (1 - self.momentum) * (~succeeded).to(mean.dtype)[:, None, None]
            mean = keep * mean + (1 - keep) * elite_mean
            var = keep * var + (1 - keep) * elite_var
            ever_succeeded |= succeeded
        failed = ~ever_succeeded
        plan, failed = fall_back_where_failed(best if self.execute == "best" else mean, initial_plan, failed)
        return plan, {"failed": failed, "iteration_best": stack_or_empty(iteration_best, n_problems, mean)}
