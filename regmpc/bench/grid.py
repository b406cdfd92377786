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
import re
from dataclasses import dataclass, field
from typing import Any

import yaml

from regmpc.common.archive import SavedFileError
from regmpc.common.checks import is_integer
from regmpc.common.configs import config_settings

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
    if not isinstance(value, list) or not value or not all(is_integer(seed) and 0 <= seed < 2**32 for seed in value):
        raise ValueError(f"{where} must be a non-empty list of integers in [0, 2**32), got {value!r:.200}.")
    if len(set(value)) != len(value):
        raise ValueError(f"{where} name a seed twice ({value!r:.200}): each seed is one run folder.")
    return value


NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")
TASK = re.compile(rf"(?:{NAME.pattern}/)?{NAME.pattern}")


def _name(where: str, value: Any, pattern: re.Pattern[str], accepted: str) -> str:
    """A name that becomes a folder of a run's path: no separators, no "..", no module prefix."""
    if not isinstance(value, str) or len(value) > 100 or not pattern.fullmatch(value):
        raise ValueError(f"{where} {value!r:.100} is not a name the grid takes: {accepted}.")
    return value


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a mapping that gives one key twice (YAML keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        own = [key for key, _ in node.value if key.tag != "tag:yaml.org,2002:merge"]  # a merged key may be overridden
        keys = [self.construct_object(key, deep=deep) for key in own]
        repeated = sorted({str(key) for key in keys if keys.count(key) > 1})
        if repeated:
            raise yaml.constructor.ConstructorError(
                None, None, f"{', '.join(map(repr, repeated))} given twice in one mapping", node.start_mark
            )
        return super().construct_mapping(node, deep=deep)


def _positive(where: str, value: Any) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or value < 1:
        raise ValueError(f"{where} must be a positive integer, got {value!r}.")
    return value


def known_algorithms() -> tuple[str, ...]:
    from regmpc.zoo import zoo_algorithms

    return (*zoo_algorithms(), *SB3_ALGORITHMS)


def load_grid(path: str | pathlib.Path) -> list[RunSpec]:
    """Every run of the grid at ``path``, seed by seed (every agent's first seed before any second
    one, so a campaign stopped early has each agent at least once), then task by task, agent by agent.

    :raises FileNotFoundError: no file at ``path``.
    :raises SavedFileError: not YAML, a key given twice, or a key or value that is not one the grid
        takes (an agent or task name that is not a plain name, a seed that is not a non-negative
        integer or is given twice).
    """
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"No grid file {path}.")
    try:
        grid = yaml.load(path.read_text(), Loader=_UniqueKeyLoader)
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as error:
        raise SavedFileError(path, f"not valid YAML: {' '.join(str(error).split())}") from None
    try:
        return _runs(grid)
    except ValueError as error:
        raise SavedFileError(path, str(error)) from None


def _runs(grid: Any) -> list[RunSpec]:
    grid = _check_keys("the grid", grid, GRID_KEYS)
    for key in ("seeds", "tasks", "agents"):
        if key not in grid:
            raise ValueError(f"the grid needs a '{key}' entry (it has {', '.join(grid) or 'nothing'}).")
    seeds = _seeds("seeds", grid["seeds"])
    eval_episodes = _positive("eval_episodes", grid.get("eval_episodes", 5))
    tasks, agents = _mapping("tasks", grid["tasks"]), _mapping("agents", grid["agents"])
    algorithms = known_algorithms()
    runs = []
    for name in agents:
        _name("agent", name, NAME, "letters, digits and _ . + - (starting with a letter or digit)")
    for task, task_entry in tasks.items():
        _name("task", task, TASK, "a registered environment id such as HalfCheetah-v5 or regmpc/AntGear30-v5")
        task_entry = _check_keys(f"task {task}", task_entry or {}, TASK_KEYS)
        for name, agent in agents.items():
            agent = _check_keys(f"agent {name}", agent, AGENT_KEYS)
            if agent.get("algo") not in algorithms:
                raise ValueError(f"agent {name} needs an algo, one of {', '.join(algorithms)}; got {agent.get('algo')!r}.")
            if task not in agent.get("tasks", [task]):
                continue
            budget = agent.get("timesteps", task_entry.get("timesteps"))
            timesteps = _positive(f"timesteps of {name} on {task}", budget)
            shipped = agent.get("shipped_config", True)
            if not isinstance(shipped, bool):
                raise ValueError(f"shipped_config of {name} must be true or false, got {shipped!r}.")
            settings = {
                **(config_settings(agent["algo"], task) if shipped else {}),
                **_mapping(f"settings of {name}", agent.get("settings", {})),
            }
            env_kwargs = _mapping(f"env_kwargs of {task}", task_entry.get("env_kwargs", {}))
            for seed in _seeds(f"seeds of {name}", agent.get("seeds", seeds)):
                episodes = _positive(f"eval_episodes of {name}", agent.get("eval_episodes", eval_episodes))
                runs.append(RunSpec(task, name, agent["algo"], seed, timesteps, episodes, settings, env_kwargs))
    return sorted(runs, key=lambda run: [seeds.index(run.seed) if run.seed in seeds else len(seeds), run.seed])


CONFIGURATION = ("task", "algo", "timesteps", "eval_episodes", "settings", "env_kwargs")
"""The fields of a run's record that two seeds of one experiment share (all but the agent's name and the seed)."""


def run_record(spec: RunSpec) -> dict[str, Any]:
    """What the run is, as its ``settings.json`` records it (beside the versions and the machine)."""
    return {"agent": spec.agent, "seed": spec.seed, **{key: getattr(spec, key) for key in CONFIGURATION}}


# Settings that change how fast a run computes, not what it is (as "auto" dtypes differ between machines):
# runs with and without them are seeds of one configuration, and a shipped config that gains one keeps its runs.
SPEED_SETTINGS = ("planning_compile",)


# Settings a run without a regulariser never reads: such runs differing only in them ran the same agent.
REGULARIZER_SETTINGS = ("reg_weight", "reg_weight_warmup", "reg_weight_fade", "regularizer_kwargs", "regularizer_epochs")


def _comparable(record: dict[str, Any]) -> dict[str, Any]:
    """``record`` without the settings that do not change what runs: the :data:`SPEED_SETTINGS`, the
    :data:`REGULARIZER_SETTINGS` of an agent without a regulariser (``regularizer: none``, or PETS's default), and a
    ``planner`` its algorithm plans with anyway (``algo: regmpc`` with ``planner: cem``)."""
    settings = record.get("settings")
    if not isinstance(settings, dict):
        return record
    from regmpc.common.parts import accepted_keywords
    from regmpc.models.registry import REGULARIZERS
    from regmpc.zoo import zoo_algorithms

    unused = set(SPEED_SETTINGS)
    algorithm = zoo_algorithms().get(record.get("algo"))  # type: ignore[arg-type]
    if algorithm is not None:
        cls, planner = algorithm
        if settings.get("planner") == planner:
            unused.add("planner")
        regularizer = settings.get("regularizer", accepted_keywords(cls)["regularizer"])
        if regularizer in REGULARIZERS and REGULARIZERS[regularizer] is None:
            unused.update(REGULARIZER_SETTINGS)
    return {**record, "settings": {key: value for key, value in settings.items() if key not in unused}}


def configuration(recorded: dict[str, Any]) -> dict[str, Any]:
    """What a run's record (its settings.json) says was run, but for the agent's name, the seed and the
    :data:`SPEED_SETTINGS`: two runs of equal configurations are seeds of one experiment."""
    return {key: _comparable(recorded).get(key) for key in CONFIGURATION}


def changed_fields(recorded: dict[str, Any], spec: RunSpec) -> list[str]:
    """The fields of ``run_record(spec)`` that differ from ``recorded`` (a run's settings.json), the
    :data:`SPEED_SETTINGS` aside."""
    now = _comparable(json.loads(json.dumps(run_record(spec), default=float)))  # as the file holds it: lists, not tuples
    recorded = _comparable(recorded)
    return [key for key, value in now.items() if recorded.get(key) != value]
