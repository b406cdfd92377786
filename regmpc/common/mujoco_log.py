"""MuJoCo's warnings through Python's logging: by default MuJoCo prints each one and appends it to a
MUJOCO_LOG.TXT in the working folder (MuJoCo 4 warns that Gymnasium's HalfCheetah model uses a
deprecated attribute every time one is made)."""

from __future__ import annotations

import importlib.util
import logging

logger = logging.getLogger("regmpc.mujoco")


def _log(message: str) -> None:
    # A deprecation in a model Gymnasium ships is nothing a user can act on; MuJoCo's runtime
    # warnings (a NaN in the state, too many contacts) are.
    logger.log(logging.DEBUG if "deprecated" in message else logging.WARNING, "MuJoCo: %s", message)


def route_mujoco_warnings() -> None:
    """Send MuJoCo's warnings to the ``regmpc.mujoco`` logger (deprecations at DEBUG, the rest at
    WARNING) unless someone set a handler already; a no-op without MuJoCo."""
    if importlib.util.find_spec("mujoco") is None:
        return
    import mujoco

    if mujoco.get_mju_user_warning() is None:
        mujoco.set_mju_user_warning(_log)
