"""Building a part (a planner, a dynamics model, a regulariser) from its ``*_kwargs`` dict, with the
part's class as the one home of its defaults and a clear error for a keyword it does not take."""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Iterable
from typing import Any, TypeVar

from regmpc.common.checks import check_type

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

    :raises ValueError: ``kwargs`` holds a keyword ``cls`` does not take, or one the builder supplies,
        or a value of another kind than the keyword's default (an int setting within ``LIMITS``).
    """
    if kwargs is not None and not isinstance(kwargs, dict):
        raise ValueError(f"{what} must be a dict of keywords, got {type(kwargs).__name__} {kwargs!r}.")
    kwargs = dict(kwargs or {})
    accepted = accepted_keywords(cls, tuple(fixed))
    unknown = sorted(set(kwargs) - set(accepted))
    if unknown:
        raise ValueError(f"{what} has {unknown_keywords(unknown, accepted)}")
    for name, value in kwargs.items():
        check_type(f"{what}: {name}", value, accepted[name])
    return cls(**fixed, **kwargs)


def unknown_keywords(unknown: Iterable[str], accepted: Iterable[str]) -> str:
    """ "'epochs' (did you mean 'model_epochs'?); it accepts ...": the end of an unknown-keyword error."""
    accepted = list(accepted)
    named = []
    for name in unknown:
        near = difflib.get_close_matches(name, accepted, n=1)
        named.append(f"{name!r}" + (f" (did you mean {near[0]!r}?)" if near else ""))
    return f"{', '.join(named)}; it accepts {', '.join(accepted) or 'nothing'}."
