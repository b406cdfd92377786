"""Planners by name. A planner module registers its class with :func:`register_planner`; every module
of this package is imported on first lookup, so a new planner is one file here (plus its tests) and
the agent, the command line, the zoo, the Optuna sampler and the benchmarks find it by name."""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from typing import Any, TypeVar

from regmpc.common.parts import accepted_keywords, build_part
from regmpc.planning.base import Planner

PlannerType = TypeVar("PlannerType", bound=type[Planner])
_PLANNERS: dict[str, type[Planner]] = {}


def register_planner(name: str) -> Callable[[PlannerType], PlannerType]:
    """Class decorator: make the planner class known as ``name`` (``planner=name`` in the agent)."""

    def register(cls: PlannerType) -> PlannerType:
        cls.name = name
        _PLANNERS[name] = cls
        return cls

    return register


def _import_planner_modules() -> None:
    package = importlib.import_module("regmpc.planning")
    for module in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"regmpc.planning.{module.name}")


def planner_names() -> tuple[str, ...]:
    """Every registered planner's name, in registration order (the paper's CEM and Adam first)."""
    _import_planner_modules()
    return tuple(_PLANNERS)


def planner_class(name: str) -> type[Planner]:
    """:raises ValueError: no planner is registered as ``name``."""
    names = planner_names()
    if name not in _PLANNERS:
        raise ValueError(f"Unknown planner {name!r}; choose one of {', '.join(names)}.")
    return _PLANNERS[name]


def planner_settings(name: str) -> dict[str, Any]:
    """The keywords ``planner_kwargs`` accepts for planner ``name``, with their defaults."""
    return accepted_keywords(planner_class(name))


def make_planner(name: str, planner_kwargs: dict[str, Any] | None = None) -> Planner:
    """The planner registered as ``name``, built with ``planner_kwargs`` (its own defaults for the rest).

    :raises ValueError: an unknown planner, or a keyword the planner does not take.
    """
    return build_part(planner_class(name), f"planner_kwargs for planner={name!r}", planner_kwargs)
