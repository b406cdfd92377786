"""Building a part (a planner, a dynamics model, a regulariser) from its ``*_kwargs`` dict, with the
part's class as the one home of its defaults and a clear error for a keyword it does not take."""

from __future__ import annotations

import inspect
from typing import Any, TypeVar

Part = TypeVar("Part")


def accepted_keywords(cls: type, fixed: tuple[str, ...] = ()) -> dict[str, Any]:
    """The keywords ``cls`` takes, with their defaults, less the ``fixed`` ones the builder supplies."""
    parameters = inspect.signature(cls).parameters
    return {
        name: parameter.default
        for name, parameter in parameters.items()
        if parameter.kind in (parameter.POSITIONAL_OR_KEYWORD, parameter.KEYWORD_ONLY) and name not in fixed
    }


def build_part(cls: type[Part], what: str, kwargs: dict[str, Any] | None, **fixed: Any) -> Part:
    """``cls(**fixed, **kwargs)``; ``what`` names the setting in errors (e.g. "planner_kwargs for planner='cem'").

    :raises ValueError: ``kwargs`` holds a keyword ``cls`` does not take, or one the builder supplies.
    """
    if kwargs is not None and not isinstance(kwargs, dict):
        raise ValueError(f"{what} must be a dict of keywords, got {type(kwargs).__name__} {kwargs!r}.")
    kwargs = dict(kwargs or {})
    accepted = accepted_keywords(cls, tuple(fixed))
    unknown = sorted(set(kwargs) - set(accepted))
    if unknown:
        raise ValueError(f"{what} has {', '.join(map(repr, unknown))}; it accepts {', '.join(accepted) or 'nothing'}.")
    return cls(**fixed, **kwargs)
