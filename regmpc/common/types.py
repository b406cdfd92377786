"""The shapes of the functions and states the floors pass each other."""

from __future__ import annotations

from collections.abc import Callable

import torch

StepFn = Callable[[torch.Tensor, torch.Tensor], tuple[torch.Tensor, torch.Tensor | None]]
"""(obs (M, O), scaled action (M, A)) -> (next obs (M, O), learned reward (M,) or None)."""

RewardFn = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]
"""(obs (M, O), env-unit action (M, A), next obs (M, O)) -> reward (M,)."""

TerminationFn = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]
"""(obs (M, O), env-unit action (M, A), next obs (M, O)) -> terminated (M,) bool."""

History = tuple[torch.Tensor, torch.Tensor, torch.Tensor]
"""An env's recent past: observations (B, K, O), scaled actions (B, K, A) and valid (B, K) bool
(False before the episode started), oldest first."""
