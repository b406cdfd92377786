"""A benchmark grid: which agents run on which tasks with which seeds and budgets, read from YAML.

A grid file (see benchmarks/grids/)::

    seeds: [0, 1, 2]
    eval_episodes: 5                 # deterministic episodes evaluating each final agent
    tasks:
      HalfCheetah-v5: {timesteps: 10000}
    agents:
      cem_dae: {algo: regmpc}                                   # the shipped config's entry for the task
      adam:    {algo: regmpc_adam, settings: {regularizer: none}}
      sac_50k: {algo: sac, timesteps: 50000, tasks: [HalfCheetah-v5]}
      pets:    {algo: pets, seeds: [0]}
      paper:   {algo: regmpc_adam, shipped_config: false, settings: {horizon: 30}}   # the algorithm's defaults below

An agent's settings are the shipped zoo config's entry for the task (its experiment keys, such as
``n_timesteps``, left out), updated by the grid's ``settings``; with ``shipped_config: false`` they
are the grid's ``settings`` alone, so an ablation keeps its base when a shipped config changes.
``timesteps``, ``seeds``, ``eval_episodes`` and ``tasks`` on an agent replace the task's or the grid's.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass, field
from typing import Any

SB3_ALGORITHMS = ("sac", "td3", "ddpg")
GRID_KEYS = {"seeds", "eval_episodes", "tasks", "agents"}
TASK_KEYS = {"timesteps", "env_kwargs"}
AGENT_KEYS = {"algo", "settings", "shipped_config", "timesteps", "seeds", "tasks", "eval_episodes"}


@dataclass(frozen=True)
class RunSpec:
    """One run of a grid: an agent on a task with a seed and a budget in environment steps."""

    task: str
    agent: str
    algo: str
    seed: int
    timesteps: int
    eval_episodes: int
    settings: dict[str, Any] = field(default_factory=dict, compare=False)
    env_kwargs: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def run_id(self) -> str:
        """``<task>/<agent>/seed<seed>``, the run's folder under a campaign's output folder."""
        return f"{self.task.replace('/', '-')}/{self.agent}/seed{self.seed}"


def _mapping(where: str, entry: Any) -> dict[str, Any]:
    if not isinstance(entry, dict):
        raise ValueError(f"{where} must be a mapping, got {type(entry).__name__} {entry!r}.")
    return entry


def _check_keys(where: str, entry: Any, accepted: set[str]) -> dict[str, Any]:
    unknown = sorted(set(_mapping(where, entry)) - accepted)
    if unknown:
        raise ValueError(f"{where} has {', '.join(map(repr, unknown))}; it accepts {', '.join(sorted(accepted))}.")
    return entry


def _seeds(where: str, value: Any) -> list[int]:
    if not isinstance(value, list) or not value or not all(isinstance(seed, int) for seed in value):
        raise ValueError(f"{where} must be a non-empty list of integers, got {value!r}.")
    return value


def _positive(where: str, value: Any) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or value < 1:
        raise ValueError(f"{where} must be a positive integer, got {value!r}.")
    return value


def known_algorithms() -> tuple[str, ...]:
    from regmpc.app.zoo import zoo_algorithms

    return (*zoo_algorithms(), *SB3_ALGORITHMS)


def config_settings(algo: str, task: str) -> dict[str, Any]:
    """The shipped zoo config's constructor settings for ``algo`` on ``task`` (empty without an entry)."""
    from regmpc.app.zoo import ZOO_ONLY_KEYS, load_config, shipped_config

    config = shipped_config(algo)
    if config is None:
        return {}
    try:
        entry = load_config(config, task)
    except ValueError:
        return {}
    return {key: value for key, value in entry.items() if key not in ZOO_ONLY_KEYS}


def load_grid(path: str | pathlib.Path) -> list[RunSpec]:
    """Every run of the grid at ``path``, seed by seed (every agent's first seed before any second
    one, so a campaign stopped early has each agent at least once), then task by task, agent by agent.

    :raises ValueError: the file is missing, not YAML, or a key or value is not one the grid takes.
    """
    import yaml

    path = pathlib.Path(path)
    if not path.is_file():
        raise ValueError(f"No grid file {path}.")
    try:
        grid = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not valid YAML: {' '.join(str(error).split())}") from error
    grid = _check_keys(str(path), grid, GRID_KEYS)
    for key in ("seeds", "tasks", "agents"):
        if key not in grid:
            raise ValueError(f"{path} needs a '{key}' entry (it has {', '.join(grid) or 'nothing'}).")
    seeds = _seeds(f"{path}: seeds", grid["seeds"])
    eval_episodes = _positive(f"{path}: eval_episodes", grid.get("eval_episodes", 5))
    tasks, agents = _mapping(f"{path}: tasks", grid["tasks"]), _mapping(f"{path}: agents", grid["agents"])
    algorithms = known_algorithms()
    runs = []
    for task, task_entry in tasks.items():
        task_entry = _check_keys(f"{path}: task {task}", task_entry or {}, TASK_KEYS)
        for name, agent in agents.items():
            agent = _check_keys(f"{path}: agent {name}", agent, AGENT_KEYS)
            if agent.get("algo") not in algorithms:
                raise ValueError(
                    f"{path}: agent {name} needs an algo, one of {', '.join(algorithms)}; got {agent.get('algo')!r}."
                )
            if task not in agent.get("tasks", [task]):
                continue
            budget = agent.get("timesteps", task_entry.get("timesteps"))
            timesteps = _positive(f"{path}: timesteps of {name} on {task}", budget)
            shipped = agent.get("shipped_config", True)
            if not isinstance(shipped, bool):
                raise ValueError(f"{path}: shipped_config of {name} must be true or false, got {shipped!r}.")
            settings = {
                **(config_settings(agent["algo"], task) if shipped else {}),
                **_mapping(f"{path}: settings of {name}", agent.get("settings", {})),
            }
            env_kwargs = _mapping(f"{path}: env_kwargs of {task}", task_entry.get("env_kwargs", {}))
            for seed in _seeds(f"{path}: seeds of {name}", agent.get("seeds", seeds)):
                episodes = _positive(f"{path}: eval_episodes of {name}", agent.get("eval_episodes", eval_episodes))
                runs.append(RunSpec(task, name, agent["algo"], seed, timesteps, episodes, settings, env_kwargs))
    return sorted(runs, key=lambda run: [seeds.index(run.seed) if run.seed in seeds else len(seeds), run.seed])


CONFIGURATION = ("task", "algo", "timesteps", "eval_episodes", "settings", "env_kwargs")
"""The fields of a run's record that two seeds of one experiment share (all but the agent's name and the seed)."""


def run_record(spec: RunSpec) -> dict[str, Any]:
    """What the run is, as its ``settings.json`` records it (beside the versions and the machine)."""
    return {"agent": spec.agent, "seed": spec.seed, **{key: getattr(spec, key) for key in CONFIGURATION}}


def configuration(recorded: dict[str, Any]) -> dict[str, Any]:
    """What a run's record (its settings.json) says was run, but for the agent's name and the seed:
    two runs of equal configurations are seeds of one experiment."""
    return {key: recorded.get(key) for key in CONFIGURATION}


def changed_fields(recorded: dict[str, Any], spec: RunSpec) -> list[str]:
    """The fields of ``run_record(spec)`` that differ from ``recorded`` (a run's settings.json)."""
    now = json.loads(json.dumps(run_record(spec), default=float))  # as the file holds it: lists, not tuples
    return [key for key, value in now.items() if recorded.get(key) != value]
