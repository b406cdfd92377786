"""What all planners share: the ``plan`` signature and the rule for failed planning problems."""

from __future__ import annotations

import logging
from typing import Any, ClassVar

import torch

from regmpc.planning.objective import Objective

logger = logging.getLogger("regmpc")


class Planner:
    """Searches action sequences (B, H, A) maximising ``objective``, within [low, high] per action."""

    name: ClassVar[str] = ""
    """The name it is registered under (``planner=name``); set by ``register_planner``."""
    n_kept: int = 0
    """Sequences the planner carries from one time step to the next (iCEM's elites); 0: none."""

    @property
    def candidates(self) -> int:
        """Action sequences per planning problem that one objective call evaluates (its population)."""
        return int(getattr(self, "population_size", 1))

    @staticmethod
    def sample_settings(trial: Any) -> dict[str, Any]:
        """An Optuna search space over this planner's own main settings: ``planner_kwargs`` drawn
        from ``trial`` (the zoo's ``-optimize``); none by default."""
        return {}

    def plan(
        self,
        objective: Objective,
        initial_plan: torch.Tensor,
        low: torch.Tensor,
        high: torch.Tensor,
        previous_elites: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, dict[str, Any]]:
        """:param initial_plan: (B, H, A) warm start (the previous plan shifted by one step).
        :param previous_elites: (B, n_kept, H, A) the sequences this planner returned in
            ``info["elites"]`` at the previous step, shifted the same way; ignored when ``n_kept`` is 0.
        :param generator: the source of every random draw (None: torch's global generator), so an
            agent that owns a seeded one plans reproducibly.

        :return: plan (B, H, A) and info with ``iteration_best`` (iterations, B), the best objective
            among each iteration's candidates (``-inf`` where none was finite), and ``failed`` (B,)
            bool: problems where every candidate's objective was non-finite, for which the initial
            plan is returned.
        """
        raise NotImplementedError


def stack_or_empty(values: list[torch.Tensor], n_problems: int, like: torch.Tensor) -> torch.Tensor:
    """(iterations, B) from per-iteration (B,) tensors; (0, B) when a planner ran no iteration."""
    return torch.stack(values) if values else like.new_empty((0, n_problems))


def fall_back_where_failed(
    plan: torch.Tensor, initial_plan: torch.Tensor, failed: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """``initial_plan`` rows where planning failed, or where the plan is not finite (a planner's
    arithmetic overflowed), logging a warning; returns the plans and the rows that failed (B,)."""
    failed = failed | ~torch.isfinite(plan).flatten(1).all(dim=1)
    if bool(failed.any()):
        logger.warning(
            "Planning failed for %d of %d states (every candidate's objective, or the plan, was non-finite); "
            "executing the previous plan shifted by one step.",
            int(failed.sum()),
            failed.numel(),
        )
        plan = torch.where(failed[:, None, None], initial_plan, plan)
    return plan, failed


def finite_or_minus_inf(returns: torch.Tensor) -> torch.Tensor:
    return torch.where(torch.isfinite(returns), returns, torch.full_like(returns, -torch.inf))
