"""The paper's Gaussian baseline regulariser: a diagonal Gaussian density of replay windows."""

from __future__ import annotations

import math

import torch

from regmpc.models.regularizer import WindowRegularizer


class GaussianDensity(WindowRegularizer):
    """Penalty = negative log-density of a diagonal Gaussian fitted to standardised replay windows.

    Because the windows are standardised first, this penalises each feature's squared z-score,
    the simplest model of "where the data is".
    """

    log_var: torch.Tensor
    window_mean: torch.Tensor

    def __init__(self, obs_dim: int, act_dim: int, window: int = 1, min_var: float = 1e-4) -> None:
        super().__init__(obs_dim, act_dim, window)
        self.min_var = min_var
        self.register_buffer("window_mean", torch.zeros(self.window_dim))
        self.register_buffer("log_var", torch.zeros(self.window_dim))

    @torch.no_grad()
    def _fit_normalized(
        self,
        windows: torch.Tensor,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        progress: bool,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        self.window_mean.copy_(windows.mean(0))
        self.log_var.copy_(torch.log(windows.var(0, unbiased=False).clamp_min(self.min_var)))
        return {"loss": float(self._window_penalty(windows).mean())}

    def _window_penalty(self, windows: torch.Tensor) -> torch.Tensor:
        z2 = (windows - self.window_mean) ** 2 * torch.exp(-self.log_var)
        return 0.5 * (z2 + self.log_var + math.log(2 * math.pi)).sum(-1)
