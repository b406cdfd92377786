"""What every trajectory regulariser shares: windows of consecutive (observation, action) pairs,
standardised with statistics of the replay data, scored by a density model's penalty."""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import nn

from regmpc.models.frozen import FLOAT32, Precision
from regmpc.models.normalizer import MIN_INPUT_STD, Normalizer


class WindowRegularizer(nn.Module):
    """Penalty on windows of ``window`` consecutive (observation, action) pairs of a trajectory.

    The paper's Eq. 3: the objective subtracts ``reg_weight * sum_tau penalty(x_tau)`` where
    ``x_tau`` concatenates ``o_tau, a_tau, ..., o_{tau+w-1}, a_{tau+w-1}``. Subclasses implement
    ``_fit_normalized`` and ``_window_penalty`` on standardised window vectors.

    :param obs_dim: observation size O.
    :param act_dim: action size A (scaled actions, as stored in the replay buffer).
    :param window: pairs per window w.
    """

    def __init__(self, obs_dim: int, act_dim: int, window: int = 1) -> None:
        super().__init__()
        if window < 1:
            raise ValueError(f"The regulariser window must be at least 1 step, got {window}.")
        self.obs_dim, self.act_dim, self.window = obs_dim, act_dim, window
        self.pair_dim = obs_dim + act_dim
        self.normalizer = Normalizer(self.pair_dim, MIN_INPUT_STD)

    @property
    def window_dim(self) -> int:
        return self.window * self.pair_dim

    def fit(
        self,
        windows: torch.Tensor,
        epochs: int = 100,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        progress: bool = False,
        fit_normalizer: bool = True,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        """Fit on replay windows (N, w, O + A) in environment units (actions scaled).

        The training settings apply to learned regularisers (the DAE); closed-form ones ignore them.
        ``fit_normalizer=False`` keeps the current standardisation (identity unless set), for data
        already in a model's scaled units. ``matmul_dtype``: what a learned regulariser's minibatch products
        compute in (see :func:`~regmpc.models.training.fit_precision`).

        :return: training metrics, at least ``loss``.
        """
        if windows.dim() != 3 or windows.shape[1:] != (self.window, self.pair_dim):
            raise ValueError(f"Expected windows of shape (N, {self.window}, {self.pair_dim}), got {tuple(windows.shape)}.")
        if fit_normalizer:
            self.normalizer.fit(windows.reshape(-1, self.pair_dim))
        normalized = self.normalizer.normalize(windows).reshape(len(windows), self.window_dim)
        return self._fit_normalized(normalized, epochs, batch_size, learning_rate, progress, matmul_dtype)

    def penalty(self, obs_seq: torch.Tensor, act_seq: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        """Summed penalty over every window of a trajectory.

        :param obs_seq: (..., T, O) observations o_0 .. o_{T-1}.
        :param act_seq: (..., T, A) the actions taken in them.
        :param mask: optional (..., T) weights (1 while the imagined episode is alive); a window
            counts with the weight of its last step.
        :return: (...,) penalty; zero when T < w.
        """
        return self.summed_penalty(obs_seq, act_seq, mask, self._window_penalty)

    def planning_penalty(self, precision: Precision = FLOAT32) -> WindowRegularizer | PlanningPenalty:
        """What planning rollouts score with: a learned regulariser's network with its hidden layers
        in ``precision``; a closed-form one (and float32) is the regulariser itself."""
        return self

    def summed_penalty(
        self,
        obs_seq: torch.Tensor,
        act_seq: torch.Tensor,
        mask: torch.Tensor | None,
        window_penalty: Callable[[torch.Tensor], torch.Tensor],
    ) -> torch.Tensor:
        """:meth:`penalty` with the windows scored by ``window_penalty``."""
        pairs = self.normalizer.normalize(torch.cat([obs_seq, act_seq], dim=-1))
        steps = pairs.shape[-2]
        if steps < self.window:
            return pairs.new_zeros(pairs.shape[:-2])
        # unfold gives (..., T - w + 1, D, w); pairs must be concatenated in time order.
        windows = pairs.unfold(-2, self.window, 1).transpose(-1, -2).reshape(*pairs.shape[:-2], -1, self.window_dim)
        per_window = window_penalty(windows)
        if mask is not None:
            per_window = per_window * mask[..., self.window - 1 :]
        return per_window.sum(-1)

    def _fit_normalized(
        self,
        windows: torch.Tensor,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        progress: bool,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        raise NotImplementedError

    def _window_penalty(self, windows: torch.Tensor) -> torch.Tensor:
        """(..., W, window_dim) standardised windows -> (..., W) penalties."""
        raise NotImplementedError


class PlanningPenalty:
    """A regulariser's penalty with its windows scored by a planning copy of its network."""

    def __init__(self, regularizer: WindowRegularizer, window_penalty: Callable[[torch.Tensor], torch.Tensor]) -> None:
        self.regularizer, self.window_penalty = regularizer, window_penalty

    def penalty(self, obs_seq: torch.Tensor, act_seq: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.regularizer.summed_penalty(obs_seq, act_seq, mask, self.window_penalty)
