"""Per-feature standardisation kept as module buffers, so it saves and loads with the weights."""

from __future__ import annotations

import torch
from torch import nn


class Normalizer(nn.Module):
    """Standardises the last dimension: ``(x - mean) / std``.

    :param dim: number of features.
    :param min_std: features whose standard deviation is below this are left unscaled (std 1), so
        constant inputs (a fixed goal, an always-zero contact force) never blow up.
    """

    mean: torch.Tensor
    std: torch.Tensor

    def __init__(self, dim: int, min_std: float = 1e-6) -> None:
        super().__init__()
        self.min_std = min_std
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))

    @torch.no_grad()
    def fit(self, data: torch.Tensor) -> None:
        """Set mean and std from ``data`` of shape (N, dim)."""
        flat = data.reshape(-1, data.shape[-1])
        self.mean.copy_(flat.mean(0))
        std = flat.std(0, unbiased=False)
        self.std.copy_(torch.where(std < self.min_std, torch.ones_like(std), std))

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.std + self.mean
