"""Changing a planning setting on a built agent: it reaches the policy, or is refused."""

from __future__ import annotations

from typing import Any

from regmpc.regmpc.policies import MPCPolicy, MPCSettings

_PLANNING_SETTINGS = frozenset(MPCSettings.names())
_UNSET: Any = object()


def _same(value: Any, current: Any) -> bool:
    try:
        return type(value) is type(current) and bool(value == current)
    except Exception:  # a value whose == is not a truth value (an array): not the same
        return False


class LiveSettings:
    """For an agent that keeps :class:`MPCSettings`' names as attributes and its policy as ``policy``."""

    def __setattr__(self, name: str, value: Any) -> None:
        """A planning setting changed on an agent whose policy is built reaches the policy
        (``agent.reg_weight = 0.5`` plans with 0.5 from the next step) where the policy can take it
        (:data:`regmpc.regmpc.policies.LIVE_SETTINGS`), and is refused otherwise, rather than kept on
        the agent unused until the policy is rebuilt."""
        policy, current = self.__dict__.get("policy"), self.__dict__.get(name, _UNSET)
        changed = name in _PLANNING_SETTINGS and current is not _UNSET and value is not current and not _same(value, current)
        if changed and isinstance(policy, MPCPolicy):
            policy.change_settings(**{name: value})
        super().__setattr__(name, value)
