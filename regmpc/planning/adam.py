"""Gradient-based planning: Adam on the action sequences, through the unrolled model."""

from __future__ import annotations

from typing import Any

import torch

from regmpc.common.parts import build_part
from regmpc.planning.base import Planner, fall_back_where_failed
from regmpc.planning.cem import CEMPlanner
from regmpc.planning.gradient import projected_adam
from regmpc.planning.objective import Objective
from regmpc.planning.registry import register_planner


@register_planner("adam")
class AdamPlanner(Planner):
    """Projected Adam ascent on ``n_restarts`` initialisations per problem, the best plan seen kept.

    Restart 0 starts from the warm-start plan (after ``cem_init_iterations`` CEM iterations, as the
    paper does for Reacher and Pusher); the others start uniformly at random within ``restart_scale``
    of the bounds around their middle.
    All B x ``n_restarts`` sequences go through the model in one batched objective call per
    iteration; gradients flow to the actions only.

    :param learning_rate: Adam step size on the scaled actions (the paper's "Adam LR").
    :param iterations: Adam steps.
    :param n_restarts: initialisations optimised together per problem.
    :param cem_init_iterations: CEM iterations to refine the warm start first (0: none).
    :param cem_kwargs: settings of that CEM (``CEMPlanner``'s keywords except ``iterations``).
    :param restart_scale: the random restarts' spread, as a fraction in (0, 1] of the bounds' half-width
        around their middle (1: the whole box; small: small actions, cheap where actions cost reward).
    """

    def __init__(
        self,
        learning_rate: float = 0.1,
        iterations: int = 10,
        n_restarts: int = 5,
        cem_init_iterations: int = 0,
        cem_kwargs: dict[str, Any] | None = None,
        restart_scale: float = 1.0,
    ) -> None:
        if learning_rate <= 0:
            raise ValueError(f"Adam planning needs a positive learning_rate, got {learning_rate}.")
        if iterations < 1 or n_restarts < 1 or cem_init_iterations < 0:
            raise ValueError(
                "Adam planning needs iterations >= 1, n_restarts >= 1 and cem_init_iterations >= 0, "
                f"got {iterations}, {n_restarts} and {cem_init_iterations}."
            )
        if not 0 < restart_scale <= 1:
            raise ValueError(f"Adam planning needs restart_scale in (0, 1], got {restart_scale}.")
        self.restart_scale = restart_scale
        self.learning_rate = learning_rate
        self.iterations = iterations
        self.n_restarts = n_restarts
        self.cem_init_iterations = cem_init_iterations
        self.cem = build_part(CEMPlanner, "cem_kwargs of planner='adam'", cem_kwargs, iterations=max(cem_init_iterations, 1))

    @property
    def candidates(self) -> int:
        return max(self.n_restarts, self.cem.population_size if self.cem_init_iterations > 0 else 0)

    @staticmethod
    def sample_settings(trial: Any) -> dict[str, Any]:
        return {"learning_rate": trial.suggest_float("planner_lr", 1e-3, 1.0, log=True)}

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        start = initial_plan
        if self.cem_init_iterations > 0:
            start, _ = self.cem.plan(objective, initial_plan, low, high, generator=generator)
        n_problems = start.shape[0]
        unit = torch.rand(
            (n_problems, self.n_restarts, *start.shape[1:]), dtype=start.dtype, device=start.device, generator=generator
        )
        if self.restart_scale != 1:  # left alone at 1, so runs from before the setting replay bitwise
            unit = unit.sub_(0.5).mul_(self.restart_scale).add_(0.5)
        candidates = low + (high - low) * unit
        candidates[:, 0] = start
        best_per_restart, returns, history = projected_adam(
            lambda actions: objective(actions)[0],
            candidates,
            low,
            high,
            self.iterations,
            self.learning_rate,
            record_last=getattr(objective, "compiles_recorded_calls", False),  # optional on an Objective
        )
        best_return, index = returns.max(dim=1)
        best_plan = best_per_restart[torch.arange(n_problems, device=start.device), index]
        failed = ~torch.isfinite(best_return)
        plan, failed = fall_back_where_failed(best_plan, initial_plan, failed)
        return plan, {"failed": failed, "iteration_best": history.max(dim=-1).values}
