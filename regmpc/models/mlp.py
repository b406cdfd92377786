"""A stack of fully connected layers evaluated for several independent members at once.

All members live in the same weight tensors (member, in, out), so an ensemble of five costs one
batched matrix product per layer, and a single network is the same code with one member.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import torch
from torch import nn

from regmpc.common.checks import MAX_PARAMETERS, check_hidden_sizes

PAPER_HIDDEN_SIZES = (200, 200, 200)
"""The paper's networks: three hidden layers of 200 (the dynamics model and the DAE alike)."""
SWISH = nn.SiLU
"""The paper's activation (swish, x * sigmoid(x))."""


def check_parameter_count(count: int) -> None:
    """:raises ValueError: a network of more than ``MAX_PARAMETERS`` (checked before it is allocated)."""
    if count > MAX_PARAMETERS:
        raise ValueError(
            f"These settings make a network of {count} parameters; at most {MAX_PARAMETERS} are built "
            "(fewer or narrower hidden layers, or fewer ensemble members)."
        )


class BatchedMLP(nn.Module):
    """``n_members`` MLPs with identical shapes, evaluated with one ``baddbmm`` per layer.

    :param in_dim: input features.
    :param out_dim: output features.
    :param hidden_sizes: widths of the hidden layers, e.g. (200, 200, 200).
    :param n_members: number of independent networks.
    :param activation: module applied after every hidden layer.
    """

    def __init__(
        self,
        in_dim: int,
        out_dim: int,
        hidden_sizes: Sequence[int],
        n_members: int,
        activation: type[nn.Module],
    ) -> None:
        super().__init__()
        sizes = [in_dim, *check_hidden_sizes("hidden_sizes", hidden_sizes), out_dim]
        check_parameter_count(n_members * sum((fan_in + 1) * fan_out for fan_in, fan_out in itertools.pairwise(sizes)))
        self.n_members = n_members
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in itertools.pairwise(sizes):
            # Truncated-normal init scaled by fan-in, as PETS does for its probabilistic networks.
            weight = torch.empty(n_members, fan_in, fan_out)
            nn.init.trunc_normal_(weight, std=1.0 / (2.0 * math.sqrt(fan_in)))
            self.weights.append(nn.Parameter(weight))
            self.biases.append(nn.Parameter(torch.zeros(n_members, 1, fan_out)))
        self.activation = activation()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """:param x: (n_members, N, in_dim). :return: (n_members, N, out_dim)."""
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(bias, x, weight)
            if i < last:
                x = self.activation(x)
        return x

    def flops_per_sample(self) -> int:
        """Multiply-adds times two of one member's matrix products for one input row."""
        return sum(2 * w.shape[1] * w.shape[2] for w in self.weights)
