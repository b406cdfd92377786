"""A RegularizedMPC archive that loads without running code: settings and progress as JSON, spaces
as data, the reward and termination functions by where to find them again (the reward registry or
the environment), the weights as tensors (``weights_only``). Only what is none of these (a custom
reward function, a learning-rate schedule) is pickled, and such an archive loads only when trusted."""

from __future__ import annotations

import io
import pathlib
import zipfile
from typing import Any, ClassVar, TypeVar

import torch
from gymnasium import spaces
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.utils import get_system_info

from regmpc.common.archive import (
    ARCHIVE_MARKER,
    SavedFileError,
    box_to_json,
    read_agent_data,
    read_pickled,
    read_weights,
    to_json,
    write_archive,
)
from regmpc.common.buffers import EpisodeReplayBuffer, buffer_path, load_buffer, save_buffer
from regmpc.common.rewards import find_registered
from regmpc.regmpc.archive_format import (
    AGENT_FORMAT,
    ATTRIBUTE,
    FUNCTIONS,
    OLD_FILE_DEFAULTS,
    PROGRESS,
    SETTINGS,
    function_from_reference,
    is_agent_archive,
    noise_to_json,
    read_data,
)
from regmpc.regmpc.legacy import moved_objects
from regmpc.version import __version__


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
        saved = read_data(data, custom_objects)
    except ValueError as error:
        raise SavedFileError(path, f"not a valid {cls.__name__} archive: {error}.") from None
    objects = read_pickled(path, saved["pickled"], trusted)
    objects.update({name: value for name, value in custom_objects.items() if name in data.get("pickled", ())})
    settings, progress = saved["settings"], saved["progress"]
    settings.update({name: objects[name] for name in SETTINGS if name in objects}, **overrides)
    settings.setdefault("learning_starts", progress.pop("learning_starts", None))
    settings = {**OLD_FILE_DEFAULTS, **settings}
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
                value = (
                    objects[name]
                    if name in objects
                    else function_from_reference(saved["functions"].get(name), name, agent.env)
                )
                setattr(agent, name, value)
        agent.reward_origin = {name: saved["functions"].get(name) for name in FUNCTIONS}
        if "train_freq" not in overrides:  # load(path, train_freq=...) fits at the frequency given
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
    agent._schedule_reg_weight()  # a warm-up's or a fade's weight after the saved fits, as the saved agent planned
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
            path, env, device, custom_objects, print_system_info, force_reset, _load_overrides={**OLD_FILE_DEFAULTS, **kwargs}
        )
