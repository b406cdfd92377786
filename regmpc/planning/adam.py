"""Gradient-based planning: Adam on the action sequences, through the unrolled model."""

from __future__ import annotations

from typing import Any

import torch

from regmpc.planning.base import Planner, fall_back_where_failed, finite_or_minus_inf
from regmpc.planning.cem import CEMPlanner
from regmpc.planning.objective import Objective


class AdamPlanner(Planner):
    """Projected Adam ascent on ``n_restarts`` initialisations per problem, the best plan seen kept.

    Restart 0 starts from the warm-start plan (after ``cem_init_iterations`` CEM iterations, as the
    paper does for Reacher and Pusher); the others start uniformly at random within the bounds.
    All B x ``n_restarts`` sequences go through the model in one batched objective call per
    iteration; gradients flow to the actions only.

    :param learning_rate: Adam step size on the scaled actions.
    :param iterations: Adam steps.
    :param n_restarts: initialisations optimised together per problem.
    :param cem_init_iterations: CEM iterations to refine the warm start first (0: none).
    :param cem: the CEM that runs those iterations (build it with ``iterations=cem_init_iterations``).
    """

    def __init__(
        self,
        learning_rate: float = 0.1,
        iterations: int = 10,
        n_restarts: int = 5,
        cem_init_iterations: int = 0,
        cem: CEMPlanner | None = None,
    ) -> None:
        if learning_rate <= 0:
            raise ValueError(f"planner_lr must be positive, got {learning_rate}.")
        if iterations < 1 or n_restarts < 1 or cem_init_iterations < 0:
            raise ValueError(
                "Adam planning needs planner_iterations >= 1, n_restarts >= 1 and cem_init_iterations >= 0, "
                f"got {iterations}, {n_restarts} and {cem_init_iterations}."
            )
        self.learning_rate = learning_rate
        self.iterations = iterations
        self.n_restarts = n_restarts
        self.cem_init_iterations = cem_init_iterations
        self.cem = cem if cem is not None else CEMPlanner(iterations=max(cem_init_iterations, 1))

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        start = initial_plan
        if self.cem_init_iterations > 0:
            start, _ = self.cem.plan(objective, initial_plan, low, high)
        n_problems = start.shape[0]
        candidates = low + (high - low) * torch.rand(
            (n_problems, self.n_restarts, *start.shape[1:]), dtype=start.dtype, device=start.device
        )
        candidates[:, 0] = start
        best_plan = start.clone()
        best_return = torch.full((n_problems,), -torch.inf, dtype=start.dtype, device=start.device)
        rows = torch.arange(n_problems, device=start.device)
        with torch.enable_grad():
            actions = candidates.requires_grad_(True)
            optimizer = torch.optim.Adam([actions], lr=self.learning_rate)
            for iteration in range(self.iterations + 1):
                last = iteration == self.iterations
                with torch.set_grad_enabled(not last):
                    returns, _ = objective(actions)
                finite = torch.isfinite(returns)
                values, index = finite_or_minus_inf(returns.detach()).max(dim=1)
                improved = values > best_return
                best_plan = torch.where(improved[:, None, None], actions.detach()[rows, index], best_plan)
                best_return = torch.where(improved, values, best_return)
                if last:
                    break
                objective_sum = torch.where(finite, returns, torch.zeros_like(returns)).sum()
                (gradient,) = torch.autograd.grad(-objective_sum, actions)
                actions.grad = torch.nan_to_num(gradient, nan=0.0, posinf=0.0, neginf=0.0)
                optimizer.step()
                with torch.no_grad():
                    actions.clamp_(low, high)
        failed = ~torch.isfinite(best_return)
        return fall_back_where_failed(best_plan, initial_plan, failed), {"failed": failed}
