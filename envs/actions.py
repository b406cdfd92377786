"""The one rule every environment of this package applies to an action before it acts: a
non-finite action is an error (a simulator would turn it into a NaN state, silently), and one
outside the action space is clipped into it."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces


def checked_action(
    env_id: str, action: Any, space: spaces.Space, units: str = "", keep_float_dtype: bool = False
) -> np.ndarray:
    """``action`` as float64 of ``space``'s shape, clipped into its bounds.

    :param env_id: the environment, for the error.
    :param units: what the actions are, for the error (e.g. "valve commands in %").
    :param keep_float_dtype: a float32 action stays float32 (what the wrapped Gymnasium env computes in).
    :raises ValueError: the action holds NaN or an infinity, or does not have the space's size.
    """
    assert isinstance(space, spaces.Box)
    command = np.asarray(action)
    if not (keep_float_dtype and np.issubdtype(command.dtype, np.floating)):
        command = command.astype(np.float64)
    if command.size != int(np.prod(space.shape)):
        raise ValueError(f"{env_id} got an action of shape {command.shape}; its actions have shape {space.shape}.")
    command = command.reshape(space.shape)
    if not np.isfinite(command).all():
        raise ValueError(
            f"{env_id} got a non-finite action {command.tolist()}; actions are finite{', ' + units if units else ''}, "
            f"in [{space.low.min():g}, {space.high.max():g}] (larger ones are clipped)."
        )
    return np.clip(command, space.low, space.high)
