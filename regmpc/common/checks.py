"""Checks of a setting's type and range, with the message a user of SB3 expects, and the upper
bounds of the sizes a setting (from a constructor, a config or a saved file) may ask for.

The bounds are far above every shipped config and below what exhausts a machine's memory: a saved
agent from someone else can ask for no more than these (README, "Saved files and trust").
"""

from __future__ import annotations

import math
import numbers
import re
from typing import Any

LIMITS: dict[str, tuple[int, int]] = {
    "horizon": (1, 1_000),
    "population_size": (1, 100_000),
    "n_elites": (1, 100_000),
    "n_restarts": (1, 10_000),
    "iterations": (1, 10_000),
    "cem_init_iterations": (0, 10_000),
    "n_particles": (1, 1_000),
    "ensemble_size": (1, 100),
    "window": (1, 1_000),
    "model_epochs": (1, 100_000),
    "regularizer_epochs": (1, 100_000),
    "fit_samples": (1, 10**12),
    "reg_weight_warmup": (0, 10**6),
    "reg_weight_fade": (0, 10**6),
    "batch_size": (1, 1_000_000),
    "buffer_size": (1, 100_000_000),
    "learning_starts": (0, 100_000_000),
    "n_envs": (1, 1_024),
}
"""(lowest, highest) of every integer setting of the agent and its parts, by keyword name."""
MAX_HIDDEN_WIDTH = 8_192
"""Units of one hidden layer at most."""
MAX_PARAMETERS = 100_000_000
"""Parameters of one network, all its ensemble members together, at most (400 MB of float32)."""
MAX_PLANNING_ROWS = 1_000_000
"""Rows one planning problem puts through the model per step at most: candidates x particles."""


def is_integer(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_number_list(value: Any, length: int | None = None, finite: bool = False) -> bool:
    """Whether ``value`` is a list of real numbers (not bools), of ``length`` when given, all finite with ``finite``."""
    return (
        isinstance(value, list)
        and (length is None or len(value) == length)
        and all(isinstance(x, numbers.Real) and not isinstance(x, bool) and (not finite or math.isfinite(x)) for x in value)
    )


def check_integer(name: str, value: Any, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int, if it is one in [low, high] (bounds from :data:`LIMITS` for the last word of
    ``name`` when not given).

    :raises ValueError: naming ``name``, the accepted range and what was given.
    """
    keyword = re.search(r"\w+$", name)  # "planner_kwargs for planner='cem': population_size" is a population_size
    default_low, default_high = LIMITS.get(keyword.group() if keyword else name, (None, None))
    low = default_low if low is None else low
    high = default_high if high is None else high
    if not is_integer(value) or (low is not None and value < low) or (high is not None and value > high):
        accepted = "an integer" + (f" in [{low}, {high}]" if high is not None else f" >= {low}" if low is not None else "")
        raise ValueError(f"{name} must be {accepted}, got {value!r}.")
    return int(value)


def check_number(name: str, value: Any, low: float | None = None, high: float | None = None, strict: bool = False) -> float:
    """``value`` as a float, if it is a finite real number >= ``low`` (> with ``strict``) and <= ``high``.

    :raises ValueError: naming ``name``, the accepted range and what was given.
    """
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if strict else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        bound = "" if low is None else f" {'>' if strict else '>='} {low}"
        bound += "" if high is None else f"{' and' if bound else ''} <= {high}"
        raise ValueError(f"{name} must be a finite number{bound}, got {value!r}.")
    return float(value)


def check_type(name: str, value: Any, default: Any) -> None:
    """Refuse a value of another kind than ``default``'s (a keyword's default in its signature):
    an int where an int is expected (within :data:`LIMITS` for a known name), a number where a
    float is, a bool, a string, a dict, a list; None and what a None default admits are not checked.

    :raises ValueError: naming ``name``, the kind expected and what was given.
    """
    if default is None:
        return
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be true or false, got {value!r}.")
    elif isinstance(default, int):
        check_integer(name, value)
    elif isinstance(default, float):
        check_number(name, value)
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise ValueError(f"{name} must be a string, got {value!r}.")
    elif isinstance(default, list | tuple) and not isinstance(value, list | tuple):
        raise ValueError(f"{name} must be a list, got {value!r}.")
    elif isinstance(default, dict) and not isinstance(value, dict):
        raise ValueError(f"{name} must be a dict, got {value!r}.")


def check_hidden_sizes(name: str, value: Any) -> tuple[int, ...]:
    """Hidden layer widths: a list of integers in [1, MAX_HIDDEN_WIDTH].

    :raises ValueError: naming ``name`` and what was given.
    """
    if not isinstance(value, list | tuple) or not all(is_integer(w) and 1 <= w <= MAX_HIDDEN_WIDTH for w in value):
        raise ValueError(f"{name} must be a list of layer widths, integers in [1, {MAX_HIDDEN_WIDTH}], got {value!r:.200}.")
    return tuple(int(width) for width in value)
