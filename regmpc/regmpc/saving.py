"""A RegularizedMPC archive that loads without running code: settings and progress as JSON, spaces
as data, the reward and termination functions by where to find them again (the reward registry or
the environment), the weights as tensors (``weights_only``). Only what is none of these (a custom
reward function, a learning-rate schedule) is pickled, and such an archive loads only when trusted."""

from __future__ import annotations

import io
import pathlib
import zipfile
from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.utils import get_system_info

from regmpc.common.archive import (
    ARCHIVE_MARKER,
    SavedFileError,
    box_from_json,
    box_to_json,
    from_json,
    read_agent_data,
    read_pickled,
    read_weights,
    to_json,
    write_archive,
)
from regmpc.common.buffers import EpisodeReplayBuffer, buffer_path, load_buffer, save_buffer
from regmpc.common.checks import LIMITS, check_integer
from regmpc.common.rewards import find_registered, get_reward_spec
from regmpc.regmpc.legacy import moved_objects
from regmpc.version import __version__

AGENT_FORMAT = "regmpc-agent-2"
# The constructor's settings a saved agent keeps (beside the reward and termination functions).
SETTINGS = (
    "planner",
    "planner_kwargs",
    "horizon",
    "regularizer",
    "reg_weight",
    "regularizer_kwargs",
    "regularizer_epochs",
    "dynamics",
    "dynamics_kwargs",
    "n_particles",
    "propagation",
    "planning_dtype",
    "model_epochs",
    "learning_rate",
    "batch_size",
    "model_val_fraction",
    "buffer_size",
    "action_noise",
    "replay_buffer_kwargs",
    "seed",
    "verbose",
    "stats_window_size",
)
ATTRIBUTE = {"stats_window_size": "_stats_window_size"}  # where SB3 keeps a setting under another name
# The constructor's keywords an archive does not keep as settings, and why (tests/test_saved_files.py
# checks that every keyword is saved or named here).
NOT_SETTINGS = {
    "policy": "the class's own policy (MPCPolicy) is the only one",
    "env": "given to load, or set later with set_env",
    "device": "given to load",
    "policy_kwargs": "refused unless empty: the parts' settings are their *_kwargs",
    "learning_starts": "kept with the progress",
    "reward_fn": "kept by where to find it again (FUNCTIONS), or pickled",
    "termination_fn": "kept by where to find it again (FUNCTIONS), or pickled",
    "_init_setup_model": "how load builds the agent",
    "legacy_settings": "0.1's flat keywords, translated into the *_kwargs that are saved",
    "tensorboard_log": "a folder of the machine that saved it, which a file from elsewhere must not choose: pass it to load",
}
PROGRESS = (
    "num_timesteps",
    "_episode_num",
    "_n_updates",
    "n_model_fits",
    "episode_history",
    "last_fit_metrics",
    "learning_starts",
)
FUNCTIONS = ("reward_fn", "termination_fn")
# An agent saved before a setting existed keeps planning as it did when it was saved.
BEFORE_0_3 = {"planning_dtype": "float32"}


def write_agent(agent: Any, path: str | pathlib.Path) -> pathlib.Path:
    """Save ``agent`` (a RegularizedMPC) to ``path`` atomically (``.zip`` added without a suffix)."""
    pickled: dict[str, Any] = {}
    settings = {}
    for name in SETTINGS:
        try:
            value = getattr(agent, ATTRIBUTE.get(name, name))
            settings[name] = noise_to_json(value) if name == "action_noise" else to_json(value)
        except TypeError:
            pickled[name] = value
    functions = {}
    for name in FUNCTIONS:
        function = getattr(agent, name)
        origin = (getattr(agent, "reward_origin", None) or {}).get(name) or find_registered(function)
        try:
            origin = to_json(origin)
        except TypeError:  # an environment made with settings that are not plain data
            origin = None
        if function is None or origin is not None:
            functions[name] = origin
        else:
            pickled[name] = function
    data = {
        "format": AGENT_FORMAT,
        "algorithm": agent.algorithm,
        ARCHIVE_MARKER: __version__,
        "env_id": agent.env_id,
        "n_envs": agent.n_envs,
        "spaces": {"observation": box_to_json(agent.observation_space), "action": box_to_json(agent.action_space)},
        "train_freq": [agent.train_freq.frequency, agent.train_freq.unit.value],
        "settings": settings,
        "functions": functions,
        "progress": {name: to_json(getattr(agent, name)) for name in PROGRESS},
        "pickled": sorted(pickled),
        "system_info": get_system_info(print_info=False)[0],  # what load(print_system_info=True) shows beside today's
    }
    return write_archive(path, data, {"policy": agent.policy.state_dict()}, pickled)


def noise_to_json(noise: ActionNoise | None) -> Any:
    """SB3's Gaussian action noise as data; any other kind cannot be (TypeError: it is pickled)."""
    if noise is None:
        return None
    if type(noise) is NormalActionNoise:
        return {"NormalActionNoise": {"mean": noise._mu.tolist(), "sigma": noise._sigma.tolist()}}
    raise TypeError(f"{type(noise).__name__} is not plain data")


def noise_from_json(data: Any, n_actions: int) -> ActionNoise | None:
    """:raises ValueError: not what :func:`noise_to_json` writes for ``n_actions`` actions."""
    if data is None:
        return None
    noise = data.get("NormalActionNoise") if isinstance(data, dict) and set(data) == {"NormalActionNoise"} else None
    if not isinstance(noise, dict) or set(noise) != {"mean", "sigma"}:
        raise ValueError(f"action_noise is saved as {{'NormalActionNoise': {{mean, sigma}}}} or null, got {data!r:.100}")
    arrays = [np.asarray(noise[key], dtype=float) if _numbers(noise[key], n_actions) else None for key in ("mean", "sigma")]
    if arrays[0] is None or arrays[1] is None:
        raise ValueError(f"action_noise's mean and sigma must be {n_actions} finite numbers each")
    return NormalActionNoise(arrays[0], arrays[1])


def _numbers(value: Any, length: int) -> bool:
    return (
        isinstance(value, list)
        and len(value) == length
        and all(isinstance(item, int | float) and not isinstance(item, bool) and np.isfinite(item) for item in value)
    )


def is_agent_archive(data: dict[str, Any]) -> bool:
    """Whether ``data`` (an archive's JSON) is in this format, not 0.1's SB3-pickled one."""
    return data.get("format") == AGENT_FORMAT


def _function(reference: Any, name: str, env: Any) -> Any:
    """The reward or termination function a saved reference points to: a registered reward's part,
    or an environment's own, made only from an id registered here.

    :raises ValueError: a reference of another form, or to something not registered here.
    """
    if reference is None:
        return None
    if isinstance(reference, dict) and set(reference) in ({"registered"}, {"registered", "part"}):
        spec = get_reward_spec(reference["registered"]) if isinstance(reference["registered"], str) else None
        part = reference.get("part", name)
        if spec is None or part not in FUNCTIONS:
            raise ValueError(f"the saved {name} is {reference!r:.200}, which names no registered reward here")
        return getattr(spec, part)
    if isinstance(reference, dict) and set(reference) == {"env", "kwargs"} and isinstance(reference["kwargs"], dict):
        env_id = reference["env"]
        # Only an id registered here: Gymnasium imports the module named in a "module:EnvId" id, and the
        # id comes from the file.
        if not isinstance(env_id, str) or ":" in env_id or env_id not in gym.registry:
            raise ValueError(f"the saved {name} comes from environment {env_id!r:.100}, which is not registered here")
        part = FUNCTIONS.index(name)
        if env is not None:
            return env.env_method("torch_reward_functions", indices=[0])[0][part]
        made = gym.make(env_id, **reference["kwargs"])
        functions = made.unwrapped.torch_reward_functions()  # type: ignore[attr-defined]
        made.close()
        return functions[part]
    raise ValueError(f"an unknown reference {reference!r:.200} for {name}")


def _check_keys(where: str, value: Any, allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ValueError(f"its {where} is a JSON {type(value).__name__}, not an object")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        raise ValueError(f"its {where} hold {', '.join(map(repr, unknown))}, which this format does not define")
    missing = [key for key in required if key not in value]
    if missing:
        raise ValueError(f"its {where} lack {', '.join(map(repr, missing))}")
    return value


def check_progress(progress: dict[str, Any]) -> None:
    """:raises ValueError: a progress counter that is not a count, or a history that is not rows of numbers."""
    for name in ("num_timesteps", "_episode_num", "_n_updates", "n_model_fits", "learning_starts"):
        if name in progress:
            check_integer(f"progress {name}", progress[name], 0, LIMITS["buffer_size"][1] * LIMITS["n_envs"][1])
    history = progress.get("episode_history", [])
    metrics = progress.get("last_fit_metrics", {})
    rows = history if isinstance(history, list) else None
    if rows is None or not all(isinstance(row, dict) for row in rows) or not isinstance(metrics, dict):
        raise ValueError("its progress's episode_history must be a list of rows, last_fit_metrics an object")
    for row in [*rows, metrics]:
        if not all(isinstance(value, int | float | str | list | None) for value in row.values()):
            raise ValueError("its progress's episode rows and fit metrics hold values other than numbers")


DATA_KEYS = ("format", "algorithm", ARCHIVE_MARKER, "env_id", "n_envs", "spaces", "train_freq", "settings", "functions")
"""What an archive's ``data`` holds, besides ``progress`` and ``pickled``."""


def _read_data(data: dict[str, Any], custom_objects: dict[str, Any]) -> dict[str, Any]:
    """The archive's ``data``, checked for the keys and the types this format defines, with its
    spaces and noise made; the settings' values are checked by the agent's constructor.

    :raises ValueError: a key the format does not define, or a value of the wrong form.
    """
    _check_keys("data", data, (*DATA_KEYS, "progress", "pickled", "system_info"), DATA_KEYS)
    system_info = data.get("system_info", {})
    if not (
        isinstance(system_info, dict) and len(system_info) <= 100 and all(isinstance(v, str) for v in system_info.values())
    ):
        raise ValueError("its system_info is not an object of strings")
    settings = _check_keys("settings", data["settings"], SETTINGS)
    progress = _check_keys("progress", data.get("progress", {}), PROGRESS)
    functions = _check_keys("functions", data["functions"], FUNCTIONS)
    pickled = data.get("pickled", [])
    if not isinstance(pickled, list) or not all(name in SETTINGS or name in FUNCTIONS for name in pickled):
        raise ValueError(f"its list of pickled entries {pickled!r:.200} names entries this format does not pickle")
    if not (data["env_id"] is None or (isinstance(data["env_id"], str) and len(data["env_id"]) <= 200)):
        raise ValueError(f"its env_id {data['env_id']!r:.100} is not an environment id")
    n_envs = check_integer("n_envs", data["n_envs"])
    spaces_data = _check_keys("spaces", data["spaces"], ("observation", "action"), ("observation", "action"))
    observation_space, action_space = box_from_json(spaces_data["observation"]), box_from_json(spaces_data["action"])
    train_freq = data["train_freq"]
    if not (isinstance(train_freq, list) and len(train_freq) == 2 and train_freq[1] in ("step", "episode")):
        raise ValueError(f"its train_freq {train_freq!r:.100} is not [count, 'step' or 'episode']")
    check_integer("train_freq", train_freq[0], 1, LIMITS["buffer_size"][1])
    check_progress(progress)
    settings = from_json(settings)
    settings["action_noise"] = noise_from_json(settings.get("action_noise"), int(np.prod(action_space.shape)))
    return {
        "settings": settings,
        "progress": from_json(progress),
        "functions": functions,
        "pickled": [name for name in pickled if name not in custom_objects],
        "spaces": (observation_space, action_space),
        "n_envs": n_envs,
        "env_id": data["env_id"],
        "train_freq": tuple(train_freq),
    }


def read_agent(
    cls: type,
    path: pathlib.Path,
    data: dict[str, Any],
    env: Any,
    device: Any,
    trusted: bool,
    custom_objects: dict[str, Any],
    overrides: dict[str, Any],
) -> Any:
    """The agent saved at ``path`` by :func:`write_agent` (whose ``data`` entry was read already),
    as an instance of ``cls``. Reads only the keys the format defines, checks each before the agent
    is made, and then the weights' size against what the settings build, before they are read.

    :param env: to continue learning (its spaces must match the saved ones), or None.
    :param custom_objects: SB3's meaning: objects used instead of the file's pickled entries of the
        same name (which are then not read, so need no trust); other names are ignored.
    :param overrides: settings that replace the saved ones (another planner, say).
    :raises SavedFileError: naming the file and what was wrong with it.
    """
    try:
        saved = _read_data(data, custom_objects)
    except ValueError as error:
        raise SavedFileError(path, f"not a valid {cls.__name__} archive: {error}.") from None
    objects = read_pickled(path, saved["pickled"], trusted)
    objects.update({name: value for name, value in custom_objects.items() if name in data.get("pickled", ())})
    settings, progress = saved["settings"], saved["progress"]
    settings.update({name: objects[name] for name in SETTINGS if name in objects}, **overrides)
    settings.setdefault("learning_starts", progress.pop("learning_starts", None))
    settings = {**BEFORE_0_3, **settings}
    observation_space, action_space = saved["spaces"]
    try:
        agent = cls(env=env, device=device, _init_setup_model=False, **settings)
    except ValueError as error:
        given = f" with the ones given to load ({', '.join(sorted(overrides))})" if overrides else ""
        raise SavedFileError(path, f"its settings{given} do not make an agent: {error}") from None
    if agent.env is None:
        agent.observation_space, agent.action_space, agent.n_envs = observation_space, action_space, saved["n_envs"]
        agent.env_id = saved["env_id"]
    elif agent.observation_space != observation_space or agent.action_space != action_space:
        raise ValueError(
            f"{path} was saved for observation space {observation_space} and action space {action_space}; "
            f"the environment given has {agent.observation_space} and {agent.action_space}."
        )
    try:
        for name in FUNCTIONS:
            if name not in overrides:
                value = objects[name] if name in objects else _function(saved["functions"].get(name), name, agent.env)
                setattr(agent, name, value)
        agent.reward_origin = {name: saved["functions"].get(name) for name in FUNCTIONS}
        agent.train_freq = saved["train_freq"]
        agent._setup_model()
    except ValueError as error:
        raise SavedFileError(path, f"its settings do not make an agent: {error}") from None
    expected = agent.policy.state_dict()
    expected_bytes = sum(value.numel() * value.element_size() for value in expected.values())
    policy_weights = read_weights(path, 2 * expected_bytes + 2**20)  # and the pickle's own bookkeeping
    if "regularizer" in overrides and agent.policy.regularizer is None:  # plan without the saved regulariser
        policy_weights = {name: value for name, value in policy_weights.items() if not name.startswith("regularizer.")}
    try:
        agent.policy.load_state_dict(policy_weights)
    except RuntimeError as error:
        if not overrides:
            raise SavedFileError(path, f"the networks saved do not fit the settings saved with them. {error}") from None
        raise SavedFileError(
            path,
            f"the networks saved do not fit the settings given to load ({', '.join(sorted(overrides))}): "
            "those may change how the agent plans (planner, horizon, reg_weight, regularizer='none', ...) but not the "
            f"shape of a saved network. {error}",
        ) from None
    for name, value in progress.items():
        setattr(agent, name, value)
    return agent


def print_system_infos(saved: Any) -> None:
    """SB3's ``print_system_info``: this machine's versions, then those the archive was saved with."""
    print("== CURRENT SYSTEM INFO ==")
    get_system_info(print_info=True)
    print("== SAVED MODEL SYSTEM INFO ==")
    if not isinstance(saved, dict):
        print("(not saved: an archive of regmpc 0.5.4 or earlier)")
        return
    print("\n".join(f"- {key}: {value!s:.200}" for key, value in saved.items()))


Agent = TypeVar("Agent", bound="AgentArchive")


class AgentArchive:
    """RegularizedMPC's saving and loading (of the agent and of its replay buffer), kept beside the
    archive format; the algorithm class lists it first among its bases."""

    replay_buffer: EpisodeReplayBuffer | None
    observation_space: spaces.Space
    action_space: spaces.Space
    n_envs: int
    device: torch.device
    policy_aliases: ClassVar[dict[str, Any]]

    def save_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase) -> None:  # type: ignore[override]
        """Save the replay buffer as a NumPy ``.npz`` of its arrays (no pickle), atomically: an
        interrupted save leaves the previous file intact. ``.npz`` is added to a path without suffix
        and replaces SB3's ``.pkl`` (CheckpointCallback's ``..._replay_buffer_N_steps.pkl``), which
        would promise a pickle; ``load_replay_buffer`` given the ``.pkl`` name finds it."""
        if self.replay_buffer is None:
            raise ValueError("This agent has no replay buffer yet: it is made by learn().")
        if isinstance(path, io.BufferedIOBase):
            raise ValueError("save_replay_buffer takes a file path (it writes a temporary file and moves it into place).")
        save_buffer(self.replay_buffer, path)

    def load_replay_buffer(  # type: ignore[override]
        self, path: str | pathlib.Path, truncate_last_traj: bool = True, trusted: bool = False
    ) -> None:
        """Load a buffer saved by :meth:`save_replay_buffer`, after checking it against this agent's
        spaces and number of envs. ``truncate_last_traj``: the last stored step ends its episode, so
        training that resumes there never joins two episodes in one window.

        ``trusted=True`` also accepts a pickled buffer (regmpc 0.1, SB3): unpickling runs whatever
        code the file holds, so only for a file from a source you trust.
        """
        candidate = pathlib.Path(path)
        if trusted and not zipfile.is_zipfile(candidate):
            super().load_replay_buffer(candidate, truncate_last_traj)  # type: ignore[misc]
            assert isinstance(self.replay_buffer, EpisodeReplayBuffer)
        else:
            if not candidate.exists():
                candidate = buffer_path(candidate)  # the .npz saved for a name without suffix or with SB3's .pkl
            assert isinstance(self.observation_space, spaces.Box) and isinstance(self.action_space, spaces.Box)
            self.replay_buffer = load_buffer(candidate, self.observation_space, self.action_space, self.n_envs, self.device)
        buffer = self.replay_buffer
        if truncate_last_traj and (buffer.pos > 0 or buffer.full):
            buffer.dones[(buffer.pos - 1) % buffer.buffer_size] = True

    def save(self, path: str | pathlib.Path, exclude: Any = None, include: Any = None) -> None:  # type: ignore[override]
        """Save the whole agent (models, regulariser, normalisers, settings, progress) to a zip that
        loads without running code (see :mod:`regmpc.regmpc.saving`).

        Written to a temporary file and moved into place, so a failed save leaves an existing file
        intact. ``exclude`` / ``include`` (SB3's) are not supported: the archive holds what loading needs.
        """
        if exclude or include:
            raise ValueError("RegularizedMPC.save saves what load needs; exclude= and include= are not supported.")
        if isinstance(path, io.IOBase):
            raise ValueError("RegularizedMPC.save takes a file path (it writes a temporary file and moves it into place).")
        write_agent(self, path)

    @classmethod
    def load(  # type: ignore[override]
        cls: type[Agent],
        path: str | pathlib.Path,
        env: GymEnv | None = None,
        device: torch.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        trusted: bool = False,
        **kwargs: Any,
    ) -> Agent:
        """Load an agent saved by :meth:`save`; ``env`` is optional (needed only to continue learning).
        Keywords (``planner="adam"``, ...) replace saved settings.

        Loading runs no code from the file: settings are JSON, weights load with ``weights_only``.
        An archive holding pickled objects (a custom reward function; any archive saved by regmpc 0.1,
        which was SB3's pickled format) is refused unless ``trusted=True``: unpickling runs whatever
        code it contains, so pass that only for a file from a source you trust.

        :raises ValueError: the file is not a RegularizedMPC archive, is truncated or corrupted, or
            holds pickled objects and ``trusted`` is False.
        """
        archive, data = read_agent_data(path, cls.__name__)
        if is_agent_archive(data):
            if print_system_info:
                print_system_infos(data.get("system_info"))
            return read_agent(cls, archive, data, env, device, trusted, custom_objects or {}, kwargs)
        if not trusted:
            raise ValueError(
                f"{path} was saved by regmpc {data.get(ARCHIVE_MARKER, '0.1')} in Stable-Baselines3's format, whose "
                "settings are pickled: unpickling runs whatever code they contain. Load it only if you trust its source: "
                "load(path, trusted=True) (regmpc evaluate --trusted); save it again for a file that needs no trust."
            )
        # 0.1 referred to this policy (and to rewards) by module paths that have moved.
        custom_objects = {**moved_objects(path), "policy_class": cls.policy_aliases["MPCPolicy"], **(custom_objects or {})}
        return super().load(  # type: ignore[misc]
            path, env, device, custom_objects, print_system_info, force_reset, _load_overrides={**BEFORE_0_3, **kwargs}
        )
