"""Per-feature standardisation kept as module buffers, so it saves and loads with the weights."""

from __future__ import annotations

import torch
from torch import nn

# What a model's inputs (the dynamics model's, the regulariser's) count as constant. Dividing by a
# spread this small turns any later move into thousands of sigmas: Pusher's object, grazed by the arm
# in seed 1's random episode (spread 3e-6 m), then pushed centimetres, sent the one-episode model's
# one-step error to 1e5-1e10 for every planner. Targets keep ``Normalizer``'s default: a small spread
# there only scales the model's output down, so it is modelled.
MIN_INPUT_STD = 1e-4
MIN_STD = 1e-6  # what every other feature (a model's targets) counts as constant below


class Normalizer(nn.Module):
    """Standardises the last dimension: ``(x - mean) / std``.

    A feature whose standard deviation in the data is below ``min_std`` (a fixed goal, an always-zero
    contact force) is constant: ``std`` records 0 for it, :meth:`normalize` leaves it unscaled (it
    divides by 1, so constant inputs never blow up) and :meth:`denormalize` returns its mean. So a
    model of changes never invents a change in a feature the data never changed: a Reacher rollout
    whose network moved the fixed goal fed that move, divided by the goal's small spread over two
    episodes, back in and diverged to inf within a few steps.

    :param dim: number of features.
    :param min_std: the spread below which a feature counts as constant, in the feature's units
        (``MIN_INPUT_STD`` for inputs).
    """

    mean: torch.Tensor
    std: torch.Tensor
    divisor: torch.Tensor

    def __init__(self, dim: int, min_std: float = MIN_STD) -> None:
        super().__init__()
        self.min_std = min_std
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))
        # Derived from std, so not saved: a loaded file divides as it was fitted, whatever min_std was then
        # (0 marks a constant; files from before 0.5 stored 1, which divides the same).
        self.register_buffer("divisor", torch.ones(dim), persistent=False)
        self.register_load_state_dict_post_hook(lambda module, _keys: module.refresh_divisor())

    @torch.no_grad()
    def fit(self, data: torch.Tensor) -> None:
        """Set mean and std from ``data`` of shape (N, dim)."""
        flat = data.reshape(-1, data.shape[-1])
        self.mean.copy_(flat.mean(0))
        std = flat.std(0, unbiased=False)
        self.std.copy_(torch.where(std < self.min_std, torch.zeros_like(std), std))
        self.refresh_divisor()

    @torch.no_grad()
    def refresh_divisor(self) -> None:
        """Recompute what :meth:`normalize` divides by after ``std`` changed (a fit, a load)."""
        self.divisor.copy_(torch.where(self.std == 0, torch.ones_like(self.std), self.std))

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.divisor

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.std + self.mean
