"""iCEM (Pinneri et al. 2020, "Sample-efficient Cross-Entropy Method for Real-time Planning")."""

from __future__ import annotations

import math
from typing import Any

import torch

from regmpc.planning.base import Planner, fall_back_where_failed, finite_or_minus_inf
from regmpc.planning.colored_noise import colored_noise
from regmpc.planning.objective import Objective
from regmpc.planning.registry import register_planner


@register_planner("icem")
class ICEMPlanner(Planner):
    """CEM with temporally correlated samples, a shrinking population and memory of elites.

    Iteration i draws ``max(population_size * decay**-i, 2 * n_elites)`` colored-noise sequences
    (exponent ``beta`` along time) around the mean, clipped to the bounds. To them it adds the best
    ``keep_elites`` fraction of the elites: in the first iteration those of the previous time step
    (passed in as ``previous_elites``, shifted by one step, their new last step freshly sampled),
    later those of the previous iteration; the last iteration also evaluates the mean itself. The
    returned plan is the best sequence evaluated, not the mean, and ``info["elites"]`` holds the
    elites to carry to the next step.

    Defaults after Pinneri et al.: 10 elites, decay 1.25, 30 % of elites kept, momentum 0.1,
    initial std 0.5 on the scaled actions, 3 iterations. Their beta is tuned per task (2 to 2.5 for
    most; 0 recovers white noise); 2.0 here.

    :param population_size: sequences in the first iteration (N).
    :param n_elites: elites K the Gaussian is refitted to.
    :param iterations: CEM iterations per step.
    :param beta: colored-noise exponent.
    :param decay: population decay factor gamma per iteration.
    :param keep_elites: fraction xi of the elites carried to the next iteration and time step.
    :param momentum: weight of the old distribution in each update.
    :param initial_std: sampling std at the start of every step.
    """

    def __init__(
        self,
        population_size: int = 300,
        n_elites: int = 10,
        iterations: int = 3,
        beta: float = 2.0,
        decay: float = 1.25,
        keep_elites: float = 0.3,
        momentum: float = 0.1,
        initial_std: float = 0.5,
    ) -> None:
        if population_size < 2 or not 1 <= n_elites < population_size:
            raise ValueError(
                f"iCEM needs population_size >= 2 and 1 <= n_elites < population_size (elites as many as the "
                f"population would select nothing), got {population_size} and {n_elites}."
            )
        if iterations < 1 or decay < 1.0 or not 0.0 <= keep_elites <= 1.0 or beta < 0.0:
            raise ValueError(
                "iCEM needs iterations >= 1, decay >= 1, 0 <= keep_elites <= 1 and beta >= 0, "
                f"got {iterations}, {decay}, {keep_elites} and {beta}."
            )
        if not 0.0 <= momentum < 1.0 or initial_std <= 0.0:
            raise ValueError(
                f"iCEM momentum must be in [0, 1) and its initial std positive, got {momentum} and {initial_std}."
            )
        self.population_size, self.n_elites, self.iterations = population_size, n_elites, iterations
        self.beta, self.decay, self.keep_elites = beta, decay, keep_elites
        self.momentum, self.initial_std = momentum, initial_std
        self.n_kept = math.ceil(keep_elites * n_elites) if keep_elites > 0 else 0

    @staticmethod
    def sample_settings(trial: Any) -> dict[str, Any]:
        return {"beta": trial.suggest_float("icem_beta", 0.0, 3.0)}

    def population_at(self, iteration: int) -> int:
        """Sampled sequences in ``iteration`` (0-based), before kept elites and the mean are added."""
        return max(int(self.population_size * self.decay**-iteration), 2 * self.n_elites)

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
        std = torch.full_like(mean, self.initial_std)
        best_plan = initial_plan.clone()
        best_return = torch.full((n_problems,), -torch.inf, dtype=mean.dtype, device=mean.device)
        kept = None if previous_elites is None or self.n_kept == 0 else previous_elites[:, : self.n_kept].clone()
        elites = mean.unsqueeze(1)
        iteration_best = []
        for iteration in range(self.iterations):
            shape = (n_problems, self.population_at(iteration), *mean.shape[1:])
            noise = colored_noise(shape, self.beta, mean.dtype, mean.device, generator)
            samples = (mean.unsqueeze(1) + std.unsqueeze(1) * noise).clamp_(low, high)
            if iteration == 0 and kept is not None:
                kept[:, :, -1] = samples[:, : kept.shape[1], -1]  # the step the shifted elites have not planned
            parts = [samples] if kept is None else [samples, kept]
            if iteration == self.iterations - 1:
                parts.append(mean.unsqueeze(1))
            candidates = torch.cat(parts, dim=1)
            returns = finite_or_minus_inf(objective(candidates)[0])
            n_elites = min(self.n_elites, candidates.shape[1])
            elite_returns, elite_index = returns.topk(n_elites, dim=1)  # sorted, best first
            elites = torch.gather(candidates, 1, elite_index[:, :, None, None].expand(-1, -1, *mean.shape[1:]))
            iteration_best.append(elite_returns[:, 0])
            improved = elite_returns[:, 0] > best_return
            best_plan = torch.where(improved[:, None, None], elites[:, 0], best_plan)
            best_return = torch.where(improved, elite_returns[:, 0], best_return)
            weights = torch.isfinite(elite_returns).to(mean.dtype)[:, :, None, None]
            counts = weights.sum(1).clamp_min(1)
            succeeded = (weights[:, 0, 0, 0] > 0)[:, None, None]
            elite_mean = (elites * weights).sum(1) / counts
            elite_std = ((((elites - elite_mean.unsqueeze(1)) ** 2) * weights).sum(1) / counts).sqrt()
            new_mean = self.momentum * mean + (1 - self.momentum) * elite_mean
            new_std = self.momentum * std + (1 - self.momentum) * elite_std
            mean, std = torch.where(succeeded, new_mean, mean), torch.where(succeeded, new_std, std)
            kept = elites[:, : self.n_kept] if self.n_kept > 0 else None
        failed = ~torch.isfinite(best_return)
        plan, failed = fall_back_where_failed(best_plan, initial_plan, failed)
        return plan, {"failed": failed, "elites": elites[:, : self.n_kept], "iteration_best": torch.stack(iteration_best)}
