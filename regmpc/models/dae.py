"""The denoising autoencoder regulariser (Boney et al. 2019, Sec. 3)."""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence

import torch
from torch import nn

from regmpc.models.frozen import FLOAT32, FrozenMLP, PlanningCache, Precision
from regmpc.models.mlp import PAPER_HIDDEN_SIZES, SWISH, BatchedMLP
from regmpc.models.regularizer import PlanningPenalty, WindowRegularizer
from regmpc.models.training import fit_optimizer, fit_precision, member_indices, run_epochs

Denoiser = Callable[[torch.Tensor], torch.Tensor]


class DenoisingAutoencoder(WindowRegularizer):
    """A DAE ``g`` trained to remove Gaussian noise from replay windows.

    For Gaussian corruption the optimal denoiser satisfies ``g(x) - x ~ sigma^2 d/dx log p(x)``,
    so the penalty ``||g(x) - x||^2`` is small on familiar windows and its gradient points back to
    the data. With ``stop_gradient=True`` the gradient flows only through ``x`` (the paper's exact
    estimator of the log-density gradient); the paper found the plain penalty (default) as good.

    :param hidden_sizes: hidden widths (default the dynamics model's three layers of 200).
    :param noise_std: corruption std in the standardised space (the paper's DAE noise sigma).
    :param stop_gradient: treat ``g(x)`` as a constant in the penalty's gradient.
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        window: int = 1,
        hidden_sizes: Sequence[int] = PAPER_HIDDEN_SIZES,
        noise_std: float = 0.1,
        stop_gradient: bool = False,
        activation: type[nn.Module] = SWISH,
    ) -> None:
        super().__init__(obs_dim, act_dim, window)
        if noise_std <= 0:
            raise ValueError(f"dae_noise_std must be positive, got {noise_std}.")
        self.noise_std = noise_std
        self.stop_gradient = stop_gradient
        self.net = BatchedMLP(self.window_dim, self.window_dim, hidden_sizes, 1, activation)
        self._planning_copy = PlanningCache()

    def denoise(self, windows: torch.Tensor) -> torch.Tensor:
        """g(x) for standardised windows (..., window_dim)."""
        flat = windows.reshape(1, -1, self.window_dim)
        return self.net(flat).reshape(windows.shape)

    def _window_penalty(
        self, windows: torch.Tensor, denoise: Callable[[torch.Tensor], torch.Tensor] | None = None
    ) -> torch.Tensor:
        denoised = (denoise or self.denoise)(windows)
        if self.stop_gradient:
            denoised = denoised.detach()
        return ((denoised - windows) ** 2).sum(-1)

    def planning_penalty(self, precision: Precision = FLOAT32) -> DenoisingAutoencoder | PlanningPenalty:
        """The penalty on a frozen copy of the denoiser, hidden layers in ``precision`` (float32: the DAE itself)."""
        if precision.dtype == torch.float32:
            return self
        network = self._planning_copy.get(self, lambda: self._frozen_denoiser(precision), precision)

        def denoise(windows: torch.Tensor) -> torch.Tensor:
            return network(windows.reshape(-1, self.window_dim)).reshape(windows.shape)

        return PlanningPenalty(self, functools.partial(self._window_penalty, denoise=denoise))

    def _frozen_denoiser(self, precision: Precision) -> FrozenMLP:
        return FrozenMLP(list(self.net.weights), list(self.net.biases), self.net.activation, (self.window_dim,), precision)

    def _fit_normalized(
        self,
        windows: torch.Tensor,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        progress: bool,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        started = time.perf_counter()
        optimizer = fit_optimizer(list(self.net.parameters()), learning_rate, matmul_dtype, windows.device)

        def step(batch: torch.Tensor) -> float:
            clean = windows[batch[0]]
            noisy = clean + self.noise_std * torch.randn_like(clean)
            with fit_precision(matmul_dtype, windows.device):
                denoised = self.denoise(noisy)
            loss = ((denoised - clean) ** 2).sum(-1).mean()
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            return loss.item()

        indices = member_indices(len(windows), 1, False, None)
        with torch.enable_grad():
            loss = run_epochs(step, indices, epochs, batch_size, "dae", progress)
        return {"loss": loss, "seconds": time.perf_counter() - started}

    def flops_per_window(self) -> int:
        return self.net.flops_per_sample()
