"""Probabilistic dynamics model: a (batched) MLP predicting mean and log-variance of the state change.

One class serves the single network of the paper (``ensemble_size=1``) and PETS's ensemble: all
members are evaluated in one batched product per layer.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import torch
from torch import nn

from regmpc.models.base import Dynamics, History, StatelessStep, StepFn, TransitionSource, transitions_on
from regmpc.models.frozen import FLOAT32, FrozenMLP, PlanningCache, Precision
from regmpc.models.mlp import PAPER_HIDDEN_SIZES, SWISH, BatchedMLP
from regmpc.models.normalizer import MIN_INPUT_STD, Normalizer
from regmpc.models.propagation import ParticleStep, check_propagation, soft_clamp
from regmpc.models.training import change_targets, fit_optimizer, fit_precision, member_indices, run_epochs, split_validation


class ProbabilisticDynamics(Dynamics):
    """Gaussian model of ``next_obs - obs`` (and optionally the reward) given (obs, action).

    Inputs and targets are standardised inside the model with statistics fitted on the training data,
    so callers work in the environment's own units. The log-variance is kept between learned soft
    bounds (PETS's ``max_logvar`` / ``min_logvar``); planning uses the mean only.

    :param obs_dim: observation size O.
    :param act_dim: action size A (actions as the planner sees them, scaled to [-1, 1]).
    :param hidden_sizes: hidden widths, default the paper's three layers of 200.
    :param ensemble_size: number of networks E (1 for RegularizedMPC, 5 for PETS).
    :param learn_reward: also predict the reward (used when no reward function is known).
    :param activation: module after every hidden layer (default swish / SiLU).
    :param weight_decay: L2 penalty on the layers' weights (not biases) while fitting, as Adam's
        ``weight_decay``; 0 (the paper's setting) for none, PETS uses 2.5e-5 to 1e-4 per layer.
    """

    def __init__(
        self,
        obs_dim: int,
        act_dim: int,
        hidden_sizes: Sequence[int] = PAPER_HIDDEN_SIZES,
        ensemble_size: int = 1,
        learn_reward: bool = False,
        activation: type[nn.Module] = SWISH,
        weight_decay: float = 0.0,
    ) -> None:
        super().__init__()
        if ensemble_size < 1:
            raise ValueError(f"ensemble_size must be at least 1, got {ensemble_size}.")
        if isinstance(weight_decay, bool) or not isinstance(weight_decay, (int, float)) or not weight_decay >= 0.0:
            raise ValueError(f"weight_decay must be a number >= 0, got {weight_decay!r}.")
        self.weight_decay = float(weight_decay)
        self.hidden_sizes = list(hidden_sizes)
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.ensemble_size = ensemble_size
        self.learn_reward = learn_reward
        self.out_dim = obs_dim + int(learn_reward)
        self.net = BatchedMLP(obs_dim + act_dim, 2 * self.out_dim, hidden_sizes, ensemble_size, activation)
        self.input_normalizer = Normalizer(obs_dim + act_dim, MIN_INPUT_STD)
        self.target_normalizer = Normalizer(self.out_dim)
        self.max_logvar = nn.Parameter(torch.full((1, 1, self.out_dim), 0.5))
        self.min_logvar = nn.Parameter(torch.full((1, 1, self.out_dim), -10.0))
        self._planning_copy = PlanningCache()

    def planning_step(
        self,
        history: History | None,
        n_particles: int,
        propagation: str,
        generator: torch.Generator | None = None,
        precision: Precision = FLOAT32,
    ) -> StatelessStep:
        """A single network (or the members' mean) plans on :meth:`mean_step`; an ensemble with
        particles on :class:`~regmpc.models.propagation.ParticleStep`. ``history`` is unused."""
        check_propagation(propagation, n_particles, self.ensemble_size)
        if self.ensemble_size == 1 and propagation == "expectation":
            return StatelessStep(self.mean_step(precision))
        return StatelessStep(ParticleStep(self, propagation, n_particles, generator, precision))

    def fit_buffer(
        self,
        buffer: TransitionSource,
        epochs: int,
        batch_size: int,
        learning_rate: float,
        val_fraction: float,
        progress: bool = False,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        """:meth:`fit` on every transition in ``buffer``."""
        device = self.min_logvar.device
        data = transitions_on(buffer, device)
        return self.fit(
            data["observations"],
            data["actions"],
            data["next_observations"],
            data["rewards"],
            epochs=epochs,
            batch_size=batch_size,
            learning_rate=learning_rate,
            val_fraction=val_fraction,
            progress=progress,
            matmul_dtype=matmul_dtype,
        )

    @property
    def observation_std(self) -> torch.Tensor:
        """(O,) each observation entry's spread in the fitted data (1 for a constant one): the unit in which
        planning measures how far the particles of a plan spread (``exploration_bonus``)."""
        return self.input_normalizer.divisor[: self.obs_dim]

    def normalized_outputs(self, inputs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(E, N, O + A) raw inputs -> normalised-target mean and bounded log-variance, each (E, N, out)."""
        out = self.net(self.input_normalizer.normalize(inputs))
        return out[..., : self.out_dim], soft_clamp(out[..., self.out_dim :], self.min_logvar, self.max_logvar)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Mean prediction in environment units.

        :param obs: (N, O), or (E, N, O) to give each member its own rows.
        :param action: scaled actions, same leading shape with A features.
        :return: next observation of the same shape as ``obs``, and the reward (same leading shape)
            when ``learn_reward`` (else None).
        """
        unbatched = obs.dim() == 2
        inputs = torch.cat([obs, action], dim=-1)
        if unbatched:
            inputs = inputs.unsqueeze(0).expand(self.ensemble_size, -1, -1)
        mean, _ = self.normalized_outputs(inputs)
        change = self.target_normalizer.denormalize(mean)
        if unbatched and self.ensemble_size == 1:
            change = change[0]
        next_obs = obs + change[..., : self.obs_dim]
        reward = change[..., self.obs_dim] if self.learn_reward else None
        return next_obs, reward

    def mean_step(self, precision: Precision = FLOAT32) -> StepFn:
        """The planner's step function: :meth:`forward`'s mean prediction on :meth:`planning_network`."""
        network, obs_dim, learn_reward = self.planning_network(precision), self.obs_dim, self.learn_reward

        def step(obs: torch.Tensor, action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
            change = network(obs, action)
            return obs + change[..., :obs_dim], change[..., obs_dim] if learn_reward else None

        return step

    def planning_network(self, precision: Precision = FLOAT32, spread: bool = False) -> FrozenMLP:
        """The network made cheaper for the hot loop: ``(obs, action) -> change`` in environment units,
        (N, .) or (E, N, .) rows, with ``spread`` also the log-variance (normalised space, unbounded).

        The normalisers are folded into the first and last layers, the log-variance head is dropped
        unless ``spread``, and the hidden layers run in ``precision`` (see :class:`FrozenMLP`). Built once
        per change of the weights (a fit, a load) and cached.
        """
        return self._planning_copy.get(self, lambda: self._folded_network(precision, spread), precision, spread)

    @torch.no_grad()
    def _folded_network(self, precision: Precision, spread: bool) -> FrozenMLP:
        weights = [w.detach() for w in self.net.weights]
        biases = [b.detach() for b in self.net.biases]
        in_mean, in_divisor = self.input_normalizer.mean, self.input_normalizer.divisor
        first = weights[0] / in_divisor[None, :, None]
        first_bias = biases[0] - (in_mean / in_divisor).view(1, 1, -1) @ weights[0]
        out = self.out_dim
        last = weights[-1][..., :out] * self.target_normalizer.std
        last_bias = biases[-1][..., :out] * self.target_normalizer.std + self.target_normalizer.mean
        if spread:
            last = torch.cat([last, weights[-1][..., out:]], -1)
            last_bias = torch.cat([last_bias, biases[-1][..., out:]], -1)
        return FrozenMLP(
            [first, *weights[1:-1], last],
            [first_bias, *biases[1:-1], last_bias],
            self.net.activation,
            (self.obs_dim, self.act_dim),
            precision,
        )

    def flops_per_prediction(self) -> int:
        """Matrix-product FLOPs of one member predicting one transition."""
        return self.net.flops_per_sample()

    def fit(
        self,
        obs: torch.Tensor,
        action: torch.Tensor,
        next_obs: torch.Tensor,
        reward: torch.Tensor | None = None,
        epochs: int = 100,
        batch_size: int = 256,
        learning_rate: float = 1e-3,
        val_fraction: float = 0.1,
        bootstrap: bool | None = None,
        progress: bool = False,
        generator: torch.Generator | None = None,
        matmul_dtype: torch.dtype = torch.float32,
    ) -> dict[str, float]:
        """Gaussian negative log-likelihood training on all transitions, ``epochs`` passes.

        :param obs, action, next_obs: (N, O), (N, A), (N, O) in environment units (actions scaled).
        :param reward: (N,) rewards, required when the model learns the reward.
        :param bootstrap: resample the training rows per member (default: when E > 1).
        :param matmul_dtype: what the minibatches' matrix products compute in (see :func:`fit_precision`);
            the validation error is computed in float32 either way.
        :return: ``nll`` (last epoch, normalised space), ``val_mse`` (held-out, normalised space,
            NaN without validation rows), ``seconds``.
        """
        started = time.perf_counter()
        inputs, targets = change_targets(obs, action, next_obs, reward, self.learn_reward)
        self.input_normalizer.fit(inputs)
        self.target_normalizer.fit(targets)
        normalized_targets = self.target_normalizer.normalize(targets)

        train_rows, val_rows = split_validation(len(inputs), val_fraction, generator)
        use_bootstrap = self.ensemble_size > 1 if bootstrap is None else bootstrap
        indices = train_rows[member_indices(len(train_rows), self.ensemble_size, use_bootstrap, generator)]
        weights = list(self.net.weights)
        weight_ids = {id(weight) for weight in weights}
        others = [p for p in self.parameters() if id(p) not in weight_ids]
        groups: list[dict[str, Any]] = [{"params": weights, "weight_decay": self.weight_decay}, {"params": others}]
        optimizer = fit_optimizer(groups, learning_rate, matmul_dtype, inputs.device)

        def step(batch: torch.Tensor) -> float:
            with fit_precision(matmul_dtype, inputs.device):
                mean, logvar = self.normalized_outputs(inputs[batch])
            nll = ((mean - normalized_targets[batch]) ** 2 * torch.exp(-logvar) + logvar).mean(dim=(1, 2)).sum()
            loss = nll + 0.01 * (self.max_logvar.sum() - self.min_logvar.sum())
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            return nll.item() / self.ensemble_size

        with torch.enable_grad():
            nll = run_epochs(step, indices, epochs, batch_size, "dynamics", progress, generator)
        return {
            "nll": nll,
            "val_mse": self.validation_mse(inputs[val_rows], normalized_targets[val_rows]),
            "seconds": time.perf_counter() - started,
        }

    @torch.no_grad()
    def validation_mse(self, inputs: torch.Tensor, normalized_targets: torch.Tensor) -> float:
        if len(inputs) == 0:
            return float("nan")
        mean, _ = self.normalized_outputs(inputs.unsqueeze(0).expand(self.ensemble_size, -1, -1))
        return float(((mean - normalized_targets) ** 2).mean())
