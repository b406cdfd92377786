"""Training data for reactor models: the multiloop PI strategy under random setpoints, many plants at once."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
from regmpc_envs.reactor_pi import MultiloopPI
from regmpc_envs.reactor_plant import (
    BASE_STATE,
    SHUTDOWN_PRESSURE,
    PlantParameters,
    integrate,
    measurements,
    vapour_composition,
)
from regmpc_envs.two_phase_reactor import RANDOM_TARGET_RANGES


def collect_pi_data(
    n_plants: int = 1000,
    n_steps: int = 300,
    seed: int = 0,
    hold_steps: tuple[int, int] = (30, 100),
    progress: Callable[[range], Iterable[int]] | None = None,
) -> dict[str, np.ndarray]:
    """Run the PI strategy on ``n_plants`` plants in parallel, each one episode of ``n_steps`` 0.1 h steps
    from the base case, its setpoints redrawn uniformly (ranges ``RANDOM_TARGET_RANGES``) after random
    holds of ``hold_steps`` steps. ``n_plants * n_steps`` is the number of transitions (the paper: 0.5 M).

    :return: ``observations`` (n_plants, n_steps + 1, 10), ``actions`` (n_plants, n_steps, 3),
        ``setpoints`` (n_plants, n_steps, 3), ``states`` (n_plants, n_steps + 1, 8) and ``lengths``
        (n_plants,): steps until a shutdown (P >= 3000 kPa) ended the episode, NaN after it.
    :param progress: wraps the range of steps, for example in the caller's progress bar.
    """
    if n_plants < 1 or n_steps < 1:
        raise ValueError(f"collect_pi_data needs n_plants >= 1 and n_steps >= 1, got {n_plants} and {n_steps}.")
    rng = np.random.default_rng(seed)
    low, high = np.array(RANDOM_TARGET_RANGES).T
    state = np.repeat(BASE_STATE[None], n_plants, axis=0)
    analysed = vapour_composition(state)
    setpoints = rng.uniform(low, high, size=(n_plants, 3))
    next_change = rng.integers(hold_steps[0], hold_steps[1] + 1, size=n_plants)
    controller = MultiloopPI(setpoints=lambda: setpoints)
    obs = measurements(state, analysed)
    memory = controller.initial_memory(obs)
    params = PlantParameters()
    data: dict[str, np.ndarray] = {
        "observations": np.full((n_plants, n_steps + 1, 10), np.nan),
        "actions": np.full((n_plants, n_steps, 3), np.nan),
        "setpoints": np.full((n_plants, n_steps, 3), np.nan),
        "states": np.full((n_plants, n_steps + 1, 8), np.nan),
    }
    lengths = np.full(n_plants, n_steps)
    running = np.ones(n_plants, dtype=bool)
    data["observations"][:, 0], data["states"][:, 0] = obs, state
    for step in (progress or iter)(range(n_steps)):
        change = step >= next_change
        setpoints[change] = rng.uniform(low, high, size=(int(change.sum()), 3))
        next_change[change] += rng.integers(hold_steps[0], hold_steps[1] + 1, size=int(change.sum()))
        actions, memory = controller.act(obs, memory, setpoints)
        sampled = vapour_composition(state)
        state = integrate(state, actions, params)
        obs = measurements(state, sampled)
        data["actions"][running, step] = actions[running]
        data["setpoints"][running, step] = setpoints[running]
        data["observations"][running, step + 1] = obs[running]
        data["states"][running, step + 1] = state[running]
        shut_down = running & (obs[:, 4] >= SHUTDOWN_PRESSURE)
        lengths[shut_down] = step + 1
        running &= ~shut_down
    data["lengths"] = lengths
    return data
