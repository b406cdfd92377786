"""``predict``'s state for an MPC policy: what one planning step hands the next, as a tuple of arrays.

Slot by slot: the warm-start plans (n_envs, H, A) of scaled actions, already shifted by one step;
for a planner that keeps sequences (iCEM) its elites (n_envs, K, H, A), shifted the same way; for
a model with memory the recent history (observations (n_envs, K, O), executed scaled actions
(n_envs, K, A), valid (n_envs, K)). Rows whose ``episode_start`` is true start again from zeros
and an empty history.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import torch

from regmpc.common.types import History

PlanState = tuple[np.ndarray, ...]
logger = logging.getLogger("regmpc")


def shift_one_step(sequences: torch.Tensor) -> torch.Tensor:
    """(..., H, A) -> the same sequences advanced one step along H, a zero action appended."""
    return torch.cat([sequences[..., 1:, :], torch.zeros_like(sequences[..., :1, :])], dim=-2)


def advance_history(history: History, obs: torch.Tensor, action: torch.Tensor) -> History:
    """Drop the oldest step and append (``obs`` (B, O), ``action`` (B, A)) as the newest, valid."""
    past_obs, past_actions, valid = history
    return (
        torch.cat([past_obs[:, 1:], obs[:, None]], dim=1),
        torch.cat([past_actions[:, 1:], action[:, None]], dim=1),
        torch.cat([valid[:, 1:], torch.ones_like(valid[:, :1])], dim=1),
    )


@dataclass(frozen=True)
class PlanInputs:
    """What a planning step starts from, per observation (B first)."""

    initial_plans: torch.Tensor
    """(B, H, A) warm starts."""
    previous_elites: torch.Tensor | None
    """(B, K, H, A) the planner's kept sequences, or None when it keeps none."""
    history: History | None
    """The model's recent past, or None for a memoryless model."""


@dataclass(frozen=True)
class PlanStateLayout:
    """Which slots a policy's state has and their shapes (n_envs first)."""

    horizon: int
    obs_dim: int
    act_dim: int
    n_kept: int
    history_length: int

    def slots(self) -> dict[str, tuple[int, ...]]:
        """Slot name -> shape after n_envs, in tuple order."""
        slots: dict[str, tuple[int, ...]] = {"plans": (self.horizon, self.act_dim)}
        if self.n_kept:
            slots["elites"] = (self.n_kept, self.horizon, self.act_dim)
        if self.history_length:
            slots["history_obs"] = (self.history_length, self.obs_dim)
            slots["history_actions"] = (self.history_length, self.act_dim)
            slots["history_valid"] = (self.history_length,)
        return slots

    def unpack(
        self, state: PlanState | None, episode_start: np.ndarray | None, n_obs: int, device: torch.device
    ) -> PlanInputs:
        """:raises ValueError: ``state`` is not one this layout packed for ``n_obs`` environments."""
        slots = self.slots()
        if state is not None and len(state) != len(slots):
            raise ValueError(
                f"state has {len(state)} parts, this policy's has {len(slots)} ({', '.join(slots)}): "
                "pass the state this policy returned, or None."
            )
        tensors = {}
        for index, (slot, shape) in enumerate(slots.items()):
            full_shape = (n_obs, *shape)
            if state is None:
                tensors[slot] = torch.zeros(full_shape, device=device)
                continue
            values = np.asarray(state[index], dtype=np.float32)
            if values.shape != full_shape:
                raise ValueError(
                    f"state holds {slot.replace('_', ' ')} of shape {values.shape}, expected {full_shape} (n_envs first): "
                    "pass the state this policy returned for the same number of environments, or None."
                )
            tensor = torch.as_tensor(values, device=device).clone()
            broken = ~torch.isfinite(tensor).flatten(1).all(dim=1)
            if bool(broken.any()):  # a plan that is not finite is a failed plan: start that row afresh
                logger.warning(
                    "predict's state holds non-finite %s for %d of %d envs; they start afresh.", slot, int(broken.sum()), n_obs
                )
                tensor[broken] = 0.0
            if episode_start is not None:
                tensor[torch.as_tensor(np.asarray(episode_start, dtype=bool).reshape(n_obs), device=device)] = 0.0
            tensors[slot] = tensor
        elites = tensors["elites"] if self.n_kept and state is not None else None
        history = None
        if self.history_length:
            history = (tensors["history_obs"], tensors["history_actions"], tensors["history_valid"] > 0.5)
        return PlanInputs(tensors["plans"], elites, history)

    def pack(
        self,
        plans: torch.Tensor,
        elites: torch.Tensor | None,
        history: History | None,
        obs: torch.Tensor,
        executed: torch.Tensor,
    ) -> PlanState:
        """The next state after executing ``executed`` (B, A) scaled actions in ``obs`` (B, O)."""
        state: PlanState = (shift_one_step(plans).cpu().numpy(),)
        if self.n_kept:
            assert elites is not None
            state += (shift_one_step(elites).cpu().numpy(),)
        if self.history_length:
            assert history is not None
            state += tuple(part.cpu().numpy() for part in advance_history(history, obs, executed))
        return state
