"""PETS's particle propagation through a probabilistic ensemble (Chua et al. 2018): step functions
for the planning objective, every member evaluated in one batched computation."""

from __future__ import annotations

from typing import Protocol

import torch
import torch.nn.functional as F

from regmpc.models.frozen import FLOAT32, FrozenMLP, Precision
from regmpc.models.normalizer import Normalizer


class PropagatedModel(Protocol):
    """What particle propagation reads of a probabilistic ensemble (``ProbabilisticDynamics``,
    which imports this module for its planning step: named by its shape, not by import)."""

    ensemble_size: int
    obs_dim: int
    out_dim: int
    learn_reward: bool
    target_normalizer: Normalizer

    @property
    def min_logvar(self) -> torch.Tensor: ...  # read only: a Parameter is one

    @property
    def max_logvar(self) -> torch.Tensor: ...

    def planning_network(self, precision: Precision = FLOAT32, spread: bool = False) -> FrozenMLP: ...


PROPAGATIONS = ("ts_inf", "ts1", "expectation")


def check_propagation(propagation: str, n_particles: int, ensemble_size: int) -> None:
    """:raises ValueError: an unknown propagation, or particles the propagation cannot spread over the members."""
    if propagation not in PROPAGATIONS:
        raise ValueError(f"Unknown propagation {propagation!r}; choose one of {', '.join(PROPAGATIONS)}.")
    if n_particles < 1 or ensemble_size < 1:
        raise ValueError(f"n_particles and ensemble_size must be at least 1, got {n_particles} and {ensemble_size}.")
    if propagation != "expectation" and n_particles % ensemble_size:
        raise ValueError(
            f"{propagation} gives each member the same number of particles: n_particles ({n_particles}) must be "
            f"a multiple of ensemble_size ({ensemble_size})."
        )


def soft_clamp(x: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """``x`` kept smoothly between ``low`` and ``high`` (PETS's bounds on the log-variance)."""
    x = high - F.softplus(high - x)
    return low + F.softplus(x - low)


class ParticleStep:
    """A step function over rows grouped by candidate, ``n_particles`` consecutive rows each, on the
    model's folded planning network (hidden layers in ``precision``).

    - "ts_inf": particle p of every candidate always uses member ``p % E`` (TS-infinity);
      next states are sampled from that member's Gaussian.
    - "ts1": the particles of each candidate are reassigned to members at random every step.
    - "expectation": every row moves to the mean of the members' mean predictions (no sampling).

    Its random numbers come from ``generator`` as the steps need them, or, after :meth:`prepare`, from
    the ones drawn there (the same numbers, drawn up front: a compiled rollout then draws nothing).
    """

    def __init__(
        self,
        model: PropagatedModel,
        propagation: str,
        n_particles: int,
        generator: torch.Generator | None = None,
        precision: Precision = FLOAT32,
    ) -> None:
        check_propagation(propagation, n_particles, model.ensemble_size)
        self.propagation, self.n_particles, self.generator = propagation, n_particles, generator
        self.members, self.obs_dim, self.out_dim, self.learn_reward = (
            model.ensemble_size,
            model.obs_dim,
            model.out_dim,
            model.learn_reward,
        )
        self.network = model.planning_network(precision, spread=propagation != "expectation")
        self.target_std = model.target_normalizer.std
        self.min_logvar, self.max_logvar = model.min_logvar.detach(), model.max_logvar.detach()
        self.drawn: list[torch.Tensor] = []

    def prepare(self, rows: int, horizon: int) -> None:
        """Draw every random number a rollout of ``horizon`` steps over ``rows`` rows will use, in the
        order its steps use them (so the rollout gives what drawing step by step gives)."""
        drawn = []
        if self.propagation != "expectation":
            device, generator = self.target_std.device, self.generator
            shuffle_shape = (rows // self.n_particles, self.n_particles)
            noise_shape = (self.members, rows // self.members, self.out_dim)
            for _ in range(horizon):
                if self.propagation == "ts1":
                    drawn.append(torch.rand(shuffle_shape, device=device, generator=generator))
                drawn.append(torch.randn(noise_shape, device=device, generator=generator))
        self.drawn = drawn

    def _uniform(self, shape: tuple[int, ...], device: torch.device) -> torch.Tensor:
        return self.drawn.pop(0) if self.drawn else torch.rand(shape, device=device, generator=self.generator)

    def _normal(self, shape: tuple[int, ...], device: torch.device) -> torch.Tensor:
        return self.drawn.pop(0) if self.drawn else torch.randn(shape, device=device, generator=self.generator)

    def _sampled_change(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(E, K, .) rows, one block per member -> sampled changes (E, K, out) in env units."""
        out = self.network(obs, action)
        mean, logvar = out[..., : self.out_dim], soft_clamp(out[..., self.out_dim :], self.min_logvar, self.max_logvar)
        noise = self._normal(mean.shape, mean.device)
        return mean + torch.exp(0.5 * logvar) * self.target_std * noise

    def __call__(self, obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        rows, members = obs.shape[0], self.members
        if self.propagation == "expectation":
            change = self.network(obs, action).mean(0)
        else:
            order = None
            if self.propagation == "ts1":
                groups = rows // self.n_particles
                shuffle = torch.argsort(self._uniform((groups, self.n_particles), obs.device), dim=1)
                order = (shuffle + self.n_particles * torch.arange(groups, device=obs.device)[:, None]).reshape(-1)
                obs, action = obs[order], action[order]
            # Row r goes to member r % E: reshape (rows / E, E) and put the members first.
            by_member = self._sampled_change(
                obs.reshape(rows // members, members, -1).transpose(0, 1),
                action.reshape(rows // members, members, -1).transpose(0, 1),
            )
            change = by_member.transpose(0, 1).reshape(rows, -1)
            if order is not None:
                restored = torch.empty_like(change)
                restored[order] = change
                change = restored
                obs = obs[torch.argsort(order)]
        next_obs = obs + change[..., : self.obs_dim]
        return next_obs, change[..., self.obs_dim] if self.learn_reward else None
