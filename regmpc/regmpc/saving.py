"""A RegularizedMPC archive that loads without running code: settings and progress as JSON, spaces
as data, the reward and termination functions by where to find them again (the reward registry or
the environment), the weights as tensors (``weights_only``). Only what is none of these (a custom
reward function, a learning-rate schedule) is pickled, and such an archive loads only when trusted."""

from __future__ import annotations

import io
import json
import pathlib
import zipfile
from typing import Any, ClassVar, TypeVar

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise
from stable_baselines3.common.type_aliases import GymEnv

from regmpc.common.archive import (
    ARCHIVE_MARKER,
    box_from_json,
    box_to_json,
    check_agent_archive,
    existing_archive,
    from_json,
    read_archive,
    to_json,
    write_archive,
)
from regmpc.common.buffers import EpisodeReplayBuffer, load_buffer, save_buffer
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
)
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
            settings[name] = noise_to_json(agent.action_noise) if name == "action_noise" else to_json(getattr(agent, name))
        except TypeError:
            pickled[name] = getattr(agent, name)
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
    }
    return write_archive(path, data, {"policy": agent.policy.state_dict()}, pickled)


def noise_to_json(noise: ActionNoise | None) -> Any:
    """SB3's Gaussian action noise as data; any other kind cannot be (TypeError: it is pickled)."""
    if noise is None:
        return None
    if type(noise) is NormalActionNoise:
        return {"NormalActionNoise": {"mean": noise._mu.tolist(), "sigma": noise._sigma.tolist()}}
    raise TypeError(f"{type(noise).__name__} is not plain data")


def noise_from_json(data: Any) -> ActionNoise | None:
    if data is None:
        return None
    return NormalActionNoise(np.array(data["NormalActionNoise"]["mean"]), np.array(data["NormalActionNoise"]["sigma"]))


def is_agent_archive(data: dict[str, Any]) -> bool:
    """Whether ``data`` (an archive's JSON) is in this format, not 0.1's SB3-pickled one."""
    return data.get("format") == AGENT_FORMAT


def _function(reference: dict[str, Any] | None, name: str, env: Any) -> Any:
    """The reward or termination function a saved reference points to."""
    if reference is None:
        return None
    if "registered" in reference:
        spec = get_reward_spec(reference["registered"])
        if spec is None:
            raise ValueError(f"the saved {name} is registered for {reference['registered']!r}, which has no reward here")
        return getattr(spec, reference.get("part", name))
    if "env" in reference:
        env_id = reference["env"]
        # Only an id registered here: Gymnasium imports the module named in a "module:EnvId" id, and the
        # id comes from the file.
        if not isinstance(env_id, str) or ":" in env_id or env_id not in gym.registry:
            raise ValueError(f"the saved {name} comes from environment {env_id!r}, which is not registered here")
        part = FUNCTIONS.index(name)
        if env is not None:
            return env.env_method("torch_reward_functions", indices=[0])[0][part]
        made = gym.make(env_id, **reference.get("kwargs", {}))
        functions = made.unwrapped.torch_reward_functions()  # type: ignore[attr-defined]
        made.close()
        return functions[part]
    raise ValueError(f"an unknown reference {reference!r} for {name}")


def read_agent(
    cls: type,
    path: str | pathlib.Path,
    env: Any,
    device: Any,
    trusted: bool,
    custom_objects: dict[str, Any],
    overrides: dict[str, Any],
) -> Any:
    """The agent saved at ``path`` by :func:`write_agent`, as an instance of ``cls``.

    :param env: to continue learning (its spaces must match the saved ones), or None.
    :param custom_objects: SB3's meaning: objects used instead of the file's pickled entries of the
        same name (which are then not read, so need no trust); other names are ignored.
    :param overrides: settings that replace the saved ones (another planner, say).
    """
    data, weights, objects = read_archive(path, trusted, replaced=tuple(custom_objects))
    objects.update({name: value for name, value in custom_objects.items() if name in data.get("pickled", ())})
    settings = from_json(data["settings"])
    settings["action_noise"] = noise_from_json(settings.get("action_noise"))
    settings.update({name: objects[name] for name in SETTINGS if name in objects}, **overrides)
    progress = from_json(data["progress"])
    observation_space, action_space = box_from_json(data["spaces"]["observation"]), box_from_json(data["spaces"]["action"])
    settings.setdefault("learning_starts", progress.pop("learning_starts"))
    settings = {**BEFORE_0_3, **settings}
    agent = cls(env=env, device=device, _init_setup_model=False, **settings)
    if agent.env is None:
        agent.observation_space, agent.action_space, agent.n_envs = observation_space, action_space, data["n_envs"]
        agent.env_id = data["env_id"]
    elif agent.observation_space != observation_space or agent.action_space != action_space:
        raise ValueError(
            f"{path} was saved for observation space {observation_space} and action space {action_space}; "
            f"the environment given has {agent.observation_space} and {agent.action_space}."
        )
    for name in FUNCTIONS:
        if name in overrides:
            continue
        reference = data["functions"].get(name)
        value = objects[name] if name in objects else _function(reference, name, agent.env)
        setattr(agent, name, value)
    agent.reward_origin = {name: data["functions"].get(name) for name in FUNCTIONS}
    agent.train_freq = tuple(data["train_freq"])
    agent._setup_model()
    policy_weights = weights["policy"]
    if "regularizer" in overrides and agent.policy.regularizer is None:  # plan without the saved regulariser
        policy_weights = {name: value for name, value in policy_weights.items() if not name.startswith("regularizer.")}
    try:
        agent.policy.load_state_dict(policy_weights)
    except RuntimeError as error:
        if not overrides:
            raise ValueError(f"The networks saved in {path} do not fit the settings saved with them. {error}") from error
        raise ValueError(
            f"The networks saved in {path} do not fit the settings given to load ({', '.join(sorted(overrides))}): "
            "those may change how the agent plans (planner, horizon, reg_weight, regularizer='none', ...) but not the "
            f"shape of a saved network. {error}"
        ) from error
    for name, value in progress.items():
        setattr(agent, name, value)
    return agent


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
        interrupted save leaves the previous file intact. ``.npz`` is added to a path without suffix."""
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
            if not candidate.exists() and candidate.suffix == "":
                candidate = candidate.with_suffix(".npz")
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
        check_agent_archive(path, cls.__name__)
        with zipfile.ZipFile(existing_archive(path)) as archive:
            data = json.loads(archive.read("data"))
        if is_agent_archive(data):
            return read_agent(cls, path, env, device, trusted, custom_objects or {}, kwargs)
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
