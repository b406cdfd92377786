"""The minibatch loop shared by the dynamics model and the regularisers: epochs over a dataset, with
one independent shuffle (or bootstrap resample) per ensemble member."""

from __future__ import annotations

from collections.abc import Callable

import torch

from regmpc.common.progress import progress_bar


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
