"""Small settings for fast tests, for any planner."""

from typing import Any

from regmpc.planning import planner_settings


def small_planner(
    planner: str, population: int = 24, elites: int = 4, iterations: int = 2, restarts: int = 2
) -> dict[str, Any]:
    """``planner_kwargs`` for a quick ``planner``: the sizes it takes, its CEM initialisation's too."""
    accepted = planner_settings(planner)
    wanted = dict(population_size=population, n_elites=elites, iterations=iterations, n_restarts=restarts)
    kwargs: dict[str, Any] = {key: value for key, value in wanted.items() if key in accepted}
    if "cem_kwargs" in accepted:
        kwargs["cem_kwargs"] = dict(population_size=population, n_elites=elites)
    return kwargs


def tiny_networks(width: list[int]) -> dict[str, Any]:
    """The dynamics model and the DAE with hidden widths ``width``."""
    return dict(dynamics_kwargs=dict(hidden_sizes=width), regularizer_kwargs=dict(hidden_sizes=width))
