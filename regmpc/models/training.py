"""The minibatch loop shared by the dynamics model and the regularisers: epochs over a dataset, with
one independent shuffle (or bootstrap resample) per ensemble member."""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import Any

import torch

from regmpc.common.progress import progress_bar
from regmpc.models.frozen import bfloat16_is_fast, check_dtype_name


def resolve_fit_dtype(name: str, device: torch.device | str) -> torch.dtype:
    """What a fit's matrix products compute in: ``"auto"`` is bfloat16 where the device multiplies it in
    hardware (:func:`~regmpc.models.frozen.bfloat16_is_fast`), float32 elsewhere.

    :raises ValueError: ``name`` is not "auto", "float32" or "bfloat16".
    """
    check_dtype_name("fit_dtype", name)
    if name == "auto":
        return torch.bfloat16 if bfloat16_is_fast(device) else torch.float32
    return getattr(torch, name)


def fit_precision(matmul_dtype: torch.dtype, device: torch.device | str) -> contextlib.AbstractContextManager:
    """The region a fit's forward pass on one minibatch runs in: autocast to ``matmul_dtype`` (bfloat16: the
    matrix products and what follows them inside a network; the weights, Adam's state and the loss, which
    mixes the network's output with float32 targets, stay float32), nothing for float32. One region per
    minibatch: autocast keeps its bfloat16 copies of the weights until the region ends, and the optimiser
    changes the weights between minibatches."""
    if matmul_dtype == torch.float32:
        return contextlib.nullcontext()
    if matmul_dtype != torch.bfloat16:
        raise ValueError(f"A fit computes in float32 or bfloat16, got {matmul_dtype}.")
    return torch.autocast(torch.device(device).type, dtype=torch.bfloat16)


def fit_optimizer(
    params: Any, learning_rate: float, matmul_dtype: torch.dtype, device: torch.device | str
) -> torch.optim.Adam:
    """Adam over ``params`` (tensors or parameter groups on ``device``) for a fit computing in ``matmul_dtype``:
    with bfloat16, torch's fused step (one kernel for all parameters; what it saves: benchmarks/LOG.md); with
    float32 the unfused step, so float32 fits round exactly as earlier releases' did."""
    fused = matmul_dtype != torch.float32 and torch.device(device).type in ("cpu", "cuda")
    # None, not False, for the unfused step: fused=False would also turn off the multi-tensor (foreach) step.
    return torch.optim.Adam(params, lr=learning_rate, fused=fused or None)


def member_indices(n_samples: int, n_members: int, bootstrap: bool, generator: torch.Generator | None) -> torch.Tensor:
    """Row indices (n_members, n_samples): a bootstrap resample per member, or the identity for each."""
    if bootstrap:
        return torch.randint(n_samples, (n_members, n_samples), generator=generator)
    return torch.arange(n_samples).expand(n_members, n_samples)


def run_epochs(
    step: Callable[[torch.Tensor], float],
    indices: torch.Tensor,
    epochs: int,
    batch_size: int,
    description: str = "fit",
    progress: bool = False,
    generator: torch.Generator | None = None,
) -> float:
    """Call ``step(batch_indices)`` with (n_members, batch) index tensors, ``epochs`` passes over ``indices``.

    :return: the mean loss of the last epoch.
    """
    n_members, n_samples = indices.shape
    last_epoch_loss = float("nan")
    for _ in progress_bar(range(epochs), desc=description, enabled=progress, leave=False):
        order = torch.argsort(torch.rand(n_members, n_samples, generator=generator), dim=1)
        shuffled = torch.gather(indices, 1, order)
        losses = []
        for start in range(0, n_samples, batch_size):
            losses.append(step(shuffled[:, start : start + batch_size]))
        last_epoch_loss = sum(losses) / max(len(losses), 1)
    return last_epoch_loss


def split_validation(
    n_samples: int, val_fraction: float, generator: torch.Generator | None
) -> tuple[torch.Tensor, torch.Tensor]:
    """Random (train, validation) row indices; no validation rows when there are fewer than 10 samples."""
    order = torch.randperm(n_samples, generator=generator)
    n_val = int(n_samples * val_fraction) if n_samples >= 10 else 0
    return order[n_val:], order[:n_val]


def change_targets(
    obs: torch.Tensor, action: torch.Tensor, next_obs: torch.Tensor, reward: torch.Tensor | None, learn_reward: bool
) -> tuple[torch.Tensor, torch.Tensor]:
    """A model of the state change's (inputs, targets): (N, O + A) and (N, O [+ 1]), the reward last when learnt.

    :raises ValueError: the model learns the reward and none was given.
    """
    if learn_reward and reward is None:
        raise ValueError("This dynamics model learns the reward: pass `reward` to fit().")
    targets = next_obs - obs
    if learn_reward:
        assert reward is not None
        targets = torch.cat([targets, reward.reshape(-1, 1)], dim=-1)
    return torch.cat([obs, action], dim=-1), targets
