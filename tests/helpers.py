"""Small settings for fast tests, for any planner."""

import pathlib
from typing import Any

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor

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


# A CEM agent on Pendulum small enough to learn in seconds (the trust tests' agent).
TINY_AGENT = dict(
    horizon=8, planner_kwargs=small_planner("cem", 64, 8, 5), model_epochs=5, batch_size=32, **tiny_networks([32, 32])
)


def short_pendulum(steps: int = 50) -> Monitor:
    """Pendulum-v1 truncated at ``steps``, monitored."""
    return Monitor(gym.make("Pendulum-v1", max_episode_steps=steps))


def build_and_unpack_wheel(folder):
    """Build this project's wheel into ``folder`` and install it (no dependencies) into ``folder/site``:
    (wheel path, site path). Code run with ``site`` first on sys.path, from a folder outside the
    source tree, sees only what the wheel ships."""
    import subprocess
    import sys

    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(folder), "."],
        check=True,
        capture_output=True,
    )
    (wheel,) = folder.glob("regmpc-*.whl")
    site = folder / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)], check=True)
    return wheel, site


# The smallest grid with every agent kind: `regmpc bench run`'s and `regmpc bench report`'s tests run it once.
SMOKE = pathlib.Path(__file__).parent.parent / "benchmarks" / "grids" / "smoke.yml"


def bench_results(out: pathlib.Path) -> dict[str, int]:
    """Each complete run's folder under ``out`` (task/agent/seedN) and its result.json's modification time (ns)."""
    return {str(path.parent.relative_to(out)): path.stat().st_mtime_ns for path in out.glob("*/*/seed*/result.json")}
