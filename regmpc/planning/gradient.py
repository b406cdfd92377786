"""Projected Adam ascent on action sequences: the loop gradient-based planning (closed loop, a few
iterations per step) and open-loop optimisation (thousands of iterations, once) share."""

from __future__ import annotations

from collections.abc import Callable

import torch

from regmpc.common.progress import progress_bar

ScoreFn = Callable[[torch.Tensor], torch.Tensor]
"""Action sequences (..., H, A) -> scores (...,); higher is better, non-finite is infeasible."""


def projected_adam(
    score_fn: ScoreFn,
    start: torch.Tensor,
    low: torch.Tensor,
    high: torch.Tensor,
    iterations: int,
    learning_rate: float,
    progress: str | None = None,
    record_last: bool = False,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Adam on ``start`` (..., H, A), projected onto [low, high] after every step; each sequence is
    optimised independently in the same batched computation. Non-finite scores count as ``-inf``
    and their gradients are dropped.

    :param progress: a progress-bar title, or None for none.
    :param record_last: score the final iterate under autograd recording too, as the others (the same
        scores; faster where recorded calls are compiled and unrecorded ones are not).
    :return: the best sequence seen per row (..., H, A), its score (...,) (``-inf`` where no
        score was ever finite; the row then holds ``start``), and every iteration's scores
        (iterations + 1, ...).
    """
    best = start.detach().clone()
    best_score = torch.full(start.shape[:-2], -torch.inf, dtype=start.dtype, device=start.device)
    history = []
    actions = start.detach().clone().requires_grad_(True)
    optimizer = torch.optim.Adam([actions], lr=learning_rate)
    bar = progress_bar(range(iterations + 1), desc=progress, enabled=progress is not None, leave=False)
    with torch.enable_grad():
        for iteration in bar:
            last = iteration == iterations
            with torch.set_grad_enabled(record_last or not last):
                scores = score_fn(actions)
            finite = torch.isfinite(scores)
            values = torch.where(finite, scores.detach(), torch.full_like(scores, -torch.inf))
            history.append(values)
            improved = values > best_score
            best = torch.where(improved[..., None, None], actions.detach(), best)
            best_score = torch.where(improved, values, best_score)
            if progress is not None and iteration % 100 == 0:
                bar.set_postfix(best=f"{float(best_score.max()):.4g}")
            if last:
                break
            (gradient,) = torch.autograd.grad(-torch.where(finite, scores, torch.zeros_like(scores)).sum(), actions)
            actions.grad = torch.nan_to_num(gradient, nan=0.0, posinf=0.0, neginf=0.0)
            optimizer.step()
            with torch.no_grad():
                actions.clamp_(low, high)
    return best, best_score, torch.stack(history)
