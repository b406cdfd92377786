"""The one interface every dynamics model offers the policy: fit on a replay buffer, and a planning
step (with its state across a rollout), so nothing above this floor checks which kind of model it has."""

from __future__ import annotations

from typing import Protocol

import torch
from torch import nn

from regmpc.common.types import History, StepFn
from regmpc.models.frozen import FLOAT32, Precision


class TransitionSource(Protocol):
    """What fitting reads from a replay buffer (``regmpc.common.buffers.EpisodeReplayBuffer``)."""

    def transitions(self) -> dict[str, torch.Tensor]: ...

    def transition_windows(self, window: int) -> dict[str, torch.Tensor]: ...


def transitions_on(buffer: TransitionSource, device: torch.device) -> dict[str, torch.Tensor]:
    """Every transition in ``buffer`` (observations, actions, next_observations, rewards), on ``device``."""
    return {key: value.to(device) for key, value in buffer.transitions().items()}


class StatelessStep:
    """A planning step whose every rollout uses the same memoryless step function."""

    def __init__(self, step_fn: StepFn) -> None:
        self.step_fn = step_fn

    def prepare(self, rows: int, horizon: int) -> None:
        """Draw up front what the next rollout's steps sample, where the step function samples
        (:class:`~regmpc.models.propagation.ParticleStep`); a deterministic one has nothing to draw."""
        prepare = getattr(self.step_fn, "prepare", None)
        if prepare is not None:
            prepare(rows, horizon)

    def begin(self, n_candidates: int) -> StepFn:
        return self.step_fn


class Dynamics(nn.Module):
    """A learned model of ``obs, scaled action -> next obs`` (and the reward when ``learn_reward``).

    Observations are in the environment's units and actions scaled to [-1, 1], as the replay buffer
    stores them.
    """

    learn_reward: bool = False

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
        """Fit on everything in ``buffer``; return metrics including ``val_mse`` and ``seconds``.

        ``matmul_dtype``: what the training's matrix products compute in (bfloat16: autocast, the weights,
        optimiser state and loss stay float32; see :func:`~regmpc.models.training.fit_precision`). A model
        that cannot use it fits in float32."""
        raise NotImplementedError

    def history_length(self, horizon: int) -> int:
        """Past steps a planning rollout of ``horizon`` steps is warmed up on (0: memoryless)."""
        return 0

    def planning_step(
        self,
        history: History | None,
        n_particles: int,
        propagation: str,
        generator: torch.Generator | None = None,
        precision: Precision = FLOAT32,
    ):
        """The planning step from B start states (``history``: their recent past when
        :meth:`history_length` is positive, else None), ``n_particles`` rows per candidate;
        ``generator`` draws whatever the step samples (None: torch's global generator); ``precision``
        is what the model's hidden layers may compute in (states stay float32; a model may stay
        float32 throughout).

        :return: an object with ``begin(n_candidates) -> StepFn`` (see :class:`StatelessStep`).
        """
        raise NotImplementedError
